//! Objects that cross the library boundary: an opaque pointer plus a
//! prefix-type vtable of `extern "C"` functions ([`FateObject`],
//! [`EnergyObject`], [`ObserverObject`]), and the shims compiled into the
//! plugin that fill the vtables from the user traits, each call guarded.
//!
//! Interface version 2 appended methods after each vtable's
//! `last_prefix_field`; their accessors return `Option`, `None` for an
//! object of a version-1 plugin, and the host then calls the version-1
//! methods with the version-1 inputs.

use crate::data::{EnergyInput, FateInput, FateOutput, ObserverInput};
use crate::error::{guarded, AbiError, AbiResult};
use crate::traits::{UserEnergyTerm, UserFateRule, UserObserver};
use crate::view::{CellView, Needs, ObserverView, Tissue};
use abi_stable::prefix_type::WithMetadata;
use abi_stable::std_types::{ROption, RResult, RSlice, RString, RVec, Tuple2};
use abi_stable::StableAbi;
use std::ffi::c_void;
use std::marker::PhantomData;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Methods of a fate rule object.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = FateVTable_Ref)))]
#[sabi(missing_field(panic))]
pub struct FateVTable {
    /// Frees the object.
    pub drop_object: unsafe extern "C" fn(*mut c_void),
    /// Probabilities for one cell this cycle (interface 1).
    #[sabi(last_prefix_field)]
    pub probabilities: unsafe extern "C" fn(*const c_void, &FateInput) -> AbiResult<FateOutput>,
    /// Probabilities for one cell this cycle (interface 2).
    #[sabi(missing_field(option))]
    pub probabilities_v2:
        unsafe extern "C" fn(*const c_void, &CellView<'_>, &Tissue) -> AbiResult<FateOutput>,
    /// The optional per-cell quantities it reads (interface 2).
    #[sabi(missing_field(option))]
    pub needs: unsafe extern "C" fn(*const c_void) -> Needs,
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

/// A summary: key/value pairs.
pub type SummaryPairs = RVec<Tuple2<RString, f64>>;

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
    /// One value per column for the current sample (interface 1).
    pub sample: unsafe extern "C" fn(*mut c_void, &ObserverInput<'_>) -> AbiResult<RVec<f64>>,
    /// Key/value pairs for the run summary (interface 1).
    #[sabi(last_prefix_field)]
    pub summary: unsafe extern "C" fn(*const c_void, &ObserverInput<'_>) -> AbiResult<SummaryPairs>,
    /// One value per column for the current sample (interface 2).
    #[sabi(missing_field(option))]
    pub sample_v2: unsafe extern "C" fn(*mut c_void, &ObserverView<'_>) -> AbiResult<RVec<f64>>,
    /// Key/value pairs for the run summary (interface 2).
    #[sabi(missing_field(option))]
    pub summary_v2: unsafe extern "C" fn(*const c_void, &ObserverView<'_>) -> AbiResult<SummaryPairs>,
    /// The optional per-cell quantities it reads (interface 2).
    #[sabi(missing_field(option))]
    pub needs: unsafe extern "C" fn(*const c_void) -> Needs,
    /// Names of its per-cell quantities (interface 2).
    #[sabi(missing_field(option))]
    pub cell_columns: unsafe extern "C" fn(*const c_void) -> AbiResult<RVec<RString>>,
    /// Its per-cell quantities, cell by cell (interface 2).
    #[sabi(missing_field(option))]
    pub cell_values: unsafe extern "C" fn(*const c_void, &ObserverView<'_>) -> AbiResult<RVec<f64>>,
    /// Its state for a checkpoint (interface 2).
    #[sabi(missing_field(option))]
    pub save_state: unsafe extern "C" fn(*const c_void) -> AbiResult<ROption<RVec<u8>>>,
    /// Continue from a saved state (interface 2).
    #[sabi(missing_field(option))]
    pub restore_state: unsafe extern "C" fn(*mut c_void, RSlice<'_, u8>) -> AbiResult<()>,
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

/// What the host gets for a method the plugin's interface version lacks.
fn missing<T>(what: &str) -> AbiResult<T> {
    RResult::RErr(AbiError::error(format!(
        "the plugin implements interface version 1, which has no `{what}`"
    )))
}

impl FateObject {
    /// Wrap a rule (plugin side).
    pub fn new<T: UserFateRule>(rule: T) -> FateObject {
        FateObject {
            this: Box::into_raw(Box::new(rule)).cast(),
            vtable: Shims::<T>::FATE,
        }
    }
    /// Whether the object has the interface-2 methods.
    pub fn is_v2(&self) -> bool {
        self.vtable.probabilities_v2().is_some()
    }
    /// Call the rule with the interface-1 input (host side).
    pub fn probabilities(&self, input: &FateInput) -> AbiResult<FateOutput> {
        // SAFETY: `this` matches the vtable; the shim catches panics.
        unsafe { (self.vtable.probabilities())(self.this, input) }
    }
    /// Call the rule with the interface-2 input (host side).
    pub fn probabilities_v2(&self, cell: &CellView<'_>, tissue: &Tissue) -> AbiResult<FateOutput> {
        match self.vtable.probabilities_v2() {
            // SAFETY: as for `probabilities`.
            Some(f) => unsafe { f(self.this, cell, tissue) },
            None => missing("probabilities_v2"),
        }
    }
    /// The quantities it reads (none for interface 1).
    pub fn needs(&self) -> Needs {
        // SAFETY: as for `probabilities`.
        self.vtable
            .needs()
            .map_or(Needs::NONE, |f| unsafe { f(self.this) })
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
    /// Whether the object has the interface-2 methods.
    pub fn is_v2(&self) -> bool {
        self.vtable.sample_v2().is_some()
    }
    /// Column names (host side).
    pub fn columns(&self) -> AbiResult<RVec<RString>> {
        // SAFETY: as for `FateObject::probabilities`.
        unsafe { (self.vtable.columns())(self.this) }
    }
    /// One sample, interface 1 (host side).
    pub fn sample(&mut self, input: &ObserverInput<'_>) -> AbiResult<RVec<f64>> {
        // SAFETY: as for `FateObject::probabilities`; `&mut self` gives exclusive access.
        unsafe { (self.vtable.sample())(self.this, input) }
    }
    /// Summary pairs, interface 1 (host side).
    pub fn summary(&self, input: &ObserverInput<'_>) -> AbiResult<SummaryPairs> {
        // SAFETY: as for `FateObject::probabilities`.
        unsafe { (self.vtable.summary())(self.this, input) }
    }
    /// One sample, interface 2 (host side).
    pub fn sample_v2(&mut self, input: &ObserverView<'_>) -> AbiResult<RVec<f64>> {
        match self.vtable.sample_v2() {
            // SAFETY: as for `sample`.
            Some(f) => unsafe { f(self.this, input) },
            None => missing("sample_v2"),
        }
    }
    /// Summary pairs, interface 2 (host side).
    pub fn summary_v2(&self, input: &ObserverView<'_>) -> AbiResult<SummaryPairs> {
        match self.vtable.summary_v2() {
            // SAFETY: as for `summary`.
            Some(f) => unsafe { f(self.this, input) },
            None => missing("summary_v2"),
        }
    }
    /// The quantities it reads (none for interface 1).
    pub fn needs(&self) -> Needs {
        // SAFETY: as for `summary`.
        self.vtable
            .needs()
            .map_or(Needs::NONE, |f| unsafe { f(self.this) })
    }
    /// Names of its per-cell quantities (none for interface 1).
    pub fn cell_columns(&self) -> AbiResult<RVec<RString>> {
        match self.vtable.cell_columns() {
            // SAFETY: as for `summary`.
            Some(f) => unsafe { f(self.this) },
            None => RResult::ROk(RVec::new()),
        }
    }
    /// Its per-cell quantities for `input.cells`, cell by cell.
    pub fn cell_values(&self, input: &ObserverView<'_>) -> AbiResult<RVec<f64>> {
        match self.vtable.cell_values() {
            // SAFETY: as for `summary`.
            Some(f) => unsafe { f(self.this, input) },
            None => missing("cell_values"),
        }
    }
    /// Its state for a checkpoint; an error for interface 1, which cannot save one.
    pub fn save_state(&self) -> AbiResult<ROption<RVec<u8>>> {
        match self.vtable.save_state() {
            // SAFETY: as for `summary`.
            Some(f) => unsafe { f(self.this) },
            None => missing("save_state"),
        }
    }
    /// Continue from a saved state.
    pub fn restore_state(&mut self, state: &[u8]) -> AbiResult<()> {
        match self.vtable.restore_state() {
            // SAFETY: as for `sample`.
            Some(f) => unsafe { f(self.this, state.into()) },
            None => missing("restore_state"),
        }
    }
}

struct Shims<T>(PhantomData<T>);

unsafe extern "C" fn drop_box<T>(this: *mut c_void) {
    // SAFETY: `this` came from `Box::<T>::into_raw`. A panicking `Drop` is caught.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(unsafe { Box::from_raw(this.cast::<T>()) })
    }));
}

/// The interface-1 slot of an interface-2 rule: a host of interface 1
/// refuses interface-2 plugins before it could call it.
unsafe extern "C" fn fate_probabilities_v1(
    _this: *const c_void,
    _input: &FateInput,
) -> AbiResult<FateOutput> {
    RResult::RErr(AbiError::error(
        "this plugin implements interface version 2; it was called through interface 1".into(),
    ))
}

unsafe extern "C" fn fate_probabilities<T: UserFateRule>(
    this: *const c_void,
    cell: &CellView<'_>,
    tissue: &Tissue,
) -> AbiResult<FateOutput> {
    // SAFETY: `this` points to a live `T` (see `FateObject::new`).
    let rule = unsafe { &*this.cast::<T>() };
    guarded(|| rule.probabilities(cell, tissue))
}

unsafe extern "C" fn fate_needs<T: UserFateRule>(this: *const c_void) -> Needs {
    // SAFETY: `this` points to a live `T`.
    let rule = unsafe { &*this.cast::<T>() };
    guarded(|| Ok(rule.needs())).unwrap_or(Needs::NONE)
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

unsafe extern "C" fn observer_sample_v1(
    _this: *mut c_void,
    _input: &ObserverInput<'_>,
) -> AbiResult<RVec<f64>> {
    RResult::RErr(AbiError::error(
        "this plugin implements interface version 2; it was called through interface 1".into(),
    ))
}

unsafe extern "C" fn observer_summary_v1(
    _this: *const c_void,
    _input: &ObserverInput<'_>,
) -> AbiResult<SummaryPairs> {
    RResult::RErr(AbiError::error(
        "this plugin implements interface version 2; it was called through interface 1".into(),
    ))
}

unsafe extern "C" fn observer_sample<T: UserObserver>(
    this: *mut c_void,
    input: &ObserverView<'_>,
) -> AbiResult<RVec<f64>> {
    // SAFETY: `this` points to a live `T`; the host holds `&mut` on the object.
    let o = unsafe { &mut *this.cast::<T>() };
    guarded(|| o.sample(input).map(RVec::from))
}

unsafe extern "C" fn observer_summary<T: UserObserver>(
    this: *const c_void,
    input: &ObserverView<'_>,
) -> AbiResult<SummaryPairs> {
    // SAFETY: `this` points to a live `T`.
    let o = unsafe { &*this.cast::<T>() };
    guarded(|| {
        o.summary(input)
            .map(|v| v.into_iter().map(|(k, x)| Tuple2(RString::from(k), x)).collect())
    })
}

unsafe extern "C" fn observer_needs<T: UserObserver>(this: *const c_void) -> Needs {
    // SAFETY: `this` points to a live `T`.
    let o = unsafe { &*this.cast::<T>() };
    guarded(|| Ok(o.needs())).unwrap_or(Needs::NONE)
}

unsafe extern "C" fn observer_cell_columns<T: UserObserver>(this: *const c_void) -> AbiResult<RVec<RString>> {
    // SAFETY: `this` points to a live `T`.
    let o = unsafe { &*this.cast::<T>() };
    guarded(|| Ok(o.cell_columns().into_iter().map(RString::from).collect()))
}

unsafe extern "C" fn observer_cell_values<T: UserObserver>(
    this: *const c_void,
    input: &ObserverView<'_>,
) -> AbiResult<RVec<f64>> {
    // SAFETY: `this` points to a live `T`.
    let o = unsafe { &*this.cast::<T>() };
    guarded(|| o.cell_values(input).map(RVec::from))
}

unsafe extern "C" fn observer_save_state<T: UserObserver>(
    this: *const c_void,
) -> AbiResult<ROption<RVec<u8>>> {
    // SAFETY: `this` points to a live `T`.
    let o = unsafe { &*this.cast::<T>() };
    guarded(|| o.save_state().map(|s| s.map(RVec::from).into()))
}

unsafe extern "C" fn observer_restore_state<T: UserObserver>(
    this: *mut c_void,
    state: RSlice<'_, u8>,
) -> AbiResult<()> {
    // SAFETY: `this` points to a live `T`; the host holds `&mut` on the object.
    let o = unsafe { &mut *this.cast::<T>() };
    guarded(|| o.restore_state(state.as_slice()))
}

impl<T: UserFateRule> Shims<T> {
    abi_stable::staticref! {
        const FATE_WM: WithMetadata<FateVTable> = WithMetadata::new(FateVTable {
            drop_object: drop_box::<T>,
            probabilities: fate_probabilities_v1,
            probabilities_v2: fate_probabilities::<T>,
            needs: fate_needs::<T>,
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
            sample: observer_sample_v1,
            summary: observer_summary_v1,
            sample_v2: observer_sample::<T>,
            summary_v2: observer_summary::<T>,
            needs: observer_needs::<T>,
            cell_columns: observer_cell_columns::<T>,
            cell_values: observer_cell_values::<T>,
            save_state: observer_save_state::<T>,
            restore_state: observer_restore_state::<T>,
        })
    }
    const OBSERVER: ObserverVTable_Ref = ObserverVTable_Ref(Self::OBSERVER_WM.as_prefix());
}
