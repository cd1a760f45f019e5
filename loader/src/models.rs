//! A library model by kind and name, configured with its RON `config`: the
//! name checked against the catalogue, the config checked by the plugin
//! (interface 2: every problem with its field, and the resolved config),
//! the object built and put behind the core trait.

use crate::adapters::{DylibEnergy, DylibFate, DylibObserver};
use crate::error::DylibError;
use crate::library::{names, open, Library, LibraryFile};
use abi_stable::std_types::RResult;
use std::path::Path;
use tessera_abi::{AbiError, ModelKind, TesseraPlugin_Ref};
use tessera_core::energy::EnergyTerm;
use tessera_core::fate::FateRule;
use tessera_core::observer::Observer;

/// A model built from a library, with what a reproducible run records of it.
pub struct Built<T> {
    /// The model behind its core trait.
    pub model: T,
    /// The library's file and hash.
    pub file: LibraryFile,
    /// Its interface version.
    pub interface_version: u32,
    /// The config with every default filled in, as the plugin resolved it
    /// (interface 2 with `tessera_abi::config`); otherwise the config as given.
    pub resolved_config: String,
}

fn label(kind: ModelKind, name: &str, path: &Path) -> String {
    format!("{} `{name}` (plugin {})", kind.as_str(), path.display())
}

/// Check that the library has a model of `kind` named `name`.
fn check_model(lib: &Library, path: &Path, kind: ModelKind, name: &str) -> Result<(), DylibError> {
    let names = names(lib, kind);
    if names.iter().any(|n| n == name) {
        return Ok(());
    }
    Err(DylibError::UnknownModel {
        path: path.to_path_buf(),
        kind: kind.as_str(),
        name: name.to_string(),
        available: if names.is_empty() {
            "none".to_string()
        } else {
            names.join(", ")
        },
    })
}

fn build<T>(
    path: &Path,
    kind: ModelKind,
    name: &str,
    config: &str,
    make: impl FnOnce(TesseraPlugin_Ref) -> RResult<T, AbiError>,
) -> Result<Built<T>, DylibError> {
    let (lib, file) = open(path)?;
    check_model(&lib, path, kind, name)?;
    let config_error = |message: String| DylibError::Config {
        path: path.to_path_buf(),
        kind: kind.as_str(),
        name: name.to_string(),
        message,
    };
    let resolved_config = match lib.module().check_config() {
        None => config.trim().to_string(),
        Some(check) => {
            let c = check(kind, name.into(), config.into())
                .into_result()
                .map_err(|e| config_error(e.to_string()))?;
            if !c.problems.is_empty() {
                return Err(DylibError::ConfigProblems {
                    path: path.to_path_buf(),
                    kind: kind.as_str(),
                    name: name.to_string(),
                    problems: c
                        .problems
                        .into_iter()
                        .map(|p| (p.field.into(), p.message.into()))
                        .collect(),
                });
            }
            c.resolved.into()
        }
    };
    let model = make(lib.module()).into_result().map_err(|e| {
        config_error(if config.trim().is_empty() {
            e.to_string()
        } else {
            format!("{e} (config: {})", config.trim())
        })
    })?;
    Ok(Built {
        model,
        file,
        interface_version: lib.interface_version,
        resolved_config,
    })
}

/// The fate rule `name` of the library at `path`, configured with RON `config`.
pub fn fate_rule(path: &Path, name: &str, config: &str) -> Result<Built<Box<dyn FateRule>>, DylibError> {
    let b = build(path, ModelKind::Fate, name, config, |m| {
        (m.new_fate())(name.into(), config.into())
    })?;
    let model: Box<dyn FateRule> = Box::new(DylibFate::new(b.model, label(ModelKind::Fate, name, path)));
    Ok(Built {
        model,
        file: b.file,
        interface_version: b.interface_version,
        resolved_config: b.resolved_config,
    })
}

/// The energy term `name` of the library at `path`.
pub fn energy_term(path: &Path, name: &str, config: &str) -> Result<Built<Box<dyn EnergyTerm>>, DylibError> {
    let b = build(path, ModelKind::Energy, name, config, |m| {
        (m.new_energy())(name.into(), config.into())
    })?;
    let model: Box<dyn EnergyTerm> =
        Box::new(DylibEnergy::new(b.model, label(ModelKind::Energy, name, path)));
    Ok(Built {
        model,
        file: b.file,
        interface_version: b.interface_version,
        resolved_config: b.resolved_config,
    })
}

/// The observer `name` of the library at `path`.
pub fn observer(path: &Path, name: &str, config: &str) -> Result<Built<Box<dyn Observer>>, DylibError> {
    let b = build(path, ModelKind::Observer, name, config, |m| {
        (m.new_observer())(name.into(), config.into())
    })?;
    let config_error = |message: String| DylibError::Config {
        path: path.to_path_buf(),
        kind: "observer",
        name: name.to_string(),
        message,
    };
    let obj = b.model;
    let columns = obj
        .columns()
        .into_result()
        .map_err(|e| config_error(format!("columns: {e}")))?
        .into_iter()
        .map(String::from)
        .collect();
    let cell_columns = obj
        .cell_columns()
        .into_result()
        .map_err(|e| config_error(format!("cell_columns: {e}")))?
        .into_iter()
        .map(String::from)
        .collect();
    let model: Box<dyn Observer> = Box::new(DylibObserver::new(
        obj,
        label(ModelKind::Observer, name, path),
        columns,
        cell_columns,
    ));
    Ok(Built {
        model,
        file: b.file,
        interface_version: b.interface_version,
        resolved_config: b.resolved_config,
    })
}
