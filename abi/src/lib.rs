//! The stable binary interface between Tessera and user plugins.
//!
//! **May depend on:** no workspace crate, only `abi_stable`: it is compiled
//! into every user plugin, so it stays the interface and nothing else (the
//! host side, which opens and checks libraries, is `tessera-loader`).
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
//! What crosses the boundary is only `#[repr(C)]` data checked by
//! `abi_stable`: plain input structs, `RResult`/`RString`/`RVec`, and
//! objects made of an opaque pointer plus a *prefix-type* vtable
//! ([`FateVTable`], [`EnergyVTable`], [`ObserverVTable`]); the root module
//! [`TesseraPlugin`] is a prefix type too. New methods are appended after the
//! `last_prefix_field` of a prefix type without breaking old plugins; no
//! Rust `dyn Trait` crosses the boundary.
//!
//! Every call into the plugin goes through a shim of this crate, compiled
//! into the plugin, that wraps the user code in `catch_unwind` and turns a
//! panic into an [`AbiError`] with `panicked: true`. So a panicking plugin
//! never unwinds into Tessera and never aborts it.
//!
//! Two checks guard the interface when Tessera loads a library:
//! `abi_stable` compares the layout of every type reachable from the root
//! module (and this crate's semver-compatible version), and Tessera compares
//! [`TesseraPlugin::interface_version`] with its own [`INTERFACE_VERSION`].

#![allow(non_camel_case_types)]

use abi_stable::library::RootModule;
use abi_stable::prefix_type::{PrefixTypeTrait, WithMetadata};
use abi_stable::std_types::{RResult, RSlice, RStr, RString, RVec, Tuple2};
use abi_stable::{package_version_strings, sabi_types::VersionStrings, StableAbi};
use std::ffi::c_void;
use std::marker::PhantomData;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub use abi_stable;

/// Version of the interface; a plugin built against another value is refused.
/// Bump it whenever a change is not an append to a prefix type.
pub const INTERFACE_VERSION: u32 = 1;

/// What went wrong inside a plugin call.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq)]
pub struct AbiError {
    /// The plugin code panicked (the shim caught it); otherwise it returned an error.
    pub panicked: bool,
    /// The panic message or the error text.
    pub message: RString,
}

impl AbiError {
    fn error(message: String) -> AbiError {
        AbiError {
            panicked: false,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for AbiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.panicked {
            write!(f, "panicked: {}", self.message)
        } else {
            f.write_str(&self.message)
        }
    }
}

/// Result of a plugin call.
pub type AbiResult<T> = RResult<T, AbiError>;

// ---------------------------------------------------------------------------
// Data passed to the plugin
// ---------------------------------------------------------------------------

/// One cell as a fate rule sees it (the host's `FateContext`).
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct FateInput {
    /// Stable cell id.
    pub id: u32,
    /// Cell type index.
    pub cell_type: u16,
    /// Whether the cell was born by division (then `parent` is its mother).
    pub has_parent: bool,
    /// Mother cell id (0 when `has_parent` is false).
    pub parent: u32,
    /// Birth time (acceptances; 0 for initial cells).
    pub birth: u64,
    /// Current time (acceptances).
    pub now: u64,
    /// Area of the clipped Voronoi polygon (µm²).
    pub area: f64,
    /// Perimeter (µm).
    pub perimeter: f64,
    /// Number of polygon edges (walls included).
    pub sides: u32,
    /// Cortex stiffness `k` (ε/µm²).
    pub stiffness: f64,
    /// Adhesion `γ` (ε/µm).
    pub adhesion: f64,
    /// Pressure coefficient `λ` (ε).
    pub pressure: f64,
    /// Mean area of the relaxed tissue `A_m` (µm²).
    pub mean_area: f64,
    /// Mean perimeter `P_m` (µm).
    pub mean_perimeter: f64,
    /// Mean shape index `S_m` (1).
    pub mean_shape: f64,
    /// `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
}

/// Death and division probabilities for one fate cycle, each in `[0, 1]`.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct FateOutput {
    /// Probability of being marked for death this cycle.
    pub death: f64,
    /// Probability of being marked for division this cycle.
    pub division: f64,
}

/// One cell as an energy term sees it (the host's `EnergyContext`, without neighbours).
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct EnergyInput {
    /// Stable cell id.
    pub id: u32,
    /// Area (µm²).
    pub area: f64,
    /// Perimeter (µm).
    pub perimeter: f64,
    /// Number of polygon edges.
    pub sides: u32,
    /// Cortex stiffness `k` (ε/µm²).
    pub stiffness: f64,
    /// Adhesion `γ` (ε/µm).
    pub adhesion: f64,
    /// Pressure coefficient `λ` (ε).
    pub pressure: f64,
    /// `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
}

