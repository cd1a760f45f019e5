//! The `#[repr(C)]` data of interface version 1, unchanged since: what a
//! fate rule, an energy term and an observer of interface 1 receive, and
//! the catalogue entry of a model. A version-2 Tessera still passes these to
//! version-1 plugins, so none of them may change (add new types instead;
//! version 2's are in `view.rs` and `describe.rs`).

use abi_stable::std_types::{RSlice, RString};
use abi_stable::StableAbi;

/// One cell as a fate rule of interface version 1 sees it (the host's
/// `FateContext`). Version 2 rules get a [`crate::CellView`] and a
/// [`crate::Tissue`] instead.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct FateInput {
    /// Stable cell id.
    pub id: u32,
    /// Cell type index.
    pub cell_type: u16,
    /// Whether the cell was born by division (then `parent` is its mother).
    pub has_parent: bool,
    /// Mother cell id (0 when `has_parent` is false).
    pub parent: u32,
    /// Birth time (acceptances; 0 for initial cells).
    pub birth: u64,
    /// Current time (acceptances).
    pub now: u64,
    /// Area of the clipped Voronoi polygon (µm²).
    pub area: f64,
    /// Perimeter (µm).
    pub perimeter: f64,
    /// Number of polygon edges (walls included).
    pub sides: u32,
    /// Cortex stiffness `k` (ε/µm²).
    pub stiffness: f64,
    /// Adhesion `γ` (ε/µm).
    pub adhesion: f64,
    /// Pressure coefficient `λ` (ε).
    pub pressure: f64,
    /// Mean area of the relaxed tissue `A_m` (µm²).
    pub mean_area: f64,
    /// Mean perimeter `P_m` (µm).
    pub mean_perimeter: f64,
    /// Mean shape index `S_m` (1).
    pub mean_shape: f64,
    /// `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
}

/// Death and division probabilities for one fate cycle, each in `[0, 1]`.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct FateOutput {
    /// Probability of being marked for death this cycle.
    pub death: f64,
    /// Probability of being marked for division this cycle.
    pub division: f64,
}

/// One cell as an energy term sees it (the host's `EnergyContext`, without neighbours).
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct EnergyInput {
    /// Stable cell id.
    pub id: u32,
    /// Area (µm²).
    pub area: f64,
    /// Perimeter (µm).
    pub perimeter: f64,
    /// Number of polygon edges.
    pub sides: u32,
    /// Cortex stiffness `k` (ε/µm²).
    pub stiffness: f64,
    /// Adhesion `γ` (ε/µm).
    pub adhesion: f64,
    /// Pressure coefficient `λ` (ε).
    pub pressure: f64,
    /// `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
}

/// One live cell in an observer sample of interface version 1.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct CellSnapshot {
    /// Stable cell id.
    pub id: u32,
    /// Cell type index.
    pub cell_type: u16,
    /// Birth time (acceptances).
    pub birth: u64,
    /// Generator position x (µm).
    pub x: f64,
    /// Generator position y (µm).
    pub y: f64,
    /// Area (µm²).
    pub area: f64,
    /// Perimeter (µm).
    pub perimeter: f64,
}

/// The running simulation as an observer of interface version 1 sees it.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug)]
pub struct ObserverInput<'a> {
    /// Accepted configurations so far (the time axis).
    pub acceptances: u64,
    /// Proposals so far.
    pub iterations: u64,
    /// Physical time (hours).
    pub hours: f64,
    /// Total energy (ε).
    pub total_energy: f64,
    /// Every live cell, in tessellation order.
    pub cells: RSlice<'a, CellSnapshot>,
}

/// Kind of a model in a plugin.
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// A [`crate::UserFateRule`].
    Fate,
    /// A [`crate::UserEnergyTerm`].
    Energy,
    /// A [`crate::UserObserver`].
    Observer,
}

impl ModelKind {
    /// "fate rule", "energy term" or "observer".
    pub fn as_str(self) -> &'static str {
        match self {
            ModelKind::Fate => "fate rule",
            ModelKind::Energy => "energy term",
            ModelKind::Observer => "observer",
        }
    }
}

/// One entry of a plugin's catalogue.
#[repr(C)]
#[derive(StableAbi, Clone, Debug)]
pub struct ModelInfo {
    /// Kind.
    pub kind: ModelKind,
    /// Name used in scenarios.
    pub name: RString,
    /// One-line description.
    pub description: RString,
}
