//! What a plugin author implements: [`UserFateRule`], [`UserEnergyTerm`]
//! and [`UserObserver`] (plain Rust traits; the shims of `objects.rs` put
//! them behind the interface), and [`Configured`], which lets a model be
//! built from a config read by [`crate::config`].

use crate::data::{EnergyInput, FateOutput};
use crate::view::{CellView, Needs, ObserverView, Tissue};

/// A death-and-division rule (plugin side).
pub trait UserFateRule: Send + Sync + 'static {
    /// Probabilities for one cell this cycle; each must lie in `[0, 1]`.
    /// `cell` is a real cell in state `Normal`; `tissue` holds the time and the means.
    fn probabilities(&self, cell: &CellView<'_>, tissue: &Tissue) -> Result<FateOutput, String>;
    /// The optional per-cell quantities the rule reads (default: none).
    fn needs(&self) -> Needs {
        Needs::NONE
    }
}

/// One additive term of the cell energy (plugin side).
pub trait UserEnergyTerm: Send + Sync + 'static {
    /// Energy of one cell (ε); must be finite.
    fn cell_energy(&self, cell: &EnergyInput) -> Result<f64, String>;
}

/// The message of the default [`UserObserver::save_state`].
pub const NO_SAVED_STATE: &str =
    "it does not implement `UserObserver::save_state`, so checkpoints are off for this run";

/// A measurement (plugin side).
pub trait UserObserver: Send + 'static {
    /// Names of the time-series columns.
    fn columns(&self) -> Vec<String>;
    /// One value per column for the current sample.
    fn sample(&mut self, input: &ObserverView<'_>) -> Result<Vec<f64>, String>;
    /// Key/value pairs for the run summary (default: none).
    fn summary(&self, _input: &ObserverView<'_>) -> Result<Vec<(String, f64)>, String> {
        Ok(Vec::new())
    }
    /// The optional per-cell quantities the observer reads (default: none).
    fn needs(&self) -> Needs {
        Needs::NONE
    }
    /// Names of per-cell quantities the observer reports, to colour pictures
    /// by (`tessera run --colour NAME`). Default: none.
    fn cell_columns(&self) -> Vec<String> {
        Vec::new()
    }
    /// The per-cell quantities for the cells of `input`, cell by cell
    /// (`input.cells.len() × cell_columns().len()` values, a cell's values together).
    fn cell_values(&self, _input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        Ok(Vec::new())
    }
    /// Everything [`UserObserver::restore_state`] needs to continue bit for
    /// bit after a checkpoint (`Ok(None)`: the observer keeps no state; see
    /// [`crate::state`] for encoding a serde value). The default refuses,
    /// which turns checkpoints off for runs with this observer.
    fn save_state(&self) -> Result<Option<Vec<u8>>, String> {
        Err(NO_SAVED_STATE.to_string())
    }
    /// Continue from what [`UserObserver::save_state`] returned.
    fn restore_state(&mut self, _state: &[u8]) -> Result<(), String> {
        Err("this observer cannot restore a saved state".to_string())
    }
}

/// A model built from a config that [`crate::config`] reads and checks; with
/// it, `Entry::fate::<Rule>(name, description)` (and `energy`, `observer`)
/// makes the catalogue entry, and Tessera lists the parameters and records
/// the resolved config.
pub trait Configured: Sized {
    /// The config, with its defaults and checks.
    type Config: crate::config::Config;
    /// The model for a config that passed every check.
    fn new(config: Self::Config) -> Self;
}
