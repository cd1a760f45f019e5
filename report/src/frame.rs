//! One frame of a run: the tissue at one acceptance count, cell by cell,
//! as the frame files (`frames/frame_<acceptance>.vtu`, [`crate::vtu`]) and
//! the per-cell table (`cells.csv`, [`crate::cells_table`]) write it.
//!
//! ```math
//! shape index  S = P / √A
//! centroid     c = 1/(6A) Σ_k (v_k + v_{k+1}) (v_k × v_{k+1})   (polygon v_0 … v_{n-1}, counter-clockwise)
//! age          (acceptances − birth) · minutes_per_acceptance / 60   (h)
//! ```

use tessera_core::engine::Engine;
use tessera_core::geometry::CellId;
use tessera_core::state::FateKind;

/// One cell of a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameCell {
    /// Stable cell id.
    pub id: CellId,
    /// Mother cell (`None` for cells of the initial tissue).
    pub parent: Option<CellId>,
    /// Index of the cell type in [`Frame::cell_types`].
    pub cell_type: u32,
    /// Whether the type is a phantom (placeholder for empty space).
    pub phantom: bool,
    /// Generator (µm).
    pub generator: [f64; 2],
    /// Centroid of the polygon (µm).
    pub centroid: [f64; 2],
    /// Area (µm²).
    pub area: f64,
    /// Perimeter (µm).
    pub perimeter: f64,
    /// Shape index P/√A (1).
    pub shape: f64,
    /// The cell's Eq. 1 energy (ε).
    pub energy: f64,
    /// Time since the cell's birth (h).
    pub age_hours: f64,
    /// Fate state.
    pub fate: FateKind,
    /// Polygon vertices, counter-clockwise (µm).
    pub polygon: Vec<[f64; 2]>,
}

/// The tissue at one acceptance count.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Accepted configurations so far.
    pub acceptance: u64,
    /// Tissue time (h).
    pub hours: f64,
    /// Cell type names, in the scenario's order (a cell's `cell_type` indexes this).
    pub cell_types: Vec<String>,
    /// Every cell, in the tessellation's order (the state file's).
    pub cells: Vec<FrameCell>,
}

/// The centroid of a simple polygon given counter-clockwise; the vertex
/// mean for a degenerate one (zero area).
pub fn centroid(polygon: &[[f64; 2]]) -> [f64; 2] {
    let n = polygon.len();
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let [x0, y0] = polygon[k];
        let [x1, y1] = polygon[(k + 1) % n];
        let cross = x0 * y1 - x1 * y0;
        a2 += cross;
        cx += (x0 + x1) * cross;
        cy += (y0 + y1) * cross;
    }
    if a2.abs() > 0.0 {
        [cx / (3.0 * a2), cy / (3.0 * a2)]
    } else if n > 0 {
        let s = polygon.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
        [s[0] / n as f64, s[1] / n as f64]
    } else {
        [f64::NAN, f64::NAN]
    }
}

impl Frame {
    /// The engine's tissue now.
    pub fn from_engine(engine: &Engine) -> Frame {
        let tess = engine.tessellation();
        let types = engine.cell_types();
        let acceptance = engine.stats().accepted;
        let minutes = engine.config().minutes_per_acceptance;
        let cells = tess
            .ids()
            .iter()
            .map(|&id| {
                let g = tess.geometry(id);
                let r = engine.cell(id);
                let polygon: Vec<[f64; 2]> = g.edges().map(|e| [e.a.x, e.a.y]).collect();
                let p = tess.position(id).unwrap_or_default();
                FrameCell {
                    id,
                    parent: r.parent,
                    cell_type: r.cell_type as u32,
                    phantom: types[r.cell_type as usize].phantom,
                    generator: [p.x, p.y],
                    centroid: centroid(&polygon),
                    area: g.area,
                    perimeter: g.perimeter,
                    shape: g.perimeter / g.area.sqrt(),
                    energy: engine.cell_energy(id),
                    age_hours: acceptance.saturating_sub(r.birth) as f64 * minutes / 60.0,
                    fate: engine.fate_kind(id).0,
                    polygon,
                }
            })
            .collect();
        Frame {
            acceptance,
            hours: engine.hours(),
            cell_types: types.iter().map(|t| t.name.clone()).collect(),
            cells,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centroid_of_known_polygons() {
        // Unit square shifted by (2, 3): centre (2.5, 3.5).
        let sq = [[2.0, 3.0], [3.0, 3.0], [3.0, 4.0], [2.0, 4.0]];
        assert_eq!(centroid(&sq), [2.5, 3.5]);
        // Right triangle (0,0), (3,0), (0,3): centroid at (1, 1).
        let c = centroid(&[[0.0, 0.0], [3.0, 0.0], [0.0, 3.0]]);
        assert!((c[0] - 1.0).abs() < 1e-15 && (c[1] - 1.0).abs() < 1e-15, "{c:?}");
        // Degenerate: the vertex mean.
        assert_eq!(centroid(&[[0.0, 0.0], [2.0, 0.0]]), [1.0, 0.0]);
    }
}