/// One live cell in an observer sample.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct CellSnapshot {
    /// Stable cell id.
    pub id: u32,
    /// Cell type index.
    pub cell_type: u16,
    /// Birth time (acceptances).
    pub birth: u64,
    /// Generator position x (µm).
    pub x: f64,
    /// Generator position y (µm).
    pub y: f64,
    /// Area (µm²).
    pub area: f64,
    /// Perimeter (µm).
    pub perimeter: f64,
}

/// The running simulation as an observer sees it.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug)]
pub struct ObserverInput<'a> {
    /// Accepted configurations so far (the time axis).
    pub acceptances: u64,
    /// Proposals so far.
    pub iterations: u64,
    /// Physical time (hours).
    pub hours: f64,
    /// Total energy (ε).
    pub total_energy: f64,
    /// Every live cell, in tessellation order.
    pub cells: RSlice<'a, CellSnapshot>,
}

// ---------------------------------------------------------------------------
// Objects: opaque pointer + prefix-type vtable
// ---------------------------------------------------------------------------

/// Methods of a fate rule object.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = FateVTable_Ref)))]
#[sabi(missing_field(panic))]
pub struct FateVTable {
    /// Frees the object.
    pub drop_object: unsafe extern "C" fn(*mut c_void),
    /// Probabilities for one cell this cycle.
    #[sabi(last_prefix_field)]
    pub probabilities: unsafe extern "C" fn(*const c_void, &FateInput) -> AbiResult<FateOutput>,
}

/// Methods of an energy term object.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = EnergyVTable_Ref)))]
#[sabi(missing_field(panic))]
pub struct EnergyVTable {
    /// Frees the object.
    pub drop_object: unsafe extern "C" fn(*mut c_void),
    /// Energy of one cell (ε).
    #[sabi(last_prefix_field)]
    pub cell_energy: unsafe extern "C" fn(*const c_void, &EnergyInput) -> AbiResult<f64>,
}

