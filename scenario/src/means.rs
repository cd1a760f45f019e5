//! `X_m` from a state file (`reference_means: FromState(path: …)`): the
//! all-cell means of area, perimeter and shape index of the real cells of a
//! saved tissue, computed exactly as `FromInitial` computes them for the
//! run's own initial state (the state re-tessellated in its own domain,
//! [`ReferenceMeans::of_cells`]), so `FromState` of the state a run starts
//! from gives the same bits as `FromInitial`.
//!
//! The paper (reading R8): `X_m` are "the mean properties of all the cells
//! extracted from the initial optimization" — for a run that starts from a
//! later state (a compression after homeostasis) that is a different tissue
//! from the run's own start.

use std::collections::BTreeSet;
use std::path::Path;
use tessera_core::cell::CellType;
use tessera_core::fate::ReferenceMeans;
use tessera_core::geometry::{CellId, Polygon, Tessellation, Vec2};

/// The means of the real cells of the state at `path`. A cell is a phantom
/// if its type is a phantom type of the scenario (`cell_types`) or, for a
/// type the scenario does not define, of the state file.
pub(crate) fn means_of_state(path: &Path, cell_types: &[CellType]) -> Result<ReferenceMeans, String> {
    let state = crate::initial::read_state(path)?;
    let vertices: Vec<Vec2> = state.domain.iter().map(|&[x, y]| Vec2::new(x, y)).collect();
    let domain = Polygon::new(vertices).map_err(|e| {
        format!(
            "{}: the state's domain is not a valid polygon: {e}",
            path.display()
        )
    })?;
    let phantom_type = |name: &str| match cell_types.iter().find(|t| t.name == name) {
        Some(t) => t.phantom,
        None => state.phantom_types.iter().any(|p| p == name),
    };
    let phantoms: BTreeSet<CellId> = state
        .cells
        .iter()
        .filter(|c| phantom_type(&c.cell_type))
        .map(|c| c.id)
        .collect();
    let gens: Vec<(CellId, Vec2)> = state.cells.iter().map(|c| (c.id, Vec2::new(c.x, c.y))).collect();
    if gens.len() == phantoms.len() {
        return Err(format!("{}: the state has no real cells", path.display()));
    }
    let tess = Tessellation::new(domain, &gens)
        .map_err(|e| format!("{}: cannot tessellate the state: {e}", path.display()))?;
    Ok(ReferenceMeans::of_cells(&tess, |id| !phantoms.contains(&id)))
}
