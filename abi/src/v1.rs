//! The shapes of interface version 1, frozen, for loading version-1 plugins.
//!
//! abi_stable accepts a library whose prefix types have *more* fields than
//! the host's, never fewer, so a version-1 library (whose root module and
//! vtables end where version 1 ended) fails the layout check against the
//! version-2 types. The host therefore checks such a library against these
//! copies of the version-1 prefix types — same names, same fields, so the
//! check is the real one — and then sees its root module through the
//! version-2 type ([`upgrade`]): the prefix fields are identical, and the
//! accessors of the appended fields read the library's own field metadata
//! and return `None`, which is how the host knows to call the version-1
//! methods. Nothing here may change; types of version 1 that version 2 did
//! not extend (`FateInput`, `EnergyObject`, …) are shared with it.

#![allow(missing_docs)]

use crate::data::{FateInput, FateOutput, ModelInfo, ObserverInput};
use crate::error::AbiResult;
use crate::objects::{EnergyObject, SummaryPairs};
use abi_stable::library::RootModule;
use abi_stable::prefix_type::PrefixRefTrait;
use abi_stable::std_types::{RStr, RString, RVec};
use abi_stable::{package_version_strings, sabi_types::VersionStrings, StableAbi};
use std::ffi::c_void;

/// Version 1 of `crate::FateVTable`.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = FateVTable_Ref)))]
#[sabi(missing_field(panic))]
pub struct FateVTable {
    pub drop_object: unsafe extern "C" fn(*mut c_void),
    #[sabi(last_prefix_field)]
    pub probabilities: unsafe extern "C" fn(*const c_void, &FateInput) -> AbiResult<FateOutput>,
}

/// Version 1 of `crate::ObserverVTable`.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = ObserverVTable_Ref)))]
#[sabi(missing_field(panic))]
pub struct ObserverVTable {
    pub drop_object: unsafe extern "C" fn(*mut c_void),
    pub columns: unsafe extern "C" fn(*const c_void) -> AbiResult<RVec<RString>>,
    pub sample: unsafe extern "C" fn(*mut c_void, &ObserverInput<'_>) -> AbiResult<RVec<f64>>,
    #[sabi(last_prefix_field)]
    pub summary: unsafe extern "C" fn(*const c_void, &ObserverInput<'_>) -> AbiResult<SummaryPairs>,
}

/// Version 1 of `crate::FateObject` (only its layout: never built or dropped here).
#[repr(C)]
#[derive(StableAbi)]
pub struct FateObject {
    this: *mut c_void,
    vtable: FateVTable_Ref,
}

/// Version 1 of `crate::ObserverObject` (only its layout).
#[repr(C)]
#[derive(StableAbi)]
pub struct ObserverObject {
    this: *mut c_void,
    vtable: ObserverVTable_Ref,
}

/// Version 1 of `crate::TesseraPlugin`.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = TesseraPlugin_Ref)))]
#[sabi(missing_field(panic))]
pub struct TesseraPlugin {
    pub interface_version: u32,
    pub models: extern "C" fn() -> RVec<ModelInfo>,
    pub new_fate: extern "C" fn(RStr<'_>, RStr<'_>) -> AbiResult<FateObject>,
    pub new_energy: extern "C" fn(RStr<'_>, RStr<'_>) -> AbiResult<EnergyObject>,
    #[sabi(last_prefix_field)]
    pub new_observer: extern "C" fn(RStr<'_>, RStr<'_>) -> AbiResult<ObserverObject>,
}

impl RootModule for TesseraPlugin_Ref {
    abi_stable::declare_root_module_statics! {TesseraPlugin_Ref}
    const BASE_NAME: &'static str = "tessera_plugin";
    const NAME: &'static str = "tessera_plugin";
    const VERSION_STRINGS: VersionStrings = package_version_strings!();
}

/// The root module of a version-1 library (checked against these types)
/// seen through the version-2 type.
pub fn upgrade(module: TesseraPlugin_Ref) -> crate::TesseraPlugin_Ref {
    // SAFETY: version 2 only appended fields after `last_prefix_field` of
    // each prefix type, and `FateObject`/`ObserverObject` are a pointer and
    // a prefix reference in both versions, so every prefix field has the
    // same type and offset. The prefix references point to the library's
    // `WithMetadata`, whose field accessibility lists only version-1 fields:
    // the version-2 accessors of the appended fields return `None`.
    unsafe { crate::TesseraPlugin_Ref::from_prefix_ref(module.to_prefix_ref().cast()) }
}
