//! # tessera-loader
//!
//! User plugins from dynamic libraries: opening the library a scenario
//! names, checking its interface, and adapting its models to the core
//! traits ([`FateRule`], [`EnergyTerm`], [`Observer`]).
//!
//! **May depend on:** `tessera-core` (the traits it adapts to) and
//! `tessera-abi` (the interface it checks), plus `libloading` and
//! `abi_stable`. It is its own crate so that `tessera-abi`, which every user
//! plugin compiles, carries none of the host-side loading.
//!
//! **Promises:** a library is opened only at a path a scenario names; no Rust
//! `dyn Trait` and no panic crosses the boundary; a plugin failure never
//! panics the host: it is recorded and the run stops with
//! `StopReason::PluginFailed`. It never prints (errors are [`DylibError`],
//! logs go through `tracing`).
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
//! every type reachable from the root module, and we check
//! [`tessera_abi::INTERFACE_VERSION`]. A library is opened once per process
//! and never unloaded (its objects and vtables point into it).
//!
//! [`fate_rule`], [`energy_term`] and [`observer`] return the plugin's model
//! behind the core trait (the adapters of `adapters.rs`; a plugin error or
//! panic is caught inside the plugin by the interface's shims).

use abi_stable::library::{AbiHeaderRef, ROOT_MODULE_LOADER_NAME_WITH_NUL};
use abi_stable::std_types::RResult;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};
use tessera_abi::{AbiError, ModelKind, TesseraPlugin_Ref, INTERFACE_VERSION};
use tessera_core::energy::EnergyTerm;
use tessera_core::fate::FateRule;
use tessera_core::observer::Observer;

mod adapters;
pub use adapters::{DylibEnergy, DylibFate, DylibObserver};

/// Why a plugin model could not be loaded. Every variant is bad input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DylibError {
    /// No file at the path.
    #[error("{}: no such plugin library", .0.display())]
    Missing(PathBuf),
    /// The file is not a loadable shared library.
    #[error("{}: not a shared library: {message}", path.display())]
    NotALibrary {
        /// The file.
        path: PathBuf,
        /// The loader's message.
        message: String,
    },
    /// A shared library without Tessera's root module.
    #[error("{}: not a Tessera plugin (it exports no abi_stable root module; was it built with `#[export_root_module]`?)", .0.display())]
    NotAPlugin(PathBuf),
    /// Built against another interface.
    #[error("{}: built against an incompatible plugin interface: {message}", path.display())]
    Incompatible {
        /// The file.
        path: PathBuf,
        /// What differs.
        message: String,
    },
    /// The library has no model of that kind and name.
    #[error("{}: no {kind} `{name}` in this plugin; it has: {available}", path.display())]
    UnknownModel {
        /// The file.
        path: PathBuf,
        /// "fate rule", "energy term" or "observer".
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The names it has, comma-separated (or "none").
        available: String,
    },
    /// The plugin refused its configuration (or panicked reading it).
    #[error("{}: {kind} `{name}` rejected its config: {message}", path.display())]
    Config {
        /// The file.
        path: PathBuf,
        /// Model kind.
        kind: &'static str,
        /// Model name.
        name: String,
        /// The plugin's message.
        message: String,
    },
}

impl DylibError {
    /// The scenario field (under the plugin reference) the error is about.
    pub fn field(&self) -> &'static str {
        match self {
            DylibError::UnknownModel { .. } => "name",
            DylibError::Config { .. } => "config",
            _ => "path",
        }
    }
}

fn libraries() -> &'static Mutex<BTreeMap<PathBuf, TesseraPlugin_Ref>> {
    static LIBS: OnceLock<Mutex<BTreeMap<PathBuf, TesseraPlugin_Ref>>> = OnceLock::new();
    LIBS.get_or_init(|| Mutex::new(BTreeMap::new()))
}

