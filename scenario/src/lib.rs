//! # tessera-scenario
//!
//! Scenario files (RON): the model of the file ([`Scenario`] and its
//! sections), parsing with `file:line:column` errors, validation that
//! collects every problem, resolution against the plugin registry into an
//! [`EngineSetup`](tessera_core::engine::EngineSetup), the initial states
//! derived from state files ([`initial`]), and the documentation of every
//! field ([`fields`], [`catalog`]) that `tessera plugins` prints and the
//! book's scenario reference is generated from.
//!
//! **May depend on:** `tessera-core` (the engine input it builds),
//! `tessera-plugins` (the built-in registry of [`load`]) and
//! `tessera-loader` (plugin libraries a scenario names). Not on anything
//! that writes files: it only reads (the scenario, state files).
//!
//! **Promises:** bad input never panics; every problem of a scenario is
//! reported at once, each with its field path and, where the field is in the
//! file, its line and column; unknown names list the valid ones. The same
//! scenario and seed resolve to the same engine input (placement and derived
//! initial states draw from the run's seeded RNG). It never prints (errors are
//! [`ScenarioError`], logs go through `tracing`).
//!
//! A scenario is read in three steps:
//!
//! 1. [`parse_str`] turns RON text into a [`Scenario`] (syntax and shape only;
//!    errors are `path:line:column: message`).
//! 2. [`Scenario::resolve`] looks every plugin up in the registry, checks every
//!    value and collects **all** problems into one [`ScenarioError::Invalid`].
//! 3. The result is a [`Loaded`] scenario: an engine setup with a seeded RNG
//!    and placed cells, the observers, the fate rule and the run configuration,
//!    plus the *resolved* scenario (every default and plugin parameter filled
//!    in) that [`Loaded::resolved_ron`] serialises back to RON.
//!
//! [`load`] and [`load_with`] do all three for a file.
//!
//! ```no_run
//! use std::path::Path;
//! let loaded = tessera_scenario::load(Path::new("scenarios/initial_optimization.ron"))?;
//! println!("{} cells", loaded.setup.cells.len());
//! # Ok::<(), tessera_scenario::ScenarioError>(())
//! ```

pub mod catalog;
mod error;
pub mod fields;
pub mod initial;
mod load;
pub mod locate;
mod means;
mod model;
mod params;
pub mod relaxation;
mod resolve;
mod set;

pub use error::{problem_list, Problem, ScenarioError};
pub use initial::read_state;
pub use load::{load, load_str, load_str_edited, load_with, parse_ron, parse_str, read_text, Overrides};
pub use model::{
    ConvergenceSpec, Initial, MeansSpec, MonteCarlo, OutputOptions, PhantomFill, PluginRef, ReferenceArea,
    Relaxation, Scenario, Scheme, Stop, TypeAssignment, TypeSpec, MAX_CELLS, MAX_CELLS_REASON,
};
pub use params::ParamMap;
pub use resolve::{attach_fate, LibraryModel, Loaded};
pub use set::{PathKind, SetError};
