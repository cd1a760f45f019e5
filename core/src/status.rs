//! Plain data the engine reports and saves: the run's counters ([`Stats`]),
//! the fate cycle's event counters ([`FateCounts`]) and where each cell is in
//! its fate ([`FateStatus`]).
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
