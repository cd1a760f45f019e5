//! The [`Boundary`] extension trait: the domain the cells live in.

use crate::geometry::{Polygon, Vec2};
use crate::quantity::Quantities;
use crate::saved::PluginState;

/// Read-only view given to a boundary after each accepted configuration.
#[non_exhaustive]
pub struct BoundaryContext<'a> {
    /// Accepted configurations so far.
    pub acceptances: u64,
    /// Iterations (proposals) so far.
    pub iterations: u64,
    /// Current domain.
    pub domain: &'a Polygon,
}

impl<'a> BoundaryContext<'a> {
    /// Build a context.
    pub fn new(acceptances: u64, iterations: u64, domain: &'a Polygon) -> Self {
        BoundaryContext {
            acceptances,
            iterations,
            domain,
        }
    }
}

/// The domain polygon and its walls. Moves that leave the domain are rejected by the engine.
pub trait Boundary: Send + Sync {
    /// The domain at the start of a run (counter-clockwise simple polygon, µm).
    fn initial_domain(&self) -> Polygon;

    /// Whether a generator may sit at `p`. Default: inside the current domain (closed).
    fn admits(&self, domain: &Polygon, p: Vec2) -> bool {
        domain.contains(p)
    }

    /// Optional hook after every iteration: return a new domain to move a wall.
    ///
    /// The engine first asks [`Boundary::reposition`] where every generator
    /// goes, moves them, then installs the domain; if any generator would
    /// still lie outside, the update is refused (logged) and the old domain
    /// is kept.
    fn update(&mut self, _ctx: &BoundaryContext<'_>) -> Option<Polygon> {
        None
    }

    /// Optional hook when the domain changes from `old` to `new`: where the
    /// generator at `p` goes. Default: it stays where it is.
    fn reposition(&self, _old: &Polygon, _new: &Polygon, p: Vec2) -> Vec2 {
        p
    }

    /// The boundary's state for a checkpoint (a moving wall's position and
    /// schedule). `Ok(None)` (the default): a static boundary with no state.
    /// `Err` turns checkpoints off for the run (logged).
    fn save_state(&self) -> Result<Option<PluginState>, String> {
        Ok(None)
    }
    /// Continue from what [`Boundary::save_state`] returned.
    fn restore_state(&mut self, _state: &PluginState) -> Result<(), String> {
        Ok(())
    }

    /// The per-cell quantities this boundary reads ([`crate::quantity`]).
    /// Default: none (a boundary sees the domain and generator positions).
    fn needs(&self) -> Quantities {
        Quantities::NONE
    }
}
