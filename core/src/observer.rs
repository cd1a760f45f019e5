//! The [`Observer`] extension trait: measurements taken during a run.
//!
//! Observers only read. They contribute columns to the time series and
//! key/value pairs to the run summary; `tessera-runner` writes both to disk.

use crate::cell::{CellRecord, Mechanics};
use crate::engine::Engine;
use crate::geometry::{CellId, Tessellation, Vec2};
use crate::quantity::Quantities;
use crate::saved::PluginState;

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
    /// Centroid of a live cell's polygon (µm), if the engine maintains
    /// [`Quantities::CENTROID`] (`None` otherwise, or for an id not alive).
    pub fn centroid(&self, id: CellId) -> Option<Vec2> {
        self.engine.centroid(id)
    }
    /// Each energy term's contribution to a live cell's energy (ε), in the
    /// order of the scenario's energy terms, if the engine maintains
    /// [`Quantities::TERM_ENERGIES`] (`None` otherwise, or for an id not alive).
    pub fn term_energies(&self, id: CellId) -> Option<&'a [f64]> {
        self.engine.term_energies(id)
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

/// What a run is made of, told to each observer once before its columns are
/// asked for ([`Observer::prepare`]). New fields may be added.
#[non_exhaustive]
pub struct RunDescription<'a> {
    /// Names of the energy terms, in the order the engine sums them (a scenario's
    /// `energy` list: registered names, or model names of a plugin library).
    pub energy_terms: &'a [String],
}

impl<'a> RunDescription<'a> {
    /// Describe a run with these energy terms.
    pub fn new(energy_terms: &'a [String]) -> Self {
        RunDescription { energy_terms }
    }
}

/// A measurement plugin. All hooks have no-op defaults.
pub trait Observer: Send {
    /// Learn what the run is made of; called once, before [`Observer::columns`],
    /// by whoever builds the observers with the engine (the scenario loader).
    fn prepare(&mut self, _run: &RunDescription<'_>) {}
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
    /// Names of the per-cell quantities this observer reports, to colour
    /// pictures by (`output.colour`). Default: none.
    fn cell_quantities(&self) -> Vec<String> {
        Vec::new()
    }
    /// Quantity `index` of [`Observer::cell_quantities`] for every live cell,
    /// in `Tessellation::ids` order (`NaN` where it has none).
    fn cell_values(&self, _ctx: &ObserverContext<'_>, _index: usize) -> Vec<f64> {
        Vec::new()
    }
    /// The per-cell quantities this observer reads ([`crate::quantity`]).
    /// Default: none. The run loop asks the engine to maintain the union of
    /// its observers' needs before the run starts
    /// ([`crate::engine::Engine::require`]); an optional quantity an observer
    /// does not declare is `None` in its context.
    fn needs(&self) -> Quantities {
        Quantities::NONE
    }
}
