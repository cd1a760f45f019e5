//! The [`FateRule`] extension trait: mechanosensitive death and division.
//!
//! A rule *decides*; the engine *mutates*. A rule maps a cell to death and
//! division probabilities for one fate cycle; the engine draws the random
//! numbers, marks cells, runs the transition and edits the tessellation.

use crate::cell::{CellRecord, Mechanics};
use crate::geometry::CellGeometry;

/// What a rule decides for one cell in one cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FateEvent {
    /// The cell is marked for death.
    Death,
    /// The cell is marked for division.
    Division,
}

/// Mean properties of the relaxed tissue, `X_m` in Table 1 of the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceMeans {
    /// Mean area `A_m` (µm²).
    pub area: f64,
    /// Mean perimeter `P_m` (µm).
    pub perimeter: f64,
    /// Mean shape index `S_m = P/√A` (dimensionless).
    pub shape: f64,
}

/// Everything a fate rule may read about one cell.
#[non_exhaustive]
pub struct FateContext<'a> {
    /// The cell's record (id, type, parent, birth time).
    pub cell: &'a CellRecord,
    /// Its clipped Voronoi polygon.
    pub geometry: &'a CellGeometry,
    /// Its effective mechanical parameters.
    pub mechanics: &'a Mechanics,
    /// Current time in acceptances.
    pub now: u64,
    /// `X_m` of the relaxed initial state.
    pub means: &'a ReferenceMeans,
    /// `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
}

/// Death and division probabilities for one cycle; each must lie in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FateProbabilities {
    /// Probability of being marked for death this cycle.
    pub death: f64,
    /// Probability of being marked for division this cycle.
    pub division: f64,
}

/// A death-and-division rule.
pub trait FateRule: Send + Sync {
    /// Probabilities for one cell this cycle.
    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities;

    /// Turn probabilities into a decision given two uniform draws in `[0, 1)`
    /// supplied by the engine. Death is tested first.
    fn decide(&self, ctx: &FateContext<'_>, u_death: f64, u_division: f64) -> Option<FateEvent> {
        let p = self.probabilities(ctx);
        if u_death < p.death {
            Some(FateEvent::Death)
        } else if u_division < p.division {
            Some(FateEvent::Division)
        } else {
            None
        }
    }
}
