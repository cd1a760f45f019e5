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

/// The unit of a dimensionless number, as a [`ParamSpec`] writes it. Shown
/// as nothing ([`unit_suffix`]).
pub const DIMENSIONLESS: &str = "1";

/// A unit as shown after a number: `" µm"`, or nothing for a dimensionless
/// number (and for a parameter without unit, a choice).
pub fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() || unit == DIMENSIONLESS {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// One option of a choice parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Choice {
    /// The name a scenario writes (`logistic`).
    pub name: &'static str,
    /// What it selects, in one line.
    pub description: &'static str,
}

/// What values a parameter takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    /// A number, optionally bounded (inclusive).
    Number {
        /// Value used when the scenario leaves it out.
        default: f64,
        /// Smallest valid value, if any.
        min: Option<f64>,
        /// Largest valid value, if any.
        max: Option<f64>,
    },
    /// One of a few named options.
    Choice {
        /// The option used when the scenario leaves it out (one of `options`).
        default: &'static str,
        /// Every option, in the order `tessera plugins` lists them.
        options: &'static [Choice],
    },
}

/// Description of one parameter of a plugin: a number or a choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name used in the scenario.
    pub name: &'static str,
    /// A number (with default and range) or a choice (with its options).
    pub kind: ParamKind,
    /// Unit of a number, e.g. `"µm"`, `"ε"`, [`DIMENSIONLESS`]; `""` for a choice.
    pub unit: &'static str,
    /// One-line description.
    pub description: &'static str,
}

impl ParamSpec {
    /// A number parameter with no range limits.
    pub const fn new(
        name: &'static str,
        default: f64,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            kind: ParamKind::Number {
                default,
                min: None,
                max: None,
            },
            unit,
            description,
        }
    }
    /// A choice parameter: one of `options` by name, `default` if left out.
    pub const fn choice(
        name: &'static str,
        default: &'static str,
        options: &'static [Choice],
        description: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            kind: ParamKind::Choice { default, options },
            unit: "",
            description,
        }
    }
    /// Restrict a number to `[min, max]`.
    pub const fn range(self, min: f64, max: f64) -> Self {
        match self.kind {
            ParamKind::Number { default, .. } => ParamSpec {
                kind: ParamKind::Number {
                    default,
                    min: Some(min),
                    max: Some(max),
                },
                ..self
            },
            ParamKind::Choice { .. } => panic!("range() restricts a number parameter, not a choice"),
        }
    }
    /// Restrict a number to `>= min`.
    pub const fn at_least(self, min: f64) -> Self {
        match self.kind {
            ParamKind::Number { default, max, .. } => ParamSpec {
                kind: ParamKind::Number {
                    default,
                    min: Some(min),
                    max,
                },
                ..self
            },
            ParamKind::Choice { .. } => panic!("at_least() restricts a number parameter, not a choice"),
        }
    }
    /// The value used when a scenario leaves the parameter out.
    pub fn default_value(&self) -> ParamValue {
        match self.kind {
            ParamKind::Number { default, .. } => ParamValue::Number(default),
            ParamKind::Choice { default, .. } => ParamValue::Name(default.to_string()),
        }
    }
    /// The options of a choice (empty for a number).
    pub fn options(&self) -> &'static [Choice] {
        match self.kind {
            ParamKind::Number { .. } => &[],
            ParamKind::Choice { options, .. } => options,
        }
    }
    /// The valid values as text: `[a, b]`, `≥ a`, `≤ b` or `any` for a
    /// number; the option names for a choice (`a | b`).
    pub fn range_text(&self) -> String {
        match self.kind {
            ParamKind::Number { min, max, .. } => match (min, max) {
                (Some(a), Some(b)) => format!("[{a}, {b}]"),
                (Some(a), None) => format!("≥ {a}"),
                (None, Some(b)) => format!("≤ {b}"),
                (None, None) => "any".to_string(),
            },
            ParamKind::Choice { options, .. } => names(options, " | "),
        }
    }
}

fn names(options: &[Choice], sep: &str) -> String {
    options.iter().map(|c| c.name).collect::<Vec<_>>().join(sep)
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

/// The value of one parameter: a number, or the name of one option of a choice.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A number (integers are numbers too).
    Number(f64),
    /// A name (`logistic`).
    Name(String),
}

impl ParamValue {
    /// The number, if it is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            ParamValue::Number(v) => Some(*v),
            ParamValue::Name(_) => None,
        }
    }
    /// The name, if it is one.
    pub fn name(&self) -> Option<&str> {
        match self {
            ParamValue::Number(_) => None,
            ParamValue::Name(n) => Some(n),
        }
    }
}

impl From<f64> for ParamValue {
    fn from(v: f64) -> Self {
        ParamValue::Number(v)
    }
}

impl From<&str> for ParamValue {
    fn from(n: &str) -> Self {
        ParamValue::Name(n.to_string())
    }
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Number(v) => write!(f, "{v}"),
            ParamValue::Name(n) => f.write_str(n),
        }
    }
}

/// Validated parameter values of one plugin instance (defaults filled in).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    values: BTreeMap<String, ParamValue>,
}

