//! The [`Observer`] extension trait: measurements taken during a run.
//!
//! Observers only read. They contribute columns to the time series and
//! key/value pairs to the run summary; the CLI writes both to disk.

use crate::cell::{CellRecord, Mechanics};
use crate::checkpoint::PluginState;
use crate::engine::Engine;
use crate::geometry::{CellId, Tessellation};

/// Read-only view of the running simulation.
pub struct ObserverContext<'a> {
    engine: &'a Engine,
}

impl<'a> ObserverContext<'a> {
    /// View an engine.
    pub fn new(engine: &'a Engine) -> Self {
        ObserverContext { engine }
    }
    /// The tessellation (positions and clipped polygons).
    pub fn tessellation(&self) -> &'a Tessellation {
        self.engine.tessellation()
    }
    /// Record of a live cell.
    pub fn cell(&self, id: CellId) -> &'a CellRecord {
        self.engine.cell(id)
    }
    /// Effective mechanics of a live cell.
    pub fn mechanics(&self, id: CellId) -> &'a Mechanics {
        self.engine.mechanics(id)
    }
    /// Cached energy of one cell (ε).
    pub fn cell_energy(&self, id: CellId) -> f64 {
        self.engine.cell_energy(id)
    }
    /// Running total energy (ε).
    pub fn total_energy(&self) -> f64 {
        self.engine.total_energy()
    }
    /// Accepted configurations so far.
    pub fn acceptances(&self) -> u64 {
        self.engine.stats().accepted
    }
    /// Iterations (proposals) so far.
    pub fn iterations(&self) -> u64 {
        self.engine.stats().proposals
    }
    /// Physical time so far (hours), from the acceptance-to-minutes mapping.
    pub fn hours(&self) -> f64 {
        self.engine.hours()
    }
    /// The whole engine, for observers that need more.
    pub fn engine(&self) -> &'a Engine {
        self.engine
    }
}

/// A measurement plugin. All hooks have no-op defaults.
pub trait Observer: Send {
    /// Names of the time-series columns this observer contributes.
    fn columns(&self) -> Vec<String> {
        Vec::new()
    }
    /// Append one value per column for the current sample.
    fn sample(&mut self, _ctx: &ObserverContext<'_>, _row: &mut Vec<f64>) {}
    /// Called after every accepted configuration (keep it cheap).
    fn on_accept(&mut self, _ctx: &ObserverContext<'_>) {}
    /// Key/value pairs for the run summary, at the end of a run.
    fn summary(&self, _ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        Vec::new()
    }
    /// A failure the observer could not report otherwise (it then writes `NaN`
    /// into its columns). The run loop polls it after every hook call and stops
    /// with `StopReason::PluginFailed`.
    fn failure(&self) -> Option<String> {
        None
    }
    /// The observer's accumulated state for a checkpoint. `Ok(None)` (the
    /// default) means it has none: a stateless observer. An observer that
    /// accumulates (origins, running sums, maxima) must save everything
    /// [`Observer::restore_state`] needs to continue bit for bit, e.g.
    /// `PluginState::encode(self)` on a serde-derived struct. `Err` turns
    /// checkpoints off for the run (logged).
    fn save_state(&self) -> Result<Option<PluginState>, String> {
        Ok(None)
    }
    /// Continue from what [`Observer::save_state`] returned.
    fn restore_state(&mut self, _state: &PluginState) -> Result<(), String> {
        Ok(())
    }
}
