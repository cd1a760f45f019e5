//! Edits of a whole reproduction: one `path = value` applied to every
//! scenario of the set that has the path, so that one parameter set and one
//! reading hold in every experiment (issue 22's search; `tessera reproduce
//! --set`, a campaign sweep's points).
//!
//! A path is a scenario field path ([`Scenario::set_path`]), applied where it
//! exists: `monte_carlo.temperature` everywhere, `cell_types.*.adhesion` to
//! every non-phantom type, `cell_types.phantom.pressure` to the channel's
//! phantoms only, `fate.params.p` to every rule that has a parameter `p` (not
//! `none`). `fate[<rule>].…` restricts a path to the scenarios of one rule:
//! `fate[perimeter].params.p0`, `fate[shape].params.death_form`. A path that
//! no scenario of the set has, or a value a scenario refuses, is an error
//! that says what is valid.
//!
//! A leaf of the crate: it imports none of its modules (the reproduction and
//! the rheology campaigns both use it).

use serde::Serialize;
use tessera_core::registry::{ParamValue, Registry};
use tessera_scenario::{Scenario, SetError};

/// One `path = value`; the value is a number or a name, as written.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Edit {
    /// The field path (see the module's documentation).
    pub path: String,
    /// The value: a number (`30`, `1e3`) or a name (`Fixed`, `logistic`).
    pub value: String,
}

impl Edit {
    /// `path=value`.
    pub fn parse(text: &str) -> Result<Edit, String> {
        match text.split_once('=') {
            Some((p, v)) if !p.trim().is_empty() && !v.trim().is_empty() => Ok(Edit {
                path: p.trim().to_string(),
                value: v.trim().to_string(),
            }),
            _ => Err(format!(
                "--set `{text}`: write PATH=VALUE, e.g. `monte_carlo.temperature=30` or `reference_area=Fixed`"
            )),
        }
    }

    /// The value as a scenario takes it: a number if it reads as one, else a name.
    pub fn param(&self) -> ParamValue {
        match self.value.parse::<f64>() {
            Ok(x) => ParamValue::Number(x),
            Err(_) => ParamValue::Name(self.value.clone()),
        }
    }

    /// `path=value`, the form `--set` takes.
    pub fn arg(&self) -> String {
        format!("{}={}", self.path, self.value)
    }
}

/// Whether `edit` applies to `sc` — `Ok(Some(path))` with the plain scenario
/// path to set, `Ok(None)` if the scenario does not have it — or the error
/// of a value the scenario refuses.
fn target(sc: &Scenario, edit: &Edit, registry: &Registry) -> Result<Option<String>, String> {
    let mut path = edit.path.clone();
    if let Some(rest) = edit.path.strip_prefix("fate[") {
        let Some((rule, tail)) = rest.split_once(']') else {
            return Err(format!("`{}`: write `fate[<rule>].params.<name>`", edit.path));
        };
        if let Err(tessera_core::registry::RegistryError::Unknown { valid, .. }) = registry.fate(rule) {
            return Err(format!(
                "`{}`: no rule `{rule}`; valid: `{}`",
                edit.path,
                valid.join("`, `")
            ));
        }
        if sc.fate.name != rule {
            return Ok(None);
        }
        path = format!("fate{tail}");
    }
    if let Some(name) = path.strip_prefix("fate.params.") {
        let declared = registry
            .fate(&sc.fate.name)
            .is_ok_and(|e| e.info.params.iter().any(|p| p.name == name));
        if !declared || sc.fate.path.is_some() {
            return Ok(None);
        }
    }
    match sc.clone().set_path(&path, &edit.param()) {
        Ok(_) => Ok(Some(path)),
        Err(SetError::NoSuchPath(_)) => Ok(None),
        Err(SetError::BadValue(m)) => Err(m),
    }
}