impl Params {
    /// Check `given` (numbers, or numbers and names) against `info.params`,
    /// fill defaults, and report every problem: an unknown name, a number
    /// out of range or not finite, a name where a number is expected, and a
    /// number or an unknown name where a choice is expected (the message
    /// lists the choices).
    pub fn resolve<V: Clone + Into<ParamValue>>(
        info: &PluginInfo,
        given: &BTreeMap<String, V>,
    ) -> Result<Params, Vec<String>> {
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
            let given = given.get(spec.name).cloned().map(Into::into);
            let value = match (spec.kind, given) {
                (ParamKind::Number { default, min, max }, v) => {
                    let v = match v {
                        None => default,
                        Some(ParamValue::Number(v)) => v,
                        Some(ParamValue::Name(n)) => {
                            errors.push(format!(
                                "`{}.{}` is a number{}, got the name `{n}`",
                                info.name,
                                spec.name,
                                unit_suffix(spec.unit).replacen(' ', " in ", 1)
                            ));
                            continue;
                        }
                    };
                    check_number(info.name, spec, v, min, max, &mut errors);
                    ParamValue::Number(v)
                }
                (ParamKind::Choice { default, options }, v) => match v {
                    None => ParamValue::Name(default.to_string()),
                    Some(ParamValue::Name(n)) if options.iter().any(|c| c.name == n) => ParamValue::Name(n),
                    Some(other) => {
                        let got = match &other {
                            ParamValue::Number(v) => format!("the number {v}"),
                            ParamValue::Name(n) => format!("`{n}`"),
                        };
                        errors.push(format!(
                            "`{}.{}` is a choice: write one of {}; got {got}",
                            info.name,
                            spec.name,
                            options
                                .iter()
                                .map(|c| format!("`{}`", c.name))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ));
                        continue;
                    }
                },
            };
            values.insert(spec.name.to_string(), value);
        }
        if errors.is_empty() {
            Ok(Params { values })
        } else {
            Err(errors)
        }
    }

    /// Every parameter at its default ([`Params::resolve`] of nothing).
    pub fn defaults(info: &PluginInfo) -> Result<Params, Vec<String>> {
        Params::resolve::<f64>(info, &BTreeMap::new())
    }

    /// Value of a declared number parameter. Panics if `name` was not
    /// declared as a number: that is a plugin bug.
    pub fn get(&self, name: &str) -> f64 {
        match self.values.get(name) {
            Some(ParamValue::Number(v)) => *v,
            Some(ParamValue::Name(_)) => panic!("plugin asked for choice parameter `{name}` as a number"),
            None => panic!("plugin asked for undeclared parameter `{name}`"),
        }
    }

    /// The option chosen for a declared choice parameter (always one of its
    /// options). Panics if `name` was not declared as a choice: that is a
    /// plugin bug.
    pub fn choice(&self, name: &str) -> &str {
        match self.values.get(name) {
            Some(ParamValue::Name(n)) => n,
            Some(ParamValue::Number(_)) => panic!("plugin asked for number parameter `{name}` as a choice"),
            None => panic!("plugin asked for undeclared parameter `{name}`"),
        }
    }

    /// All values, by name.
    pub fn values(&self) -> &BTreeMap<String, ParamValue> {
        &self.values
    }
}

fn check_number(
    plugin: &str,
    spec: &ParamSpec,
    v: f64,
    min: Option<f64>,
    max: Option<f64>,
    errors: &mut Vec<String>,
) {
    let unit = unit_suffix(spec.unit);
    if !v.is_finite() {
        errors.push(format!("`{plugin}.{}` must be finite, got {v}", spec.name));
    }
    if let Some(min) = min {
        if v < min {
            errors.push(format!(
                "`{plugin}.{}` = {v} is below its minimum {min}{unit}",
                spec.name
            ));
        }
    }
    if let Some(max) = max {
        if v > max {
            errors.push(format!(
                "`{plugin}.{}` = {v} is above its maximum {max}{unit}",
                spec.name
            ));
        }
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
        let p = Params::defaults(&INFO).unwrap();
        assert_eq!(p.get("k"), 1.0);
    }

    const FORMS: &[Choice] = &[
        Choice {
            name: "a",
            description: "first",
        },
        Choice {
            name: "b",
            description: "second",
        },
    ];
    const WITH_CHOICE: &[ParamSpec] = &[
        ParamSpec::new("k", 1.0, DIMENSIONLESS, "a number").range(0.0, 2.0),
        ParamSpec::choice("form", "b", FORMS, "a choice"),
    ];
    const INFO2: PluginInfo = PluginInfo {
        name: "t",
        description: "test",
        params: WITH_CHOICE,
    };

    #[test]
    fn choices_take_names_and_refuse_numbers_listing_the_options() {
        let p = Params::defaults(&INFO2).unwrap();
        assert_eq!(p.choice("form"), "b");
        let mut given: BTreeMap<String, ParamValue> = BTreeMap::new();
        given.insert("form".into(), "a".into());
        assert_eq!(Params::resolve(&INFO2, &given).unwrap().choice("form"), "a");
        given.insert("form".into(), 2.0.into());
        given.insert("k".into(), "big".into());
        let errs = Params::resolve(&INFO2, &given).unwrap_err();
        assert_eq!(
            errs,
            [
                "`t.k` is a number, got the name `big`",
                "`t.form` is a choice: write one of `a`, `b`; got the number 2",
            ]
        );
        given.insert("form".into(), "c".into());
        given.insert("k".into(), 3.0.into());
        let errs = Params::resolve(&INFO2, &given).unwrap_err();
        // A dimensionless bound prints without a unit.
        assert_eq!(
            errs,
            [
                "`t.k` = 3 is above its maximum 2",
                "`t.form` is a choice: write one of `a`, `b`; got `c`",
            ]
        );
        assert_eq!(WITH_CHOICE[1].range_text(), "a | b");
        assert_eq!(WITH_CHOICE[0].range_text(), "[0, 2]");
        assert_eq!(unit_suffix(DIMENSIONLESS), "");
        assert_eq!(unit_suffix("µm"), " µm");
    }
}
