//! How a proposal picks its cells: the move scheme (one cell, or a
//! fraction of the tissue together), the order cells take turns in, and how
//! many cells a collective proposal moves. Data and names only; the engine
//! draws from them.

use serde::{Deserialize, Serialize};

/// How cells are picked for one proposal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum MoveScheme {
    /// The paper's move: `max(1, round(fraction · N))` distinct cells move together
    /// and the configuration is accepted or rejected as a whole.
    Collective {
        /// Fraction of cells moved per proposal, in (0, 1].
        fraction: f64,
    },
    /// One cell per proposal.
    Single,
}

/// The order in which cells are picked for proposals.
///
/// Every order picks cells independently of the tissue's state, and each
/// proposal is a Metropolis step with a symmetric displacement, which
/// leaves the Boltzmann distribution invariant; so does any sequence of
/// them. The orders differ in dynamics (how cells take turns) and in speed
/// (how often the data a proposal reads is still in the caches).
/// A scenario names one (`monte_carlo.pick: uniform | sweep`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PickOrder {
    /// Each proposal picks its cells uniformly at random (the paper's).
    #[default]
    Uniform,
    /// Cells take turns in ascending id order, cyclically (a systematic
    /// scan): consecutive proposals move neighbouring cells when ids follow
    /// a space-filling curve, as [`crate::placement::uniform_random`]
    /// assigns them, so their data stay in the caches. A collective
    /// proposal moves the next `m` cells in that order.
    Sweep,
}

impl PickOrder {
    /// Every order, in the order of their names.
    pub const ALL: [PickOrder; 2] = [PickOrder::Uniform, PickOrder::Sweep];

    /// The stable name (`uniform`, `sweep`).
    pub fn name(self) -> &'static str {
        match self {
            PickOrder::Uniform => "uniform",
            PickOrder::Sweep => "sweep",
        }
    }

    /// The order of a name, if any.
    pub fn from_name(name: &str) -> Option<PickOrder> {
        PickOrder::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// How many cells a collective proposal moves when `fraction · N` is not a
/// whole number (the paper: "~1% of the cells are randomly chosen").
///
/// ```math
/// \text{rounded: } m = \max(1, \operatorname{round}(fN)), \qquad
/// \text{stochastic: } m = \lfloor fN \rfloor + B, \; B \sim \text{Bernoulli}(fN - \lfloor fN \rfloor)
/// ```
///
/// Under `rounded` a cell's chance to move per acceptance, m/N, jumps by
/// about ±6 % wherever `fN` crosses a half-integer (N = 850, 950, … at
/// f = 0.01), and every per-acceptance speed and MSD follows the jump;
/// under `stochastic` its mean is exactly `f` at every N (m is still at
/// least 1). A scenario names one (`monte_carlo.collective_count`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollectiveCount {
    /// `max(1, round(f N))` cells (today's reading; no random draw).
    #[default]
    Rounded,
    /// `⌊fN⌋` or `⌊fN⌋ + 1` cells, the latter with probability `fN − ⌊fN⌋`
    /// (one uniform draw per proposal from the run's stream), at least 1.
    Stochastic,
}

impl CollectiveCount {
    /// Every reading, in the order of their names.
    pub const ALL: [CollectiveCount; 2] = [CollectiveCount::Rounded, CollectiveCount::Stochastic];

    /// The stable name (`rounded`, `stochastic`).
    pub fn name(self) -> &'static str {
        match self {
            CollectiveCount::Rounded => "rounded",
            CollectiveCount::Stochastic => "stochastic",
        }
    }

    /// The reading of a name, if any.
    pub fn from_name(name: &str) -> Option<CollectiveCount> {
        CollectiveCount::ALL.into_iter().find(|k| k.name() == name)
    }
}