/// Apply every edit to `sc` where it applies; the values a scenario refuses.
pub fn apply(sc: &mut Scenario, edits: &[Edit], registry: &Registry) -> Result<(), Vec<String>> {
    let mut errors = Vec::new();
    for e in edits {
        match target(sc, e, registry) {
            Ok(Some(path)) => {
                if let Err(err) = sc.set_path(&path, &e.param()) {
                    errors.push(err.to_string());
                }
            }
            Ok(None) => {}
            Err(m) => errors.push(m),
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

/// The problem of edit `i` if an earlier edit sets the same path.
fn set_twice(edits: &[Edit], i: usize) -> Option<String> {
    let e = &edits[i];
    edits[..i]
        .iter()
        .any(|o| o.path == e.path)
        .then(|| format!("--set `{}`: the path is set twice", e.path))
}

/// What `sc` says is wrong with the edit's path or value (the valid paths),
/// if setting it fails.
fn path_error(sc: &Scenario, e: &Edit) -> Option<String> {
    Scenario::clone(sc)
        .set_path(&e.path, &e.param())
        .err()
        .map(|err| err.to_string())
}

/// The problems of `edits` over a whole set of scenarios: a path used twice,
/// a path that none of them has (with what the first scenario says is valid
/// there), a value one of them refuses.
pub fn check(scenarios: &[&Scenario], edits: &[Edit], registry: &Registry) -> Vec<String> {
    let mut problems = Vec::new();
    for (i, e) in edits.iter().enumerate() {
        if let Some(m) = set_twice(edits, i) {
            problems.push(m);
            continue;
        }
        let mut applied = false;
        let mut refused = None;
        for sc in scenarios {
            match target(sc, e, registry) {
                Ok(Some(_)) => applied = true,
                Ok(None) => {}
                Err(m) => {
                    refused.get_or_insert(format!("--set `{}` ({}): {m}", e.arg(), sc.name));
                }
            }
        }
        if let Some(m) = refused {
            problems.push(m);
        } else if !applied {
            let why = scenarios
                .first()
                .and_then(|sc| path_error(sc, e))
                .unwrap_or_else(|| format!("`{}`: no rule of the set has this parameter", e.path));
            problems.push(format!(
                "--set `{}` applies to no scenario of the set: {why}",
                e.arg()
            ));
        }
    }
    problems
}

/// What [`check_one`] found: the problems, and the edits left out because
/// they are scoped to other scenarios.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OneCheck {
    /// Errors: a malformed or unknown path, a refused value, a path set twice.
    pub problems: Vec<String>,
    /// Edits that name another kind of scenario and so do not apply here:
    /// `fate[<rule>].…` of another rule, `fate.params.<name>` that this
    /// scenario's rule lacks but another built-in rule has, and
    /// `cell_types.phantom.…` without phantoms. [`apply`] leaves them out.
    pub skipped: Vec<String>,
}

/// `edits` checked against one scenario (`tessera run --set`). A candidate
/// parameter set is one list of edits for every experiment, so an edit
/// scoped to another kind of scenario is skipped, not refused; anything
/// else that does not apply is a problem that says what is valid there.
pub fn check_one(sc: &Scenario, edits: &[Edit], registry: &Registry) -> OneCheck {
    let mut out = OneCheck::default();
    for (i, e) in edits.iter().enumerate() {
        if let Some(m) = set_twice(edits, i) {
            out.problems.push(m);
            continue;
        }
        match target(sc, e, registry) {
            Ok(Some(_)) => {}
            Err(m) => out.problems.push(format!("--set `{}`: {m}", e.arg())),
            Ok(None) => {
                let rule = &sc.fate.name;
                let scoped = if let Some((other, _)) =
                    e.path.strip_prefix("fate[").and_then(|r| r.split_once(']'))
                {
                    Some(format!(
                        "it is for the `{other}` rule; this scenario's rule is `{rule}`"
                    ))
                } else if let Some(name) = e.path.strip_prefix("fate.params.") {
                    let someone_has = registry.all().iter().any(|(kind, info)| {
                        *kind == tessera_core::registry::PluginKind::Fate
                            && info.params.iter().any(|p| p.name == name)
                    });
                    someone_has.then(|| format!("this scenario's rule `{rule}` has no parameter `{name}`"))
                } else if e.path.starts_with("cell_types.phantom.") && !sc.cell_types.contains_key("phantom")
                {
                    Some("this scenario has no phantom cells".to_string())
                } else {
                    None
                };
                match scoped {
                    Some(why) => out.skipped.push(format!("--set `{}` skipped: {why}", e.arg())),
                    None => {
                        let why = path_error(sc, e)
                            .unwrap_or_else(|| format!("`{}`: no rule has this parameter", e.path));
                        out.problems.push(format!(
                            "--set `{}` does not apply to this scenario: {why}",
                            e.arg()
                        ));
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn shipped(name: &str) -> Scenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.ron"));
        tessera_scenario::parse_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
    }

    fn edit(s: &str) -> Edit {
        Edit::parse(s).unwrap()
    }

    #[test]
    fn edits_apply_where_the_path_exists() {
        let reg = tessera_plugins::builtin_registry();
        let edits: Vec<Edit> = [
            "cell_types.*.adhesion=30",
            "cell_types.phantom.pressure=-50",
            "fate.params.p=0.02",
            "fate[perimeter].params.p0=mean_circle",
            "fate_cycle.cycle=1000",
            "reference_area=Fixed",
        ]
        .iter()
        .map(|s| edit(s))
        .collect();
        let mut channel = shipped("channel_perimeter");
        apply(&mut channel, &edits, &reg).unwrap();
        assert_eq!(channel.cell_types["epithelial"].adhesion, 30.0);
        assert_eq!(
            channel.cell_types["phantom"].adhesion, 0.0,
            "phantoms keep theirs"
        );
        assert_eq!(channel.cell_types["phantom"].pressure, -50.0);
        assert_eq!(channel.fate.params.number("p"), Some(0.02));
        assert_eq!(
            channel.fate.params.0.get("p0"),
            Some(&ParamValue::Name("mean_circle".into()))
        );
        assert_eq!(channel.fate_cycle.cycle, 1000);
        let mut none = shipped("homeostasis_none");
        apply(&mut none, &edits, &reg).unwrap();
        assert!(
            none.fate.params.is_empty(),
            "`none` has no p: {:?}",
            none.fate.params
        );
        assert_eq!(none.cell_types["epithelial"].adhesion, 30.0);
        let mut area = shipped("compression_area");
        apply(&mut area, &edits, &reg).unwrap();
        assert!(
            !area.fate.params.0.contains_key("p0"),
            "p0 only for the perimeter rule"
        );
        assert_eq!(area.fate.params.number("p"), Some(0.02));
        assert!(check(&[&channel, &none, &area], &edits, &reg).is_empty());
    }

    #[test]
    fn a_relaxation_reaches_every_shipped_scenario_that_starts_from_a_state() {
        let reg = tessera_plugins::builtin_registry();
        let edits = [edit("relaxation=Acceptances(10000)")];
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let (mut from_state, mut random) = (0, 0);
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "ron") {
                continue;
            }
            let mut sc = shipped(&path.file_stem().unwrap().to_string_lossy());
            apply(&mut sc, &edits, &reg).unwrap();
            let want = match sc.initial {
                tessera_scenario::Initial::FromState { .. } => {
                    from_state += 1;
                    tessera_scenario::Relaxation::Acceptances(10_000)
                }
                tessera_scenario::Initial::Random { .. } => {
                    random += 1;
                    tessera_scenario::Relaxation::None
                }
            };
            assert_eq!(sc.relaxation, want, "{}", path.display());
        }
        // Every compression, homeostasis, channel and sorting scenario; the
        // initial optimisation (and the large tissue) start at random.
        assert!(from_state >= 40 && random >= 1, "{from_state} {random}");
    }

    #[test]
    fn bad_edits_say_what_is_valid() {
        let reg = tessera_plugins::builtin_registry();
        let set = [shipped("homeostasis_none"), shipped("homeostasis_area")];
        let refs: Vec<&Scenario> = set.iter().collect();
        let problems = check(
            &refs,
            &[
                edit("monte_carlo.temprature=30"),
                edit("fate[perimetr].params.p0=mean_circle"),
                edit("reference_area=Fxed"),
                edit("fate.params.q=1"),
                edit("fate_cycle.cycle=10"),
                edit("fate_cycle.cycle=20"),
            ],
            &reg,
        );
        assert_eq!(problems.len(), 5, "{problems:#?}");
        assert!(problems[0].contains("applies to no scenario") && problems[0].contains("`temperature`"));
        assert!(
            problems[1].contains("no rule `perimetr`; valid: `none`, `random`, `area`, `perimeter`, `shape`")
        );
        assert!(problems[2].contains("valid: `TracksDomain`, `Fixed`"));
        assert!(problems[3].contains("`fate.params.q=1` applies to no scenario"));
        assert!(problems[4].contains("set twice"));
        assert!(Edit::parse("nothing").is_err());
        assert_eq!(edit(" a.b = 3 ").arg(), "a.b=3");
        assert_eq!(edit("a=3").param(), ParamValue::Number(3.0));
        assert_eq!(edit("a=Fixed").param(), ParamValue::Name("Fixed".into()));
    }

    #[test]
    fn one_scenarios_bad_edits_are_all_reported_and_other_scenarios_edits_skipped() {
        let reg = tessera_plugins::builtin_registry();
        let area = shipped("homeostasis_area");
        let c = check_one(
            &area,
            &[
                edit("monte_carlo.temprature=30"),
                edit("fate[perimeter].params.p0=mean_circle"),
                edit("fate[perimetr].params.p0=mean_circle"),
                edit("fate.params.q=1"),
                edit("reference_area=Fxed"),
                edit("fate.params.p=0.02"),
                edit("fate.params.p=0.03"),
                edit("cell_types.phantom.pressure=-5"),
                edit("cell_types.stiff.pressure=-5"),
            ],
            &reg,
        );
        assert_eq!(c.problems.len(), 6, "{c:#?}");
        assert!(c.problems[0].contains("does not apply") && c.problems[0].contains("`temperature`"));
        assert!(c.problems[1].contains("no rule `perimetr`; valid:"));
        assert!(
            c.problems[2].contains("`fate.params.q=1` does not apply"),
            "{}",
            c.problems[2]
        );
        assert!(c.problems[3].contains("valid: `TracksDomain`, `Fixed`"));
        assert!(c.problems[4].contains("set twice"));
        assert!(
            c.problems[5].contains("no cell type `stiff`"),
            "{}",
            c.problems[5]
        );
        assert_eq!(c.skipped.len(), 2, "{c:#?}");
        assert!(c.skipped[0].contains("for the `perimeter` rule; this scenario's rule is `area`"));
        assert!(c.skipped[1].contains("no phantom cells"));
        // `p` belongs to the rules with death and division, not to `none`.
        let none = shipped("homeostasis_none");
        let c = check_one(&none, &[edit("fate.params.p=0.02")], &reg);
        assert!(
            c.problems.is_empty() && c.skipped[0].contains("rule `none` has no parameter `p`"),
            "{c:#?}"
        );
        let good = [edit("fate.params.p=0.02"), edit("cell_types.*.adhesion=20")];
        assert_eq!(check_one(&area, &good, &reg), OneCheck::default());
        let mut edited = area.clone();
        apply(&mut edited, &good, &reg).unwrap();
        assert_eq!(edited.fate.params.number("p"), Some(0.02));
        assert_eq!(edited.cell_types["epithelial"].adhesion, 20.0);
    }
}
