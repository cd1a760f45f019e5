//! Frame files for ParaView: one VTK XML unstructured grid per frame
//! (`.vtu`, ASCII) and the `.pvd` collection that lists them with their
//! times, and the reader of our own frames (for `tessera movie`).
//!
//! A frame's points are the polygon vertices (each cell has its own, so a
//! vertex shared by three cells appears three times; z = 0), its cells are
//! VTK polygons (type 7), one per tissue cell, and its cell data are the
//! arrays of [`CELL_ARRAYS`]. The field data hold `TimeValue` (h) and
//! `acceptance`. Floats are written shortest-round-trip, so a reader gets
//! back the engine's values bit for bit. Type names and fate codes are in
//! a comment at the top; `type` indexes the scenario's `cell_types`, `fate`
//! is [`FateKind::code`].
//!
//! Written by hand rather than with `vtkio`: the format we need is a few
//! dozen lines of text, `vtkio`'s current release is a pre-release and its
//! stable one pulls old dependencies, and a writer of our own keeps the
//! bytes under our control (the same run gives the same files).

use crate::frame::{Frame, FrameCell};
use std::fmt::Write as _;
use tessera_core::state::FateKind;

/// VTK's cell type code of a polygon.
pub const VTK_POLYGON: u8 = 7;

/// The per-cell data arrays of a frame, in file order: name, VTK type, meaning.
pub const CELL_ARRAYS: [(&str, &str, &str); 10] = [
    ("id", "Int64", "stable cell id"),
    ("type", "Int32", "cell type: index into the scenario's cell_types"),
    ("area", "Float64", "area (µm²)"),
    ("perimeter", "Float64", "perimeter (µm)"),
    ("shape_index", "Float64", "P/√A (1)"),
    ("energy", "Float64", "the cell's Eq. 1 energy (ε)"),
    ("age", "Float64", "time since birth (h)"),
    (
        "parent",
        "Int64",
        "mother cell's id, −1 for cells of the initial tissue",
    ),
    ("fate", "UInt8", "0 normal, 1 dying, 2 dividing, 3 protected"),
    ("phantom", "UInt8", "1 for cells of a phantom type"),
];

/// The file name of the frame at `acceptance`, inside `frames/`.
pub fn frame_file_name(acceptance: u64) -> String {
    format!("frame_{acceptance}.vtu")
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace("--", "- -")
}

