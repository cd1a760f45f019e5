//! The root module a plugin exports ([`TesseraPlugin`], a prefix type) and
//! its functions, which look a model up by name in the [`Plugin`]'s
//! catalogue and build, describe or check it — each call guarded.

use crate::catalog::{ConfigSchema, Entry, Plugin};
use crate::data::{ModelInfo, ModelKind};
use crate::describe::{ConfigCheck, ModelDescription};
use crate::error::{guarded, AbiResult};
use crate::objects::{EnergyObject, FateObject, ObserverObject};
use crate::INTERFACE_VERSION;
use abi_stable::library::RootModule;
use abi_stable::prefix_type::PrefixTypeTrait;
use abi_stable::std_types::{RStr, RVec};
use abi_stable::{package_version_strings, sabi_types::VersionStrings, StableAbi};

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
    /// Every model with its parameters (interface 2).
    #[sabi(missing_field(option))]
    pub describe: extern "C" fn() -> RVec<ModelDescription>,
    /// Check a model's config: the resolved config or every problem (interface 2).
    #[sabi(missing_field(option))]
    pub check_config: extern "C" fn(ModelKind, RStr<'_>, RStr<'_>) -> AbiResult<ConfigCheck>,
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
        describe: describe::<P>,
        check_config: check_config::<P>,
    }
    .leak_into_prefix()
}

/// `(kind, name, description, config schema)` of every entry.
fn catalogue<P: Plugin>() -> Vec<(ModelKind, &'static str, &'static str, Option<ConfigSchema>)> {
    fn rows<T>(kind: ModelKind, entries: &'static [Entry<T>]) -> impl Iterator<Item = Row> {
        entries
            .iter()
            .map(move |e| (kind, e.name, e.description, e.config))
    }
    type Row = (ModelKind, &'static str, &'static str, Option<ConfigSchema>);
    rows(ModelKind::Fate, P::FATE_RULES)
        .chain(rows(ModelKind::Energy, P::ENERGY_TERMS))
        .chain(rows(ModelKind::Observer, P::OBSERVERS))
        .collect()
}

extern "C" fn models<P: Plugin>() -> RVec<ModelInfo> {
    catalogue::<P>()
        .into_iter()
        .map(|(kind, name, description, _)| ModelInfo {
            kind,
            name: name.into(),
            description: description.into(),
        })
        .collect()
}

extern "C" fn describe<P: Plugin>() -> RVec<ModelDescription> {
    catalogue::<P>()
        .into_iter()
        .map(|(kind, name, description, schema)| ModelDescription {
            kind,
            name: name.into(),
            description: description.into(),
            described: schema.is_some(),
            params: schema.map(|s| (s.params)().into()).unwrap_or_default(),
        })
        .collect()
}

extern "C" fn check_config<P: Plugin>(
    kind: ModelKind,
    name: RStr<'_>,
    config: RStr<'_>,
) -> AbiResult<ConfigCheck> {
    guarded(|| {
        let found = catalogue::<P>()
            .into_iter()
            .find(|(k, n, _, _)| *k == kind && *n == name.as_str());
        match found {
            None => Err(format!("no {} `{}` in this plugin", kind.as_str(), name.as_str())),
            Some((_, _, _, Some(schema))) => Ok((schema.check)(config.as_str())),
            // Read by the model itself: recorded as written.
            Some((_, _, _, None)) => Ok(ConfigCheck {
                resolved: config.as_str().into(),
                problems: RVec::new(),
            }),
        }
    })
}

trait List<T: 'static> {
    const KIND: ModelKind;
    fn entries<P: Plugin>() -> &'static [Entry<T>];
}
struct FateList;
struct EnergyList;
struct ObserverList;
impl List<FateObject> for FateList {
    const KIND: ModelKind = ModelKind::Fate;
    fn entries<P: Plugin>() -> &'static [Entry<FateObject>] {
        P::FATE_RULES
    }
}
impl List<EnergyObject> for EnergyList {
    const KIND: ModelKind = ModelKind::Energy;
    fn entries<P: Plugin>() -> &'static [Entry<EnergyObject>] {
        P::ENERGY_TERMS
    }
}
impl List<ObserverObject> for ObserverList {
    const KIND: ModelKind = ModelKind::Observer;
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
                L::KIND.as_str(),
                name.as_str(),
                entries.iter().map(|e| e.name).collect::<Vec<_>>().join(", ")
            )),
        }
    })
}