/// Methods of an observer object.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = ObserverVTable_Ref)))]
#[sabi(missing_field(panic))]
pub struct ObserverVTable {
    /// Frees the object.
    pub drop_object: unsafe extern "C" fn(*mut c_void),
    /// Names of the time-series columns.
    pub columns: unsafe extern "C" fn(*const c_void) -> AbiResult<RVec<RString>>,
    /// One value per column for the current sample.
    pub sample: unsafe extern "C" fn(*mut c_void, &ObserverInput<'_>) -> AbiResult<RVec<f64>>,
    /// Key/value pairs for the run summary.
    #[sabi(last_prefix_field)]
    pub summary:
        unsafe extern "C" fn(*const c_void, &ObserverInput<'_>) -> AbiResult<RVec<Tuple2<RString, f64>>>,
}

macro_rules! object {
    ($(#[$m:meta])* $name:ident, $vtable:ident) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(StableAbi)]
        pub struct $name {
            this: *mut c_void,
            vtable: $vtable,
        }
        impl Drop for $name {
            fn drop(&mut self) {
                // SAFETY: `this` was made by `Box::into_raw` for the type the vtable was built for.
                unsafe { (self.vtable.drop_object())(self.this) }
            }
        }
    };
}

object!(
    /// A fate rule living in a plugin.
    FateObject,
    FateVTable_Ref
);
object!(
    /// An energy term living in a plugin.
    EnergyObject,
    EnergyVTable_Ref
);
object!(
    /// An observer living in a plugin.
    ObserverObject,
    ObserverVTable_Ref
);

// SAFETY: the objects are only built from `UserFateRule`/`UserEnergyTerm`
// (`Send + Sync`) and `UserObserver` (`Send`) values.
unsafe impl Send for FateObject {}
unsafe impl Sync for FateObject {}
unsafe impl Send for EnergyObject {}
unsafe impl Sync for EnergyObject {}
unsafe impl Send for ObserverObject {}

impl FateObject {
    /// Wrap a rule (plugin side).
    pub fn new<T: UserFateRule>(rule: T) -> FateObject {
        FateObject {
            this: Box::into_raw(Box::new(rule)).cast(),
            vtable: Shims::<T>::FATE,
        }
    }
    /// Call the rule (host side).
    pub fn probabilities(&self, input: &FateInput) -> AbiResult<FateOutput> {
        // SAFETY: `this` matches the vtable; the shim catches panics.
        unsafe { (self.vtable.probabilities())(self.this, input) }
    }
}

impl EnergyObject {
    /// Wrap a term (plugin side).
    pub fn new<T: UserEnergyTerm>(term: T) -> EnergyObject {
        EnergyObject {
            this: Box::into_raw(Box::new(term)).cast(),
            vtable: Shims::<T>::ENERGY,
        }
    }
    /// Call the term (host side).
    pub fn cell_energy(&self, input: &EnergyInput) -> AbiResult<f64> {
        // SAFETY: as for `FateObject::probabilities`.
        unsafe { (self.vtable.cell_energy())(self.this, input) }
    }
}

impl ObserverObject {
    /// Wrap an observer (plugin side).
    pub fn new<T: UserObserver>(observer: T) -> ObserverObject {
        ObserverObject {
            this: Box::into_raw(Box::new(observer)).cast(),
            vtable: Shims::<T>::OBSERVER,
        }
    }
    /// Column names (host side).
    pub fn columns(&self) -> AbiResult<RVec<RString>> {
        // SAFETY: as for `FateObject::probabilities`.
        unsafe { (self.vtable.columns())(self.this) }
    }
    /// One sample (host side).
    pub fn sample(&mut self, input: &ObserverInput<'_>) -> AbiResult<RVec<f64>> {
        // SAFETY: as for `FateObject::probabilities`; `&mut self` gives exclusive access.
        unsafe { (self.vtable.sample())(self.this, input) }
    }
    /// Summary pairs (host side).
    pub fn summary(&self, input: &ObserverInput<'_>) -> AbiResult<RVec<Tuple2<RString, f64>>> {
        // SAFETY: as for `FateObject::probabilities`.
        unsafe { (self.vtable.summary())(self.this, input) }
    }
}

// ---------------------------------------------------------------------------
// What a plugin author implements
// ---------------------------------------------------------------------------

/// A death-and-division rule (plugin side).
pub trait UserFateRule: Send + Sync + 'static {
    /// Probabilities for one cell this cycle; each must lie in `[0, 1]`.
    fn probabilities(&self, cell: &FateInput) -> Result<FateOutput, String>;
}

/// One additive term of the cell energy (plugin side).
pub trait UserEnergyTerm: Send + Sync + 'static {
    /// Energy of one cell (ε); must be finite.
    fn cell_energy(&self, cell: &EnergyInput) -> Result<f64, String>;
}

/// A measurement (plugin side).
pub trait UserObserver: Send + 'static {
    /// Names of the time-series columns.
    fn columns(&self) -> Vec<String>;
    /// One value per column for the current sample.
    fn sample(&mut self, input: &ObserverInput<'_>) -> Result<Vec<f64>, String>;
    /// Key/value pairs for the run summary (default: none).
    fn summary(&self, _input: &ObserverInput<'_>) -> Result<Vec<(String, f64)>, String> {
        Ok(Vec::new())
    }
}

/// Builds a plugin object from its configuration (RON text, `()` when the scenario gives none).
pub type Builder<T> = fn(config: &str) -> Result<T, String>;

/// One named model a plugin offers.
pub struct Entry<T: 'static> {
    /// Name used in scenarios.
    pub name: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Builds the object from the scenario's `config`; the error lists every problem.
    pub build: Builder<T>,
}

/// The models of a plugin library. All lists default to empty.
pub trait Plugin: 'static {
    /// Fate rules.
    const FATE_RULES: &'static [Entry<FateObject>] = &[];
    /// Energy terms.
    const ENERGY_TERMS: &'static [Entry<EnergyObject>] = &[];
    /// Observers.
    const OBSERVERS: &'static [Entry<ObserverObject>] = &[];
}

// ---------------------------------------------------------------------------
// The root module
// ---------------------------------------------------------------------------

/// Kind of a model in a plugin.
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// A [`UserFateRule`].
    Fate,
    /// A [`UserEnergyTerm`].
    Energy,
    /// A [`UserObserver`].
    Observer,
}

/// One entry of a plugin's catalogue.
#[repr(C)]
#[derive(StableAbi, Clone, Debug)]
pub struct ModelInfo {
    /// Kind.
    pub kind: ModelKind,
    /// Name used in scenarios.
    pub name: RString,
    /// One-line description.
    pub description: RString,
}

