//! Reading a model's `config`: parse the RON text a scenario gives into the
//! model's own serde struct, fill in every default, and report **every**
//! problem at once, each with the field it is about — a value of the wrong
//! type (`6.5` for a whole number), an unknown field, a value out of range.
//!
//! ```
//! use serde::{Deserialize, Serialize};
//! use tessera_abi::config::{self, Config, Problems};
//!
//! #[derive(Serialize, Deserialize, Debug)]
//! struct Settings {
//!     max_neighbours: u32,
//!     death_rate: f64,
//! }
//! impl Default for Settings {
//!     fn default() -> Self {
//!         Settings { max_neighbours: 6, death_rate: 0.1 }
//!     }
//! }
//! impl Config for Settings {
//!     fn check(&self, p: &mut Problems) {
//!         p.probability("death_rate", self.death_rate);
//!     }
//! }
//!
//! let s: Settings = config::parse("(death_rate: 0.5)").unwrap();
//! assert_eq!((s.max_neighbours, s.death_rate), (6, 0.5));
//! let e = config::parse::<Settings>("(max_neighbours: 6.5, death_rate: 2, colour: 1)").unwrap_err();
//! assert_eq!(e.problems.len(), 3);
//! assert_eq!(e.problems[0].0, "max_neighbours");
//! assert!(e.to_string().contains("expected a whole number"));
//! ```
//!
//! The struct needs neither `#[serde(default)]` nor `deny_unknown_fields`:
//! missing fields take the value of `Default::default()`, unknown ones are
//! reported. A setting that picks one of several behaviours is best a serde
//! enum: RON writes a unit variant by name (`form: Logistic`), and a wrong
//! name is reported with the names that are allowed.

mod scan;

use crate::describe::{ConfigCheck, ConfigProblem, ParamDescription};
use scan::Field;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::fmt;

/// A model's configuration: a serde struct with defaults.
pub trait Config: Serialize + DeserializeOwned + Default + 'static {
    /// Every problem with the values beyond their types (ranges, relations
    /// between fields), pushed with the field it is about. Default: none.
    fn check(&self, _problems: &mut Problems) {}
    /// `(field, unit, meaning)` of the fields, for `tessera plugins --library`
    /// (a field not listed is shown without unit and meaning). Default: none.
    fn docs() -> &'static [(&'static str, &'static str, &'static str)] {
        &[]
    }
}

impl Config for () {}

/// The problems [`Config::check`] finds: `(field, message)` pairs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Problems(pub Vec<(String, String)>);

fn unit_text(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" ({unit})")
    }
}

impl Problems {
    /// Record a problem with `field`.
    pub fn push(&mut self, field: &str, message: impl Into<String>) {
        self.0.push((field.to_string(), message.into()));
    }
    /// `value` must be finite and > 0.
    pub fn positive(&mut self, field: &str, value: f64, unit: &str) {
        if !(value > 0.0 && value.is_finite()) {
            self.push(
                field,
                format!("must be > 0 and finite{}, got {value}", unit_text(unit)),
            );
        }
    }
    /// `value` must be finite and ≥ 0.
    pub fn non_negative(&mut self, field: &str, value: f64, unit: &str) {
        if !(value >= 0.0 && value.is_finite()) {
            self.push(
                field,
                format!("must be ≥ 0 and finite{}, got {value}", unit_text(unit)),
            );
        }
    }
    /// `value` must lie in `[0, 1]`.
    pub fn probability(&mut self, field: &str, value: f64) {
        if !(0.0..=1.0).contains(&value) {
            self.push(field, format!("must be in [0, 1], got {value}"));
        }
    }
    /// `value` must lie in `[lo, hi]`.
    pub fn in_range(&mut self, field: &str, value: f64, lo: f64, hi: f64, unit: &str) {
        if !(lo..=hi).contains(&value) {
            self.push(
                field,
                format!("must be in [{lo}, {hi}]{}, got {value}", unit_text(unit)),
            );
        }
    }
    /// Whether nothing was found.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// Every problem of a config, `(field, message)`; `field` is empty for the
/// config as a whole.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// The problems, in the order of the fields as written, then those of [`Config::check`].
    pub problems: Vec<(String, String)>,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (field, message)) in self.problems.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            if field.is_empty() {
                f.write_str(message)?;
            } else {
                write!(f, "`{field}` {message}")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for ConfigError {}

impl From<ConfigError> for String {
    fn from(e: ConfigError) -> String {
        e.to_string()
    }
}

fn whole(message: String) -> ConfigError {
    ConfigError {
        problems: vec![(String::new(), message)],
    }
}

fn ron_message(e: &ron::error::SpannedError) -> String {
    format!("{} (config {}:{})", e.code, e.span.start.line, e.span.start.col)
}

/// The defaults of `C` as `(field, RON text)` in declaration order, or
/// `None` if `C` does not serialize as a struct.
fn default_fields<C: Config>() -> Option<Vec<Field>> {
    let text = ron::to_string(&C::default()).ok()?;
    scan::struct_fields(&text)
}

/// What kind of value a default is, in words.
fn kind_of(default: &str) -> &'static str {
    let d = default.trim();
    if d == "true" || d == "false" {
        "true or false"
    } else if d.starts_with('"') {
        "a string in double quotes"
    } else if d.parse::<i128>().is_ok() {
        "a whole number"
    } else if d.parse::<f64>().is_ok() || matches!(d, "inf" | "-inf" | "NaN") {
        "a number"
    } else if d.starts_with('[') {
        "a list `[…]`"
    } else if d.starts_with('{') {
        "a map `{…}`"
    } else if d.starts_with('(') {
        "a struct `(…)`"
    } else if d.starts_with("Some(") || d == "None" {
        "`None` or `Some(…)`"
    } else {
        "one of the names of the choice"
    }
}

