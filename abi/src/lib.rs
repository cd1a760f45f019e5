//! The stable binary interface between Tessera and user plugins.
//!
//! **May depend on:** no workspace crate, only `abi_stable` (the interface),
//! `serde` and `ron` (the [`config`] helper): it is compiled into every user
//! plugin, so it stays the interface and nothing else (the host side, which
//! opens and checks libraries, is `tessera-loader`). It builds on its own,
//! outside Tessera's workspace (nothing in its manifest is inherited).
//!
//! **Promises:** interface version [`INTERFACE_VERSION`] = 2 is version 1
//! with methods appended to prefix types, so a plugin built against
//! version 1 still loads and runs bit for bit; no Rust `dyn Trait` and no
//! panic crosses the boundary.
//!
//! A user plugin is a `cdylib` that depends on this crate (and on
//! `abi_stable` for the export attribute). It implements one or more of the
//! plain Rust traits [`UserFateRule`], [`UserEnergyTerm`] and
//! [`UserObserver`], lists them in a [`Plugin`] impl, and exports the root
//! module:
//!
//! ```ignore
//! #[abi_stable::export_root_module]
//! pub fn tessera_plugin_root() -> tessera_abi::TesseraPlugin_Ref {
//!     tessera_abi::root_module::<MyPlugin>()
//! }
//! ```
//!
//! A fate rule and an observer see each cell as a [`CellView`] — its
//! polygon, its neighbouring cells with the shared edge lengths, its wall
//! edges, position, centroid, age and fate state — and the [`Tissue`]:
//! time, the current means and the relaxed means `X_m`. A model's config is
//! read by [`config`] (every problem reported at once, with its field).
//!
//! What crosses the boundary is only `#[repr(C)]` data checked by
//! `abi_stable`: plain input structs, `RResult`/`RString`/`RVec`, and
//! objects made of an opaque pointer plus a *prefix-type* vtable
//! ([`FateVTable`], [`EnergyVTable`], [`ObserverVTable`]); the root module
//! [`TesseraPlugin`] is a prefix type too. New methods are appended after the
//! `last_prefix_field` of a prefix type without breaking old plugins.
//!
//! Every call into the plugin goes through a shim of this crate, compiled
//! into the plugin, that wraps the user code in `catch_unwind` and turns a
//! panic into an [`AbiError`] with `panicked: true` (and the panic's file and
//! line), so a panicking plugin never unwinds into Tessera, never aborts it,
//! and is reported once.
//!
//! Two checks guard the interface when Tessera loads a library:
//! `abi_stable` compares the layout of every type reachable from the root
//! module (and this crate's semver-compatible version, 0.1.x), and Tessera
//! accepts [`TesseraPlugin::interface_version`] from
//! [`OLDEST_INTERFACE_VERSION`] to its own [`INTERFACE_VERSION`].

#![allow(non_camel_case_types)]

mod catalog;
pub mod config;
mod data;
mod describe;
mod error;
mod objects;
mod root;
pub mod state;
mod traits;
pub mod v1;
mod view;

pub use abi_stable;
pub use serde;

pub use catalog::{Builder, ConfigSchema, Entry, Plugin};
pub use data::{CellSnapshot, EnergyInput, FateInput, FateOutput, ModelInfo, ModelKind, ObserverInput};
pub use describe::{ConfigCheck, ConfigProblem, ModelDescription, ParamDescription};
pub use error::{AbiError, AbiResult};
pub use objects::{
    EnergyObject, EnergyVTable, EnergyVTable_Ref, FateObject, FateVTable, FateVTable_Ref, ObserverObject,
    ObserverVTable, ObserverVTable_Ref, SummaryPairs,
};
pub use root::{root_module, root_module_with_version, TesseraPlugin, TesseraPlugin_Ref};
pub use traits::{Configured, UserEnergyTerm, UserFateRule, UserObserver, NO_SAVED_STATE};
pub use view::{CellView, FateState, Needs, Neighbour, ObserverView, Tissue};

/// Version of the interface this crate implements. Bump it whenever the
/// interface changes; a change that is not an append to a prefix type also
/// raises [`OLDEST_INTERFACE_VERSION`] (and this crate's minor version).
///
/// - 1: fate rules get `FateInput`, observers `ObserverInput`.
/// - 2: fate rules and observers get `CellView` and `Tissue` (neighbours,
///   walls, position, centroid, age, fate state, current and relaxed means);
///   models declare their `needs`; observers save and restore their state
///   and report per-cell quantities; the root module describes the models
///   and checks configs.
pub const INTERFACE_VERSION: u32 = 2;

/// The oldest interface version a Tessera built from this crate still loads.
pub const OLDEST_INTERFACE_VERSION: u32 = 1;

/// This crate's version (what a plugin must be built against: the same 0.1.x or later).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Where this crate's source was when it was built (for "rebuild your
/// plugin against …" messages and `tessera new-plugin`).
pub const SOURCE_DIR: &str = env!("CARGO_MANIFEST_DIR");

#[cfg(test)]
mod tests {
    use super::*;

    struct Half;
    impl UserFateRule for Half {
        fn probabilities(&self, cell: &CellView<'_>, _tissue: &Tissue) -> Result<FateOutput, String> {
            if cell.id == 7 {
                panic!("cell seven");
            }
            Ok(FateOutput {
                death: 0.5,
                division: cell.area / 400.0 + cell.neighbour_count() as f64 / 100.0,
            })
        }
    }

    #[test]
    fn object_calls_through_the_vtable_and_catches_panics() {
        let obj = FateObject::new(Half);
        assert!(obj.is_v2());
        let n = [Neighbour::default(); 3];
        let cell = CellView {
            id: 1,
            neighbours: (&n[..]).into(),
            ..CellView::default()
        };
        let ok = obj
            .probabilities_v2(&cell, &Tissue::default())
            .into_result()
            .unwrap();
        assert_eq!(
            ok,
            FateOutput {
                death: 0.5,
                division: 0.28
            }
        );
        let seven = CellView { id: 7, ..cell };
        let err = obj
            .probabilities_v2(&seven, &Tissue::default())
            .into_result()
            .unwrap_err();
        assert!(err.panicked);
        assert!(err.message.starts_with("cell seven (at "), "{}", err.message);
        assert!(err.message.contains("lib.rs"), "{}", err.message);
        // The interface-1 slot of a version-2 rule refuses.
        let v1 = FateInput {
            id: 1,
            cell_type: 0,
            has_parent: false,
            parent: 0,
            birth: 0,
            now: 0,
            area: 1.0,
            perimeter: 1.0,
            sides: 6,
            stiffness: 1.0,
            adhesion: 1.0,
            pressure: 1.0,
            mean_area: 1.0,
            mean_perimeter: 1.0,
            mean_shape: 1.0,
            reference_area: 1.0,
        };
        assert!(obj.probabilities(&v1).into_result().is_err());
    }
}