/// The root module a plugin exports.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = TesseraPlugin_Ref)))]
#[sabi(missing_field(panic))]
pub struct TesseraPlugin {
    /// [`INTERFACE_VERSION`] the plugin was built against.
    pub interface_version: u32,
    /// Every model the plugin offers.
    pub models: extern "C" fn() -> RVec<ModelInfo>,
    /// Build a fate rule by name from RON config text.
    pub new_fate: extern "C" fn(RStr<'_>, RStr<'_>) -> AbiResult<FateObject>,
    /// Build an energy term by name from RON config text.
    pub new_energy: extern "C" fn(RStr<'_>, RStr<'_>) -> AbiResult<EnergyObject>,
    /// Build an observer by name from RON config text.
    #[sabi(last_prefix_field)]
    pub new_observer: extern "C" fn(RStr<'_>, RStr<'_>) -> AbiResult<ObserverObject>,
}

impl RootModule for TesseraPlugin_Ref {
    abi_stable::declare_root_module_statics! {TesseraPlugin_Ref}
    const BASE_NAME: &'static str = "tessera_plugin";
    const NAME: &'static str = "tessera_plugin";
    const VERSION_STRINGS: VersionStrings = package_version_strings!();
}

/// The root module of plugin `P`, to return from the `#[export_root_module]` function.
pub fn root_module<P: Plugin>() -> TesseraPlugin_Ref {
    root_module_with_version::<P>(INTERFACE_VERSION)
}

/// [`root_module`] claiming another interface version (for testing the host's check).
#[doc(hidden)]
pub fn root_module_with_version<P: Plugin>(interface_version: u32) -> TesseraPlugin_Ref {
    TesseraPlugin {
        interface_version,
        models: models::<P>,
        new_fate: build::<P, FateObject, FateList>,
        new_energy: build::<P, EnergyObject, EnergyList>,
        new_observer: build::<P, ObserverObject, ObserverList>,
    }
    .leak_into_prefix()
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_string()
    }
}

/// Run `f`, turning a panic or an error into an [`AbiError`].
fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> AbiResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => RResult::ROk(v),
        Ok(Err(e)) => RResult::RErr(AbiError::error(e)),
        Err(payload) => RResult::RErr(AbiError {
            panicked: true,
            message: panic_message(&*payload).into(),
        }),
    }
}

extern "C" fn models<P: Plugin>() -> RVec<ModelInfo> {
    let info = |kind, name: &str, description: &str| ModelInfo {
        kind,
        name: name.into(),
        description: description.into(),
    };
    let mut v = RVec::new();
    v.extend(
        P::FATE_RULES
            .iter()
            .map(|e| info(ModelKind::Fate, e.name, e.description)),
    );
    v.extend(
        P::ENERGY_TERMS
            .iter()
            .map(|e| info(ModelKind::Energy, e.name, e.description)),
    );
    v.extend(
        P::OBSERVERS
            .iter()
            .map(|e| info(ModelKind::Observer, e.name, e.description)),
    );
    v
}

trait List<T: 'static> {
    const KIND: &'static str;
    fn entries<P: Plugin>() -> &'static [Entry<T>];
}
struct FateList;
struct EnergyList;
struct ObserverList;
impl List<FateObject> for FateList {
    const KIND: &'static str = "fate rule";
    fn entries<P: Plugin>() -> &'static [Entry<FateObject>] {
        P::FATE_RULES
    }
}
impl List<EnergyObject> for EnergyList {
    const KIND: &'static str = "energy term";
    fn entries<P: Plugin>() -> &'static [Entry<EnergyObject>] {
        P::ENERGY_TERMS
    }
}
impl List<ObserverObject> for ObserverList {
    const KIND: &'static str = "observer";
    fn entries<P: Plugin>() -> &'static [Entry<ObserverObject>] {
        P::OBSERVERS
    }
}

extern "C" fn build<P: Plugin, T: 'static, L: List<T>>(name: RStr<'_>, config: RStr<'_>) -> AbiResult<T> {
    guarded(|| {
        let entries = L::entries::<P>();
        match entries.iter().find(|e| e.name == name.as_str()) {
            Some(e) => (e.build)(config.as_str()),
            None => Err(format!(
                "no {} `{}` in this plugin; it has: {}",
                L::KIND,
                name.as_str(),
                entries.iter().map(|e| e.name).collect::<Vec<_>>().join(", ")
            )),
        }
    })
}

struct Shims<T>(PhantomData<T>);

unsafe extern "C" fn drop_box<T>(this: *mut c_void) {
    // SAFETY: `this` came from `Box::<T>::into_raw`. A panicking `Drop` is caught.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(unsafe { Box::from_raw(this.cast::<T>()) })
    }));
}