/// Open the plugin library at `path` (once per process) and check its interface.
pub fn open(path: &Path) -> Result<TesseraPlugin_Ref, DylibError> {
    let canonical = path
        .canonicalize()
        .map_err(|_| DylibError::Missing(path.to_path_buf()))?;
    let mut libs = libraries().lock().unwrap_or_else(|e| e.into_inner());
    if let Some(m) = libs.get(&canonical) {
        return Ok(*m);
    }
    let incompatible = |message: String| DylibError::Incompatible {
        path: path.to_path_buf(),
        message,
    };
    // SAFETY: opening a library runs its initialisers; the user named this
    // file in the scenario, which is the trust boundary of a plugin.
    let lib = unsafe { libloading::Library::new(&canonical) }.map_err(|e| DylibError::NotALibrary {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    // SAFETY: the symbol, if present, is abi_stable's `AbiHeaderRef` static.
    let header: AbiHeaderRef =
        unsafe { lib.get::<AbiHeaderRef>(ROOT_MODULE_LOADER_NAME_WITH_NUL.as_bytes()) }
            .map(|s| *s)
            .map_err(|_| DylibError::NotAPlugin(path.to_path_buf()))?;
    let header = header.upgrade().map_err(|e| incompatible(e.to_string()))?;
    let module = header
        .init_root_module::<TesseraPlugin_Ref>()
        .map_err(|e| incompatible(e.to_string()))?;
    if module.interface_version() != INTERFACE_VERSION {
        return Err(incompatible(format!(
            "it implements interface version {}, this tessera implements version {INTERFACE_VERSION}",
            module.interface_version()
        )));
    }
    // Never unloaded: the objects it makes point into it.
    std::mem::forget(lib);
    tracing::info!(path = %canonical.display(), "plugin library loaded");
    libs.insert(canonical, module);
    Ok(module)
}

fn kind_name(kind: ModelKind) -> &'static str {
    match kind {
        ModelKind::Fate => "fate rule",
        ModelKind::Energy => "energy term",
        ModelKind::Observer => "observer",
    }
}

/// Check that the library has a model of `kind` named `name`.
fn check_model(
    module: TesseraPlugin_Ref,
    path: &Path,
    kind: ModelKind,
    name: &str,
) -> Result<(), DylibError> {
    let models = (module.models())();
    let names: Vec<&str> = models
        .iter()
        .filter(|m| m.kind == kind)
        .map(|m| m.name.as_str())
        .collect();
    if names.contains(&name) {
        return Ok(());
    }
    Err(DylibError::UnknownModel {
        path: path.to_path_buf(),
        kind: kind_name(kind),
        name: name.to_string(),
        available: if names.is_empty() {
            "none".to_string()
        } else {
            names.join(", ")
        },
    })
}

fn label(kind: ModelKind, name: &str, path: &Path) -> String {
    format!("{} `{name}` (plugin {})", kind_name(kind), path.display())
}

fn build<T>(
    path: &Path,
    kind: ModelKind,
    name: &str,
    config: &str,
    make: impl FnOnce(TesseraPlugin_Ref) -> RResult<T, AbiError>,
) -> Result<T, DylibError> {
    let module = open(path)?;
    check_model(module, path, kind, name)?;
    make(module).into_result().map_err(|e| DylibError::Config {
        path: path.to_path_buf(),
        kind: kind_name(kind),
        name: name.to_string(),
        message: if config.trim().is_empty() {
            e.to_string()
        } else {
            format!("{e} (config: {})", config.trim())
        },
    })
}

/// The fate rule `name` of the library at `path`, configured with RON `config`.
pub fn fate_rule(path: &Path, name: &str, config: &str) -> Result<Box<dyn FateRule>, DylibError> {
    let obj = build(path, ModelKind::Fate, name, config, |m| {
        (m.new_fate())(name.into(), config.into())
    })?;
    Ok(Box::new(DylibFate::new(obj, label(ModelKind::Fate, name, path))))
}

/// The energy term `name` of the library at `path`.
pub fn energy_term(path: &Path, name: &str, config: &str) -> Result<Box<dyn EnergyTerm>, DylibError> {
    let obj = build(path, ModelKind::Energy, name, config, |m| {
        (m.new_energy())(name.into(), config.into())
    })?;
    Ok(Box::new(DylibEnergy::new(
        obj,
        label(ModelKind::Energy, name, path),
    )))
}

/// The observer `name` of the library at `path`.
pub fn observer(path: &Path, name: &str, config: &str) -> Result<Box<dyn Observer>, DylibError> {
    let obj = build(path, ModelKind::Observer, name, config, |m| {
        (m.new_observer())(name.into(), config.into())
    })?;
    let config_error = |message: String| DylibError::Config {
        path: path.to_path_buf(),
        kind: "observer",
        name: name.to_string(),
        message,
    };
    let columns = obj
        .columns()
        .into_result()
        .map_err(|e| config_error(format!("columns: {e}")))?
        .into_iter()
        .map(String::from)
        .collect();
    Ok(Box::new(DylibObserver::new(
        obj,
        label(ModelKind::Observer, name, path),
        columns,
    )))
}
