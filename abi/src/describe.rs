//! The `#[repr(C)]` data of interface version 2 that describes a library's
//! models and checks their configuration: [`ModelDescription`] with its
//! [`ParamDescription`]s (`tessera plugins --library`) and
//! [`ConfigCheck`], the resolved config or every [`ConfigProblem`].

use crate::data::ModelKind;
use abi_stable::std_types::{RString, RVec};
use abi_stable::StableAbi;

/// One field of a model's `config`.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq)]
pub struct ParamDescription {
    /// Field name.
    pub name: RString,
    /// Its default, as RON text.
    pub default: RString,
    /// Unit (empty when dimensionless or not given).
    pub unit: RString,
    /// What it means (empty when not given).
    pub doc: RString,
}

/// One model of a library, with its parameters.
#[repr(C)]
#[derive(StableAbi, Clone, Debug)]
pub struct ModelDescription {
    /// Kind.
    pub kind: ModelKind,
    /// Name used in scenarios.
    pub name: RString,
    /// One-line description.
    pub description: RString,
    /// Whether the config is read by `tessera_abi::config` (then `params`
    /// lists every field and Tessera gets the resolved config); otherwise the
    /// model reads the text itself and `params` is empty.
    pub described: bool,
    /// The config's fields with their defaults.
    pub params: RVec<ParamDescription>,
}

/// One thing wrong with a config.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq)]
pub struct ConfigProblem {
    /// The field's path inside `config` (`lifespan`, `form`; empty for the whole config).
    pub field: RString,
    /// What is wrong, and what is expected.
    pub message: RString,
}

/// The result of checking a config.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq)]
pub struct ConfigCheck {
    /// The config with every default filled in (RON); empty when there are problems.
    pub resolved: RString,
    /// Every problem found (empty when the config is good).
    pub problems: RVec<ConfigProblem>,
}
