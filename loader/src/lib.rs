//! # tessera-loader
//!
//! User plugins from dynamic libraries: opening the library a scenario
//! names, checking its interface, and adapting its models to the core
//! traits ([`FateRule`](tessera_core::fate::FateRule),
//! [`EnergyTerm`](tessera_core::energy::EnergyTerm),
//! [`Observer`](tessera_core::observer::Observer)).
//!
//! **May depend on:** `tessera-core` (the traits it adapts to) and
//! `tessera-abi` (the interface it checks), plus `libloading`,
//! `abi_stable` and `sha2` (the libraries' hashes). It is its own crate so
//! that `tessera-abi`, which every user plugin compiles, carries none of the
//! host-side loading.
//!
//! **Promises:** a library is opened only at a path a scenario names; no Rust
//! `dyn Trait` and no panic crosses the boundary; a plugin failure never
//! panics the host: it is recorded and the run stops with
//! `StopReason::PluginFailed`. Plugins of interface versions
//! [`tessera_abi::OLDEST_INTERFACE_VERSION`] to
//! [`tessera_abi::INTERFACE_VERSION`] load, each called through its own
//! version's methods (a version-1 plugin runs as it always did). Every error
//! says what to do. It never prints (errors are [`DylibError`], logs go
//! through `tracing`).
//!
//! A scenario names a library file and a model in it:
//!
//! ```ron
//! fate: plugin(path: "target/release/libclock_fate.so", name: "clock", config: (lifespan: 6000)),
//! ```
//!
//! Only such paths are ever loaded; nothing scans a directory. Loading
//! (`libloading`) opens the file and finds `abi_stable`'s root-module symbol;
//! `abi_stable` then checks the interface crate's version and the layout of
//! every type reachable from the root module, and we check the interface
//! version. A library is opened once per process and never unloaded (its
//! objects and vtables point into it); its SHA-256 is taken when it is
//! opened ([`LibraryFile`]), for the resolved scenario and `summary.json`.
//!
//! [`fate_rule`], [`energy_term`] and [`observer`] return the plugin's model
//! behind the core trait (the adapters of `adapters.rs`, which build the
//! interface's views with `views.rs`; a plugin error or panic is caught
//! inside the plugin by the interface's shims), with the library's file and
//! the resolved config ([`Built`]).

mod adapters;
mod error;
mod incompatible;
mod library;
mod models;
mod views;

pub use adapters::{DylibEnergy, DylibFate, DylibObserver};
pub use error::DylibError;
pub use library::{
    describe, open, rebuild_hint, sha256_file, Library, LibraryDescription, LibraryFile, ModelSummary,
    ParamInfo,
};
pub use models::{energy_term, fate_rule, observer, Built};

/// The interface this loader implements and where its crate is: what a
/// plugin is built against (`tessera new-plugin`, "rebuild against" hints).
pub mod interface {
    pub use tessera_abi::{INTERFACE_VERSION, OLDEST_INTERFACE_VERSION, SOURCE_DIR, VERSION};
}