/// What is wrong with `value` for a field whose default is `default`.
fn describe_value_error(code: &ron::Error, value: &str, default: &str) -> String {
    use ron::Error as E;
    let informative = matches!(
        code,
        E::Message(_)
            | E::InvalidValueForType { .. }
            | E::NoSuchEnumVariant { .. }
            | E::ExpectedDifferentLength { .. }
            | E::IntegerOutOfBounds
            | E::NoSuchStructField { .. }
            | E::MissingStructField { .. }
            | E::DuplicateStructField { .. }
    );
    let kind = kind_of(default);
    if informative {
        format!("is `{value}`: {code} (expected {kind}, like the default `{default}`)")
    } else {
        format!("is `{value}`: expected {kind}, like the default `{default}`")
    }
}

/// Parse and check `text` (RON, `()` or empty for all defaults) into `C`:
/// every field of the wrong type, every unknown or repeated field and every
/// problem of [`Config::check`], all at once.
pub fn parse<C: Config>(text: &str) -> Result<C, ConfigError> {
    let Some(defaults) = default_fields::<C>() else {
        // Not a struct (e.g. `()`): RON reads it, or says why not.
        let text = if text.trim().is_empty() { "()" } else { text };
        return ron::from_str::<C>(text).map_err(|e| whole(ron_message(&e)));
    };
    let Some(given) = scan::struct_fields(text) else {
        return Err(match ron::from_str::<C>(text) {
            Err(e) => whole(format!(
                "must be a struct `(field: value, …)`: {}",
                ron_message(&e)
            )),
            Ok(_) => whole("must be a struct `(field: value, …)`".to_string()),
        });
    };
    let names: Vec<&str> = defaults.iter().map(|f| f.key.as_str()).collect();
    let mut problems = Vec::new();
    let mut merged = defaults.clone();
    for (i, g) in given.iter().enumerate() {
        if given[..i].iter().any(|e| e.key == g.key) {
            problems.push((g.key.clone(), "is given twice".to_string()));
            continue;
        }
        let Some(k) = names.iter().position(|n| *n == g.key) else {
            let message = if names.is_empty() {
                "is not a setting: this model has none (write `()` or leave `config` out)".to_string()
            } else {
                format!(
                    "is not a field of this config; the fields are: {}",
                    names.join(", ")
                )
            };
            problems.push((g.key.clone(), message));
            continue;
        };
        // This field alone on top of the defaults.
        let mut one = defaults.clone();
        one[k].value = g.value.clone();
        if let Err(e) = ron::from_str::<C>(&scan::join(&one)) {
            problems.push((
                g.key.clone(),
                describe_value_error(&e.code, &g.value, &defaults[k].value),
            ));
            continue;
        }
        merged[k].value = g.value.clone();
    }
    // The fields of the right types (the others at their defaults) go
    // through the model's own checks too, so that every problem is reported.
    let c = match ron::from_str::<C>(&scan::join(&merged)) {
        Ok(c) => c,
        Err(e) => {
            problems.push((String::new(), ron_message(&e)));
            return Err(ConfigError { problems });
        }
    };
    let mut p = Problems::default();
    c.check(&mut p);
    problems.extend(p.0);
    if problems.is_empty() {
        Ok(c)
    } else {
        Err(ConfigError { problems })
    }
}