unsafe extern "C" fn fate_probabilities<T: UserFateRule>(
    this: *const c_void,
    input: &FateInput,
) -> AbiResult<FateOutput> {
    // SAFETY: `this` points to a live `T` (see `FateObject::new`).
    let rule = unsafe { &*this.cast::<T>() };
    guarded(|| rule.probabilities(input))
}

unsafe extern "C" fn energy_cell_energy<T: UserEnergyTerm>(
    this: *const c_void,
    input: &EnergyInput,
) -> AbiResult<f64> {
    // SAFETY: `this` points to a live `T` (see `EnergyObject::new`).
    let term = unsafe { &*this.cast::<T>() };
    guarded(|| term.cell_energy(input))
}

unsafe extern "C" fn observer_columns<T: UserObserver>(this: *const c_void) -> AbiResult<RVec<RString>> {
    // SAFETY: `this` points to a live `T` (see `ObserverObject::new`).
    let o = unsafe { &*this.cast::<T>() };
    guarded(|| Ok(o.columns().into_iter().map(RString::from).collect()))
}

unsafe extern "C" fn observer_sample<T: UserObserver>(
    this: *mut c_void,
    input: &ObserverInput<'_>,
) -> AbiResult<RVec<f64>> {
    // SAFETY: `this` points to a live `T`; the host holds `&mut` on the object.
    let o = unsafe { &mut *this.cast::<T>() };
    guarded(|| o.sample(input).map(RVec::from))
}

unsafe extern "C" fn observer_summary<T: UserObserver>(
    this: *const c_void,
    input: &ObserverInput<'_>,
) -> AbiResult<RVec<Tuple2<RString, f64>>> {
    // SAFETY: `this` points to a live `T`.
    let o = unsafe { &*this.cast::<T>() };
    guarded(|| {
        o.summary(input)
            .map(|v| v.into_iter().map(|(k, x)| Tuple2(RString::from(k), x)).collect())
    })
}

impl<T: UserFateRule> Shims<T> {
    abi_stable::staticref! {
        const FATE_WM: WithMetadata<FateVTable> = WithMetadata::new(FateVTable {
            drop_object: drop_box::<T>,
            probabilities: fate_probabilities::<T>,
        })
    }
    const FATE: FateVTable_Ref = FateVTable_Ref(Self::FATE_WM.as_prefix());
}

impl<T: UserEnergyTerm> Shims<T> {
    abi_stable::staticref! {
        const ENERGY_WM: WithMetadata<EnergyVTable> = WithMetadata::new(EnergyVTable {
            drop_object: drop_box::<T>,
            cell_energy: energy_cell_energy::<T>,
        })
    }
    const ENERGY: EnergyVTable_Ref = EnergyVTable_Ref(Self::ENERGY_WM.as_prefix());
}

impl<T: UserObserver> Shims<T> {
    abi_stable::staticref! {
        const OBSERVER_WM: WithMetadata<ObserverVTable> = WithMetadata::new(ObserverVTable {
            drop_object: drop_box::<T>,
            columns: observer_columns::<T>,
            sample: observer_sample::<T>,
            summary: observer_summary::<T>,
        })
    }
    const OBSERVER: ObserverVTable_Ref = ObserverVTable_Ref(Self::OBSERVER_WM.as_prefix());
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Half;
    impl UserFateRule for Half {
        fn probabilities(&self, cell: &FateInput) -> Result<FateOutput, String> {
            if cell.id == 7 {
                panic!("cell seven");
            }
            Ok(FateOutput {
                death: 0.5,
                division: cell.area,
            })
        }
    }

    fn input(id: u32) -> FateInput {
        FateInput {
            id,
            cell_type: 0,
            has_parent: false,
            parent: 0,
            birth: 0,
            now: 0,
            area: 0.25,
            perimeter: 1.0,
            sides: 6,
            stiffness: 1.0,
            adhesion: 1.0,
            pressure: 1.0,
            mean_area: 1.0,
            mean_perimeter: 1.0,
            mean_shape: 1.0,
            reference_area: 1.0,
        }
    }

    #[test]
    fn object_calls_through_the_vtable_and_catches_panics() {
        let obj = FateObject::new(Half);
        let ok = obj.probabilities(&input(1)).into_result().unwrap();
        assert_eq!(
            ok,
            FateOutput {
                death: 0.5,
                division: 0.25
            }
        );
        let err = obj.probabilities(&input(7)).into_result().unwrap_err();
        assert!(err.panicked);
        assert_eq!(err.message.as_str(), "cell seven");
    }
}
