//! The plugin registry: every built-in or user plugin registers under a
//! stable name with a one-line description and a parameter table.
//!
//! **Architecture invariant:** a scenario refers to plugins only by registered
//! name; registering a name twice is an error.

use crate::boundary::Boundary;
use crate::energy::EnergyTerm;
use crate::fate::FateRule;
use crate::observer::Observer;
use std::collections::BTreeMap;

/// Description of one numeric parameter of a plugin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name used in the scenario.
    pub name: &'static str,
    /// Value used when the scenario leaves it out.
    pub default: f64,
    /// Unit, e.g. `"µm"`, `"ε"`, `"1"` for dimensionless.
    pub unit: &'static str,
    /// Smallest valid value (inclusive), if any.
    pub min: Option<f64>,
    /// Largest valid value (inclusive), if any.
    pub max: Option<f64>,
    /// One-line description.
    pub description: &'static str,
}

impl ParamSpec {
    /// A parameter with no range limits.
    pub const fn new(
        name: &'static str,
        default: f64,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            default,
            unit,
            min: None,
            max: None,
            description,
        }
    }
    /// Restrict to `[min, max]`.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.max = Some(max);
        self
    }
    /// Restrict to `>= min`.
    pub const fn at_least(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }
}

/// Name, description and parameters of a plugin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PluginInfo {
    /// Stable name used in scenarios.
    pub name: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Parameters with defaults and units.
    pub params: &'static [ParamSpec],
}

/// Validated parameter values of one plugin instance (defaults filled in).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    values: BTreeMap<String, f64>,
}

impl Params {
    /// Check `given` against `info.params`, fill defaults, and report every problem.
    pub fn resolve(info: &PluginInfo, given: &BTreeMap<String, f64>) -> Result<Params, Vec<String>> {
        let mut errors = Vec::new();
        for key in given.keys() {
            if !info.params.iter().any(|p| p.name == key) {
                let valid: Vec<&str> = info.params.iter().map(|p| p.name).collect();
                errors.push(if valid.is_empty() {
                    format!("plugin `{}` takes no parameters, found `{key}`", info.name)
                } else {
                    format!(
                        "unknown parameter `{key}` for plugin `{}`; valid parameters: {}",
                        info.name,
                        valid.join(", ")
                    )
                });
            }
        }
        let mut values = BTreeMap::new();
        for spec in info.params {
            let v = given.get(spec.name).copied().unwrap_or(spec.default);
            if !v.is_finite() {
                errors.push(format!("`{}.{}` must be finite, got {v}", info.name, spec.name));
            }
            if let Some(min) = spec.min {
                if v < min {
                    errors.push(format!(
                        "`{}.{}` = {v} is below its minimum {min} {}",
                        info.name, spec.name, spec.unit
                    ));
                }
            }
            if let Some(max) = spec.max {
                if v > max {
                    errors.push(format!(
                        "`{}.{}` = {v} is above its maximum {max} {}",
                        info.name, spec.name, spec.unit
                    ));
                }
            }
            values.insert(spec.name.to_string(), v);
        }
        if errors.is_empty() {
            Ok(Params { values })
        } else {
            Err(errors)
        }
    }

    /// Value of a declared parameter. Panics if `name` was not declared: that is a plugin bug.
    pub fn get(&self, name: &str) -> f64 {
        match self.values.get(name) {
            Some(v) => *v,
            None => panic!("plugin asked for undeclared parameter `{name}`"),
        }
    }

    /// All values, by name.
    pub fn values(&self) -> &BTreeMap<String, f64> {
        &self.values
    }
}

/// Builds an energy term from validated parameters.
pub type EnergyFactory = fn(&Params) -> Result<Box<dyn EnergyTerm>, Vec<String>>;
/// Builds a fate rule from validated parameters.
pub type FateFactory = fn(&Params) -> Result<Box<dyn FateRule>, Vec<String>>;
/// Builds a boundary from validated parameters.
pub type BoundaryFactory = fn(&Params) -> Result<Box<dyn Boundary>, Vec<String>>;
/// Builds an observer from validated parameters.
pub type ObserverFactory = fn(&Params) -> Result<Box<dyn Observer>, Vec<String>>;

/// The four plugin kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum PluginKind {
    /// [`EnergyTerm`]
    Energy,
    /// [`FateRule`]
    Fate,
    /// [`Boundary`]
    Boundary,
    /// [`Observer`]
    Observer,
}

impl PluginKind {
    /// Lower-case name as used in scenarios and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            PluginKind::Energy => "energy",
            PluginKind::Fate => "fate",
            PluginKind::Boundary => "boundary",
            PluginKind::Observer => "observer",
        }
    }
}

/// Errors from registration and look-up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RegistryError {
    /// A name was registered twice for one kind.
    #[error("{kind} plugin `{name}` is registered twice")]
    Duplicate {
        /// Plugin kind.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// No plugin of that kind has this name.
    #[error("unknown {kind} plugin `{name}`; valid names: {}", valid.join(", "))]
    Unknown {
        /// Plugin kind.
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// Registered names.
        valid: Vec<String>,
    },
}

