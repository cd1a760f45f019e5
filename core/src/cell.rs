//! Cell types, per-cell mechanical parameters and per-cell records.

use crate::geometry::CellId;
use serde::{Deserialize, Serialize};

/// Index of a cell type in the scenario's type table.
pub type CellTypeId = u16;

/// Mechanical parameters of Eq. 1 for one cell.
///
/// ```math
/// E_i = \tfrac12 k (P_i - 2\sqrt{\pi A_i})^2 - \tfrac12 \sum_j \gamma_{ij} l_{ij} - \lambda \log(A_i / A_0)
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mechanics {
    /// Cortex stiffness `k` (ε/µm²).
    pub stiffness: f64,
    /// Adhesion coefficient `γ` (ε/µm); an interface uses the lower of its two cells' values.
    pub adhesion: f64,
    /// Internal pressure coefficient `λ` (ε).
    pub pressure: f64,
}

impl Mechanics {
    /// Every problem with these values, as (field, what is wrong): `k` and
    /// `γ` must be ≥ 0, and all three finite (`λ` may be negative, as for
    /// phantom cells).
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut p = Vec::new();
        if !(self.stiffness >= 0.0 && self.stiffness.is_finite()) {
            p.push((
                "stiffness",
                format!("must be ≥ 0 and finite (ε/µm²), got {}", self.stiffness),
            ));
        }
        if !(self.adhesion >= 0.0 && self.adhesion.is_finite()) {
            p.push((
                "adhesion",
                format!("must be ≥ 0 and finite (ε/µm), got {}", self.adhesion),
            ));
        }
        if !self.pressure.is_finite() {
            p.push(("pressure", format!("must be finite (ε), got {}", self.pressure)));
        }
        p
    }
}

/// A named cell type.
#[derive(Clone, Debug, PartialEq)]
pub struct CellType {
    /// Stable name used in scenarios and state files.
    pub name: String,
    /// Mechanical parameters of cells of this type.
    pub mechanics: Mechanics,
    /// Phantom cells (the paper's "Expansion Configuration") are placeholders
    /// for empty space: the fate cycle never tests them (they never die or
    /// divide) and population counts leave them out. Their mechanics are
    /// ordinary Eq. 1 parameters (typically `k = γ = 0`, `λ < 0`); the energy
    /// terms do not know about the flag.
    pub phantom: bool,
}

impl CellType {
    /// A real (non-phantom) cell type.
    pub fn new(name: impl Into<String>, mechanics: Mechanics) -> CellType {
        CellType {
            name: name.into(),
            mechanics,
            phantom: false,
        }
    }
}

/// Bookkeeping for one live cell.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellRecord {
    /// Stable id (also the generator id in the tessellation).
    pub id: CellId,
    /// Cell type.
    pub cell_type: CellTypeId,
    /// Mother cell, if the cell was born by division.
    pub parent: Option<CellId>,
    /// Birth time in acceptances (0 for initial cells).
    pub birth: u64,
}
