//! # tessera
//!
//! The user-facing layer of Tessera: scenario files ([`scenario`]), run
//! directories ([`output`]), pictures ([`svg`]), measurement plots ([`plots`]), the plugin catalogue
//! ([`catalog`]) and the scenario field table ([`scenario_docs`]) and user plugins from dynamic libraries ([`dylib`]). The `tessera` binary (src/main.rs) is a thin CLI over this
//! library; the library never prints, it returns `thiserror` errors and logs
//! through `tracing`.
//!
//! ```no_run
//! use std::path::Path;
//! let loaded = tessera::scenario::load(Path::new("scenarios/initial_optimization.ron"))?;
//! let outcome = tessera::output::run(loaded, Path::new("runs/x"), false, |_sample| true)?;
//! println!("{}", outcome.summary.stop_reason);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod accuracy;
pub mod bench;
pub mod catalog;
pub mod dylib;
pub mod fit_cmd;
pub mod initial;
pub mod locate;
pub mod output;
pub mod plots;
pub mod quantities_bench;
pub mod reproduce;
pub mod rheology;
pub mod scenario;
pub mod scenario_docs;
pub mod svg;

pub use output::{run, RunError, RunOutcome};
pub use scenario::{load, load_with, parse_str, Loaded, Overrides, Problem, Scenario, ScenarioError};