fn unesc(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

fn array<T: std::fmt::Display>(
    o: &mut String,
    ty: &str,
    name: &str,
    comps: usize,
    values: impl Iterator<Item = T>,
) {
    let _ = write!(o, "        <DataArray type=\"{ty}\" Name=\"{name}\"");
    if comps > 1 {
        let _ = write!(o, " NumberOfComponents=\"{comps}\"");
    }
    o.push_str(" format=\"ascii\">");
    for (i, v) in values.enumerate() {
        if i > 0 {
            o.push(' ');
        }
        let _ = write!(o, "{v}");
    }
    o.push_str("</DataArray>\n");
}

/// The `.vtu` text of a frame.
pub fn write_vtu(frame: &Frame) -> String {
    let n_points: usize = frame.cells.iter().map(|c| c.polygon.len()).sum();
    let mut o = String::with_capacity(200 * n_points + 1024);
    o.push_str("<?xml version=\"1.0\"?>\n");
    let types: Vec<String> = frame
        .cell_types
        .iter()
        .enumerate()
        .map(|(k, n)| format!("{k} {}", esc(n)))
        .collect();
    let _ = writeln!(
        o,
        "<!-- tessera frame: acceptance {}, {} h; cell types: {}; fate: 0 normal, 1 dying, 2 dividing, 3 protected -->",
        frame.acceptance,
        frame.hours,
        types.join(", ")
    );
    o.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    o.push_str("  <UnstructuredGrid>\n");
    o.push_str("    <FieldData>\n");
    let _ = writeln!(
        o,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>",
        frame.hours
    );
    let _ = writeln!(
        o,
        "      <DataArray type=\"Int64\" Name=\"acceptance\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>",
        frame.acceptance
    );
    o.push_str("    </FieldData>\n");
    let _ = writeln!(
        o,
        "    <Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{}\">",
        frame.cells.len()
    );
    o.push_str("      <Points>\n");
    let coords = frame
        .cells
        .iter()
        .flat_map(|c| c.polygon.iter().flat_map(|p| [p[0], p[1], 0.0]));
    array(&mut o, "Float64", "points", 3, coords);
    o.push_str("      </Points>\n      <Cells>\n");
    array(&mut o, "Int64", "connectivity", 1, 0..n_points);
    let offsets = frame.cells.iter().scan(0usize, |s, c| {
        *s += c.polygon.len();
        Some(*s)
    });
    array(&mut o, "Int64", "offsets", 1, offsets);
    array(
        &mut o,
        "UInt8",
        "types",
        1,
        frame.cells.iter().map(|_| VTK_POLYGON),
    );
    o.push_str("      </Cells>\n      <CellData Scalars=\"shape_index\">\n");
    let cells = &frame.cells;
    let f = |g: fn(&FrameCell) -> f64| cells.iter().map(g);
    array(&mut o, "Int64", "id", 1, cells.iter().map(|c| c.id as i64));
    array(&mut o, "Int32", "type", 1, cells.iter().map(|c| c.cell_type));
    array(&mut o, "Float64", "area", 1, f(|c| c.area));
    array(&mut o, "Float64", "perimeter", 1, f(|c| c.perimeter));
    array(&mut o, "Float64", "shape_index", 1, f(|c| c.shape));
    array(&mut o, "Float64", "energy", 1, f(|c| c.energy));
    array(&mut o, "Float64", "age", 1, f(|c| c.age_hours));
    let parent = cells.iter().map(|c| c.parent.map_or(-1, i64::from));
    array(&mut o, "Int64", "parent", 1, parent);
    array(&mut o, "UInt8", "fate", 1, cells.iter().map(|c| c.fate.code()));
    array(
        &mut o,
        "UInt8",
        "phantom",
        1,
        cells.iter().map(|c| u8::from(c.phantom)),
    );
    o.push_str("      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    o
}

/// The `.pvd` collection text: `(hours, file relative to the .pvd)` per frame.
pub fn write_pvd(frames: &[(f64, String)]) -> String {
    let mut o = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (hours, file) in frames {
        let _ = writeln!(
            o,
            "    <DataSet timestep=\"{hours}\" group=\"\" part=\"0\" file=\"{}\"/>",
            esc(file)
        );
    }
    o.push_str("  </Collection>\n</VTKFile>\n");
    o
}

/// Why a frame file cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum VtuError {
    /// The text ends early (a file cut short, e.g. by a kill during a copy).
    #[error("the file is incomplete (no closing `</VTKFile>`): it was cut short")]
    Truncated,
    /// An array this reader needs is missing.
    #[error("no `{0}` data array: not a tessera frame")]
    Missing(&'static str),
    /// A value does not parse or an array has the wrong length.
    #[error("data array `{name}`: {what}")]
    Bad {
        /// The array.
        name: String,
        /// What is wrong.
        what: String,
    },
}

/// The content of `<DataArray ... Name="name" ...>` … `</DataArray>`.
fn data_array<'a>(text: &'a str, name: &'static str) -> Result<&'a str, VtuError> {
    let key = format!("Name=\"{name}\"");
    let mut rest = text;
    while let Some(i) = rest.find("<DataArray") {
        rest = &rest[i..];
        let close = rest.find('>').ok_or(VtuError::Truncated)?;
        let tag = &rest[..close];
        let body = &rest[close + 1..];
        let end = body.find("</DataArray>").ok_or(VtuError::Truncated)?;
        if tag.contains(&key) {
            return Ok(&body[..end]);
        }
        rest = &body[end..];
    }
    Err(VtuError::Missing(name))
}

fn numbers<T: std::str::FromStr>(
    text: &str,
    name: &'static str,
    len: Option<usize>,
) -> Result<Vec<T>, VtuError> {
    let v: Vec<T> = text
        .split_ascii_whitespace()
        .map(|w| {
            w.parse().map_err(|_| VtuError::Bad {
                name: name.into(),
                what: format!("`{w}` is not a number of the array's type"),
            })
        })
        .collect::<Result<_, _>>()?;
    match len {
        Some(n) if v.len() != n => Err(VtuError::Bad {
            name: name.into(),
            what: format!("{} values, expected {n}", v.len()),
        }),
        _ => Ok(v),
    }
}

/// Read a frame written by [`write_vtu`]. Centroids and generators, which
/// the file does not hold, are the polygon centroids; type names come from
/// the header comment (empty when absent).
pub fn read_vtu(text: &str) -> Result<Frame, VtuError> {
    if !text.trim_end().ends_with("</VTKFile>") {
        return Err(VtuError::Truncated);
    }
    let hours: f64 = numbers(data_array(text, "TimeValue")?, "TimeValue", Some(1))?[0];
    let acceptance: u64 = numbers(data_array(text, "acceptance")?, "acceptance", Some(1))?[0];
    let offsets: Vec<usize> = numbers(data_array(text, "offsets")?, "offsets", None)?;
    let n = offsets.len();
    let coords: Vec<f64> = numbers(data_array(text, "points")?, "points", None)?;
    let conn: Vec<usize> = numbers(data_array(text, "connectivity")?, "connectivity", None)?;
    let ids: Vec<i64> = numbers(data_array(text, "id")?, "id", Some(n))?;
    let types: Vec<u32> = numbers(data_array(text, "type")?, "type", Some(n))?;
    let float = |name: &'static str| -> Result<Vec<f64>, VtuError> {
        numbers(data_array(text, name)?, name, Some(n))
    };
    let (area, perimeter, shape, energy, age) = (
        float("area")?,
        float("perimeter")?,
        float("shape_index")?,
        float("energy")?,
        float("age")?,
    );
    let parent: Vec<i64> = numbers(data_array(text, "parent")?, "parent", Some(n))?;
    let fate: Vec<u8> = numbers(data_array(text, "fate")?, "fate", Some(n))?;
    let phantom: Vec<u8> = numbers(data_array(text, "phantom")?, "phantom", Some(n))?;
    let bad = |name: &str, what: String| VtuError::Bad {
        name: name.into(),
        what,
    };
    let mut cells = Vec::with_capacity(n);
    let mut start = 0;
    for k in 0..n {
        let end = offsets[k];
        if end < start || end > conn.len() {
            return Err(bad(
                "offsets",
                format!("offset {end} out of order or beyond the connectivity"),
            ));
        }
        let polygon = conn[start..end]
            .iter()
            .map(|&p| match coords.get(3 * p..3 * p + 2) {
                Some(xy) => Ok([xy[0], xy[1]]),
                None => Err(bad("connectivity", format!("point {p} does not exist"))),
            })
            .collect::<Result<Vec<_>, _>>()?;
        start = end;
        let c = crate::frame::centroid(&polygon);
        cells.push(FrameCell {
            id: u32::try_from(ids[k]).map_err(|_| bad("id", format!("{} is not a cell id", ids[k])))?,
            parent: u32::try_from(parent[k]).ok(),
            cell_type: types[k],
            phantom: phantom[k] != 0,
            generator: c,
            centroid: c,
            area: area[k],
            perimeter: perimeter[k],
            shape: shape[k],
            energy: energy[k],
            age_hours: age[k],
            fate: FateKind::from_code(fate[k])
                .ok_or_else(|| bad("fate", format!("unknown code {}", fate[k])))?,
            polygon,
        });
    }
    let cell_types = text
        .find("cell types: ")
        .and_then(|i| text[i + 12..].split("; fate").next())
        .map(|list| {
            list.split(", ")
                .filter_map(|s| s.split_once(' ').map(|(_, name)| unesc(name)))
                .collect()
        })
        .unwrap_or_default();
    Ok(Frame {
        acceptance,
        hours,
        cell_types,
        cells,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        let cell = |id, poly: Vec<[f64; 2]>, fate| FrameCell {
            id,
            parent: if id == 2 { Some(1) } else { None },
            cell_type: id - 1,
            phantom: id == 2,
            generator: [0.5, 0.5],
            centroid: crate::frame::centroid(&poly),
            area: 1.0,
            perimeter: 4.0,
            shape: 4.0,
            energy: -0.1 * id as f64,
            age_hours: 0.025,
            fate,
            polygon: poly,
        };
        Frame {
            acceptance: 7,
            hours: 0.175,
            cell_types: vec!["a".into(), "b & c".into()],
            cells: vec![
                cell(
                    1,
                    vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
                    FateKind::Dying,
                ),
                cell(
                    2,
                    vec![[1.0, 0.0], [2.0, 0.0], [1.5, 1.0 / 3.0]],
                    FateKind::Protected,
                ),
            ],
        }
    }

    #[test]
    fn a_frame_reads_back_as_written() {
        let f = frame();
        let text = write_vtu(&f);
        assert!(
            text.contains("NumberOfPoints=\"7\" NumberOfCells=\"2\""),
            "{text}"
        );
        assert!(text.contains("Name=\"offsets\" format=\"ascii\">4 7<"), "{text}");
        let back = read_vtu(&text).unwrap();
        assert_eq!(back.cell_types, vec!["a".to_string(), "b & c".to_string()]);
        assert_eq!(back.acceptance, 7);
        assert_eq!(back.hours, 0.175);
        for (a, b) in f.cells.iter().zip(&back.cells) {
            assert_eq!(a.polygon, b.polygon);
            assert_eq!(
                (a.id, a.parent, a.fate, a.phantom, a.cell_type),
                (b.id, b.parent, b.fate, b.phantom, b.cell_type)
            );
            assert_eq!((a.energy, a.area, a.age_hours), (b.energy, b.area, b.age_hours));
        }
    }

    #[test]
    fn a_cut_file_or_a_foreign_one_is_an_error() {
        let text = write_vtu(&frame());
        let cut = &text[..text.len() / 2];
        assert!(matches!(read_vtu(cut), Err(VtuError::Truncated)));
        let foreign = text.replace("Name=\"fate\"", "Name=\"other\"");
        assert!(matches!(read_vtu(&foreign), Err(VtuError::Missing("fate"))));
        let bad = text.replace(">4 7<", ">4 x<");
        assert!(read_vtu(&bad).unwrap_err().to_string().contains("offsets"));
    }

    #[test]
    fn the_pvd_lists_every_frame_with_its_time() {
        let p = write_pvd(&[
            (0.0, "frames/frame_0.vtu".into()),
            (2.5, "frames/frame_100.vtu".into()),
        ]);
        assert!(p.contains("<DataSet timestep=\"2.5\" group=\"\" part=\"0\" file=\"frames/frame_100.vtu\"/>"));
        assert_eq!(p.matches("<DataSet").count(), 2);
    }
}