/// One registered plugin.
#[derive(Clone, Copy)]
pub struct Entry<F> {
    /// Name, description, parameters.
    pub info: PluginInfo,
    /// Constructor.
    pub factory: F,
}

/// All registered plugins, by kind, in registration order.
#[derive(Default, Clone)]
pub struct Registry {
    energy: Vec<Entry<EnergyFactory>>,
    fate: Vec<Entry<FateFactory>>,
    boundary: Vec<Entry<BoundaryFactory>>,
    observer: Vec<Entry<ObserverFactory>>,
}

fn add<F>(
    list: &mut Vec<Entry<F>>,
    kind: PluginKind,
    info: PluginInfo,
    factory: F,
) -> Result<(), RegistryError> {
    if list.iter().any(|e| e.info.name == info.name) {
        return Err(RegistryError::Duplicate {
            kind: kind.as_str(),
            name: info.name.to_string(),
        });
    }
    list.push(Entry { info, factory });
    Ok(())
}

fn find<'r, F>(list: &'r [Entry<F>], kind: PluginKind, name: &str) -> Result<&'r Entry<F>, RegistryError> {
    list.iter()
        .find(|e| e.info.name == name)
        .ok_or_else(|| RegistryError::Unknown {
            kind: kind.as_str(),
            name: name.to_string(),
            valid: list.iter().map(|e| e.info.name.to_string()).collect(),
        })
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }
    /// Register an energy term.
    pub fn register_energy(&mut self, info: PluginInfo, f: EnergyFactory) -> Result<(), RegistryError> {
        add(&mut self.energy, PluginKind::Energy, info, f)
    }
    /// Register a fate rule.
    pub fn register_fate(&mut self, info: PluginInfo, f: FateFactory) -> Result<(), RegistryError> {
        add(&mut self.fate, PluginKind::Fate, info, f)
    }
    /// Register a boundary.
    pub fn register_boundary(&mut self, info: PluginInfo, f: BoundaryFactory) -> Result<(), RegistryError> {
        add(&mut self.boundary, PluginKind::Boundary, info, f)
    }
    /// Register an observer.
    pub fn register_observer(&mut self, info: PluginInfo, f: ObserverFactory) -> Result<(), RegistryError> {
        add(&mut self.observer, PluginKind::Observer, info, f)
    }
    /// Look up an energy term.
    pub fn energy(&self, name: &str) -> Result<&Entry<EnergyFactory>, RegistryError> {
        find(&self.energy, PluginKind::Energy, name)
    }
    /// Look up a fate rule.
    pub fn fate(&self, name: &str) -> Result<&Entry<FateFactory>, RegistryError> {
        find(&self.fate, PluginKind::Fate, name)
    }
    /// Look up a boundary.
    pub fn boundary(&self, name: &str) -> Result<&Entry<BoundaryFactory>, RegistryError> {
        find(&self.boundary, PluginKind::Boundary, name)
    }
    /// Look up an observer.
    pub fn observer(&self, name: &str) -> Result<&Entry<ObserverFactory>, RegistryError> {
        find(&self.observer, PluginKind::Observer, name)
    }
    /// Every registered plugin with its kind, in kind then registration order.
    pub fn all(&self) -> Vec<(PluginKind, PluginInfo)> {
        let mut out = Vec::new();
        out.extend(self.energy.iter().map(|e| (PluginKind::Energy, e.info)));
        out.extend(self.fate.iter().map(|e| (PluginKind::Fate, e.info)));
        out.extend(self.boundary.iter().map(|e| (PluginKind::Boundary, e.info)));
        out.extend(self.observer.iter().map(|e| (PluginKind::Observer, e.info)));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: &[ParamSpec] = &[ParamSpec::new("k", 1.0, "ε/µm²", "stiffness").at_least(0.0)];
    const INFO: PluginInfo = PluginInfo {
        name: "t",
        description: "test",
        params: P,
    };

    #[test]
    fn duplicate_names_are_rejected() {
        let mut r = Registry::new();
        let f: ObserverFactory = |_| Err(vec![]);
        r.register_observer(INFO, f).unwrap();
        assert!(matches!(
            r.register_observer(INFO, f),
            Err(RegistryError::Duplicate { .. })
        ));
    }

    #[test]
    fn unknown_name_lists_valid_ones() {
        let mut r = Registry::new();
        r.register_observer(INFO, |_| Err(vec![])).unwrap();
        let err = r.observer("x").err().unwrap().to_string();
        assert!(err.contains("valid names: t"), "{err}");
    }

    #[test]
    fn params_report_all_problems_and_fill_defaults() {
        let mut given = BTreeMap::new();
        given.insert("k".to_string(), -1.0);
        given.insert("q".to_string(), 1.0);
        let errs = Params::resolve(&INFO, &given).unwrap_err();
        assert_eq!(errs.len(), 2, "{errs:?}");
        assert!(errs.iter().any(|e| e.contains("valid parameters: k")));
        let p = Params::resolve(&INFO, &BTreeMap::new()).unwrap();
        assert_eq!(p.get("k"), 1.0);
    }
}
