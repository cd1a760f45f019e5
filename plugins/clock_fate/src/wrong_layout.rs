//! Test: a root module whose layout differs from `tessera_abi::TesseraPlugin`
//! (feature `wrong-layout`): `interface_version` is a `u64` and a field is missing.

#![allow(non_camel_case_types)]

use abi_stable::library::RootModule;
use abi_stable::prefix_type::PrefixTypeTrait;
use abi_stable::{package_version_strings, sabi_types::VersionStrings, StableAbi};

#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = TesseraPlugin_Ref)))]
#[sabi(missing_field(panic))]
pub struct TesseraPlugin {
    #[sabi(last_prefix_field)]
    pub interface_version: u64,
}

impl RootModule for TesseraPlugin_Ref {
    abi_stable::declare_root_module_statics! {TesseraPlugin_Ref}
    const BASE_NAME: &'static str = "tessera_plugin";
    const NAME: &'static str = "tessera_plugin";
    const VERSION_STRINGS: VersionStrings = package_version_strings!();
}

/// The mismatched root module.
#[abi_stable::export_root_module]
pub fn tessera_plugin_root() -> TesseraPlugin_Ref {
    TesseraPlugin {
        interface_version: u64::from(tessera_abi::INTERFACE_VERSION),
    }
    .leak_into_prefix()
}
