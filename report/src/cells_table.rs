//! The per-cell long table `cells.csv`: one row per cell per frame, for
//! trajectories, MSDs, neighbour counts and lineage trees computed by the
//! user ([`CELLS_COLUMNS`]).
//!
//! CSV rather than Parquet: the table is appended frame by frame while the
//! run goes, and cut back to a checkpoint's length on resume, like
//! `timeseries.csv` — a Parquet file is only readable once its footer is
//! written at the end, so a killed run would lose all of it, and the
//! `arrow`/`parquet` crates would add minutes of build time for a format
//! `pandas.read_csv` reads as it is. Floats are shortest-round-trip, so
//! the values are the engine's, bit for bit.

use crate::frame::Frame;
use std::fmt::Write as _;

/// The columns, in order, with their meaning and unit.
pub const CELLS_COLUMNS: [(&str, &str); 14] = [
    ("acceptance", "accepted configurations so far"),
    ("hours", "tissue time (h)"),
    ("id", "stable cell id"),
    ("parent", "mother cell's id; -1 for cells of the initial tissue"),
    ("type", "cell type name"),
    ("x", "generator x (µm)"),
    ("y", "generator y (µm)"),
    ("centroid_x", "polygon centroid x (µm)"),
    ("centroid_y", "polygon centroid y (µm)"),
    ("area", "area (µm²)"),
    ("perimeter", "perimeter (µm)"),
    ("shape", "shape index P/√A (1)"),
    ("energy", "the cell's Eq. 1 energy (ε)"),
    ("fate", "normal, dying, dividing or protected"),
];

/// The header line.
pub fn header() -> String {
    let names: Vec<&str> = CELLS_COLUMNS.iter().map(|(n, _)| *n).collect();
    format!("{}\n", names.join(","))
}

/// Append one row per cell of `frame` to `out`.
pub fn append_rows(out: &mut String, frame: &Frame) {
    for c in &frame.cells {
        let ty = frame
            .cell_types
            .get(c.cell_type as usize)
            .map_or("", String::as_str);
        let parent = c.parent.map_or(-1, i64::from);
        let _ = writeln!(
            out,
            "{},{},{},{parent},{ty},{},{},{},{},{},{},{},{},{}",
            frame.acceptance,
            frame.hours,
            c.id,
            c.generator[0],
            c.generator[1],
            c.centroid[0],
            c.centroid[1],
            c.area,
            c.perimeter,
            c.shape,
            c.energy,
            c.fate.as_str()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::FrameCell;
    use tessera_core::state::FateKind;

    #[test]
    fn rows_have_the_header_s_columns() {
        let frame = Frame {
            acceptance: 3,
            hours: 0.075,
            cell_types: vec!["epithelial".into()],
            cells: vec![FrameCell {
                id: 4,
                parent: Some(2),
                cell_type: 0,
                phantom: false,
                generator: [1.5, 2.0],
                centroid: [1.25, 2.5],
                area: 10.0,
                perimeter: 12.0,
                shape: 12.0 / 10f64.sqrt(),
                energy: -3.5,
                age_hours: 0.0,
                fate: FateKind::Dividing,
                polygon: vec![],
            }],
        };
        let mut rows = String::new();
        append_rows(&mut rows, &frame);
        let shape = 12.0 / 10f64.sqrt();
        assert_eq!(
            rows,
            format!("3,0.075,4,2,epithelial,1.5,2,1.25,2.5,10,12,{shape},-3.5,dividing\n")
        );
        assert_eq!(
            header().trim_end().split(',').count(),
            rows.trim_end().split(',').count()
        );
    }
}
