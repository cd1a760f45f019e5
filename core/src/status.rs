//! Plain data the engine reports and saves: the run's counters ([`Stats`]),
//! the fate cycle's event counters ([`FateCounts`]) and where each cell is in
//! its fate ([`FateStatus`], and [`FateKind`], the name a state file and a
//! frame give it).
//!
//! A leaf: it imports nothing from the crate, so the engine, the checkpoint
//! and the run loop can all use these types without importing each other.

use serde::{Deserialize, Serialize};

/// Counters over the whole run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    /// Iterations (proposals) made.
    pub proposals: u64,
    /// Proposals accepted.
    pub accepted: u64,
    /// Proposals rejected by the Metropolis test.
    pub rejected_metropolis: u64,
    /// Proposals rejected because a moved generator would leave the domain.
    pub rejected_outside: u64,
    /// Proposals rejected because a moved generator would coincide with another one.
    pub rejected_coincident: u64,
    /// Proposals rejected because the energy change was not finite.
    pub rejected_degenerate: u64,
    /// Generators moved by the boundary when it changed the domain (a wall pushing them).
    #[serde(default)]
    pub repositioned: u64,
    /// Domain changes the boundary asked for that could not be applied (logged).
    #[serde(default)]
    pub domain_updates_refused: u64,
}

/// Where a cell is in its fate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FateStatus {
    /// Not marked.
    Normal,
    /// Marked for death; deleted at `ends` (acceptances).
    Dying {
        /// Acceptance count at which the cell is deleted.
        ends: u64,
    },
    /// Marked for division; divides at `ends` (acceptances).
    Dividing {
        /// Acceptance count at which the cell divides.
        ends: u64,
    },
}

/// The fate state of a cell as files report it (`final.state.json`, frames,
/// the per-cell table): [`FateStatus`] plus `Protected`, a daughter that may
/// not be marked for death yet (`fate_cycle.protect_cycles`). Written in
/// lower case (`"dying"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FateKind {
    /// Not marked, not protected.
    #[default]
    Normal,
    /// Marked for death: shrinking under `dying_pressure` until deleted.
    Dying,
    /// Marked for division: rounding up (stiffer, less adhesive) until it divides.
    Dividing,
    /// A daughter that cannot be marked for death before its protection ends.
    Protected,
}

impl FateKind {
    /// Every kind, in the order of their codes ([`FateKind::code`]).
    pub const ALL: [FateKind; 4] = [
        FateKind::Normal,
        FateKind::Dying,
        FateKind::Dividing,
        FateKind::Protected,
    ];

    /// The lower-case name, as files write it.
    pub fn as_str(self) -> &'static str {
        match self {
            FateKind::Normal => "normal",
            FateKind::Dying => "dying",
            FateKind::Dividing => "dividing",
            FateKind::Protected => "protected",
        }
    }

    /// A small integer for formats without strings (VTU cell data): 0 normal,
    /// 1 dying, 2 dividing, 3 protected.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The kind of a [`FateKind::code`].
    pub fn from_code(code: u8) -> Option<FateKind> {
        FateKind::ALL.get(code as usize).copied()
    }

    /// Whether this is [`FateKind::Normal`] (for `skip_serializing_if`).
    pub fn is_normal(&self) -> bool {
        *self == FateKind::Normal
    }
}

/// Event counters of the fate cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FateCounts {
    /// Fate cycles run.
    pub cycles: u64,
    /// Cells deleted.
    pub deaths: u64,
    /// Cells replaced by two daughters.
    pub divisions: u64,
    /// Divisions abandoned because a daughter could not be placed (the mother stays).
    pub failed_divisions: u64,
}
