//! The [`EnergyTerm`] extension trait: one term of the cell energy.
//!
//! The total energy is `E = Σ_i Σ_terms e_term(i)`. A term sees one cell at a
//! time through an [`EnergyContext`]; the engine recomputes only the cells a
//! move touches, so a term must depend on nothing but the context.

use crate::cell::Mechanics;
use crate::geometry::{CellGeometry, CellId};
use crate::quantity::Quantities;

/// Everything an energy term may read about one cell.
///
/// New fields may be added; plugins that construct nothing from it keep working.
#[non_exhaustive]
pub struct EnergyContext<'a> {
    /// The cell.
    pub id: CellId,
    /// Its clipped Voronoi polygon.
    pub geometry: &'a CellGeometry,
    /// Its effective mechanical parameters (type values, possibly modified by a fate transition).
    pub mechanics: &'a Mechanics,
    /// Mean area available to each cell, `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
    pub(crate) all_mechanics: &'a [Mechanics],
}

impl<'a> EnergyContext<'a> {
    /// Build a context. `all_mechanics` is indexed by [`CellId`] and must cover every neighbour.
    pub fn new(
        id: CellId,
        geometry: &'a CellGeometry,
        all_mechanics: &'a [Mechanics],
        reference_area: f64,
    ) -> Self {
        EnergyContext {
            id,
            geometry,
            mechanics: &all_mechanics[id as usize],
            reference_area,
            all_mechanics,
        }
    }

    /// Effective mechanical parameters of another (neighbouring) cell.
    pub fn mechanics_of(&self, id: CellId) -> &Mechanics {
        &self.all_mechanics[id as usize]
    }
}

/// One additive term of the cell energy (ε).
pub trait EnergyTerm: Send + Sync {
    /// Energy contribution of one cell (ε). Must be finite for any cell of positive area.
    fn cell_energy(&self, ctx: &EnergyContext<'_>) -> f64;

    /// A failure the term could not report through `cell_energy` (e.g. a panic
    /// caught at a dynamic-library boundary; the term must then return `NaN`).
    /// The engine asks for it whenever a non-finite energy appears, and the
    /// run stops with `StopReason::PluginFailed`. Built-in terms never fail.
    fn failure(&self) -> Option<String> {
        None
    }

    /// The per-cell quantities this term reads ([`crate::quantity`]).
    /// Default: none declared. A term reading the polygon declares
    /// [`Quantities::GEOMETRY`] (always maintained; documentation only).
    fn needs(&self) -> Quantities {
        Quantities::NONE
    }
}