/// The config with every field written out, as RON (`(a: 1.0, b: 2)`); what
/// Tessera records in the resolved scenario and `summary.json`.
pub fn resolved<C: Config>(c: &C) -> String {
    let text = ron::to_string(c).unwrap_or_default();
    match scan::struct_fields(&text) {
        Some(fields) => scan::join(&fields),
        None => text,
    }
}

/// Every field of `C` with its default, unit and meaning ([`Config::docs`]).
pub fn params<C: Config>() -> Vec<ParamDescription> {
    let docs = C::docs();
    default_fields::<C>()
        .unwrap_or_default()
        .into_iter()
        .map(|f| {
            let (unit, doc) = docs
                .iter()
                .find(|d| d.0 == f.key)
                .map_or(("", ""), |d| (d.1, d.2));
            ParamDescription {
                name: f.key.into(),
                default: f.value.into(),
                unit: unit.into(),
                doc: doc.into(),
            }
        })
        .collect()
}

/// [`parse`] as the interface's [`ConfigCheck`]: the resolved config or every problem.
pub fn check<C: Config>(text: &str) -> ConfigCheck {
    match parse::<C>(text) {
        Ok(c) => ConfigCheck {
            resolved: resolved(&c).into(),
            problems: Default::default(),
        },
        Err(e) => ConfigCheck {
            resolved: Default::default(),
            problems: e
                .problems
                .into_iter()
                .map(|(field, message)| ConfigProblem {
                    field: field.into(),
                    message: message.into(),
                })
                .collect(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Serialize, Deserialize, Debug, PartialEq)]
    enum Form {
        Exponential,
        Logistic,
    }

    #[derive(Serialize, Deserialize, Debug, PartialEq)]
    struct C {
        count: u32,
        rate: f64,
        form: Form,
        on: bool,
    }
    impl Default for C {
        fn default() -> Self {
            C {
                count: 6,
                rate: 0.5,
                form: Form::Logistic,
                on: true,
            }
        }
    }
    impl Config for C {
        fn check(&self, p: &mut Problems) {
            p.probability("rate", self.rate);
        }
        fn docs() -> &'static [(&'static str, &'static str, &'static str)] {
            &[("rate", "1/cycle", "a rate")]
        }
    }

    #[test]
    fn defaults_fill_in_and_resolve() {
        assert_eq!(parse::<C>("()").unwrap(), C::default());
        assert_eq!(parse::<C>("").unwrap(), C::default());
        let c = parse::<C>("C(count: 3, form: Exponential)").unwrap();
        assert_eq!((c.count, &c.form), (3, &Form::Exponential));
        assert_eq!(resolved(&c), "(count: 3, rate: 0.5, form: Exponential, on: true)");
        // Whole numbers are numbers too.
        assert_eq!(parse::<C>("(rate: 1)").unwrap().rate, 1.0);
        assert_eq!(parse::<C>(&resolved(&c)).unwrap(), c);
        let p = params::<C>();
        assert_eq!(p.len(), 4);
        assert_eq!((p[1].name.as_str(), p[1].default.as_str()), ("rate", "0.5"));
        assert_eq!(p[1].unit.as_str(), "1/cycle");
    }

    #[test]
    fn every_problem_is_reported_with_its_field() {
        let e = parse::<C>("(count: 6.5, form: Cubic, on: 1, colour: 2, count: 1)").unwrap_err();
        let fields: Vec<&str> = e.problems.iter().map(|p| p.0.as_str()).collect();
        assert_eq!(fields, ["count", "form", "on", "colour", "count"], "{e}");
        let text = e.to_string();
        assert!(
            text.contains("`count` is `6.5`: expected a whole number, like the default `6`"),
            "{text}"
        );
        assert!(!text.contains("Expected comma"), "{text}");
        assert!(
            text.contains("Exponential") && text.contains("Logistic"),
            "{text}"
        );
        assert!(text.contains("`on` is `1`: expected true or false"), "{text}");
        assert!(
            text.contains("`colour` is not a field of this config; the fields are: count, rate, form, on"),
            "{text}"
        );
        assert!(text.contains("`count` is given twice"), "{text}");
        // Range checks come after the types are right.
        let e = parse::<C>("(rate: 2)").unwrap_err();
        assert_eq!(
            e.problems,
            vec![("rate".into(), "must be in [0, 1], got 2".into())]
        );
        // Not a struct at all.
        let e = parse::<C>("[1, 2]").unwrap_err();
        assert!(e.to_string().contains("must be a struct"), "{e}");
    }

    #[test]
    fn unit_configs() {
        assert!(parse::<()>("()").is_ok());
        assert!(parse::<()>("").is_ok());
        assert!(parse::<()>("(x: 1)").is_err());
    }
}
