//! Setting one value of a scenario by its field path — the paths of the
//! validation messages (`cell_types.epithelial.adhesion`,
//! `monte_carlo.temperature`, `fate.params.p`, `energy[1].params.width`,
//! `fate_cycle.cycle`) — for campaigns that vary parameters (sweeps).
//! The readings that are choices take their names: `reference_area`
//! (`TracksDomain`, `Fixed`), `fate_cycle.clock` (`Acceptances`,
//! `Proposals`), `fate_cycle.draw` (`Sequential`, `Exclusive`), the
//! engine's `monte_carlo.tessellation` (`spade`, `kinetic`) and
//! `monte_carlo.pick` (`uniform`, `sweep`), the reading
//! `monte_carlo.collective_count` (`rounded`, `stochastic`), and
//! `reference_means` (`FromInitial`, or `FromState(<path>)` with the path
//! relative to the scenario's directory), and `relaxation` (`None`,
//! `Acceptances(<n>)`, `Proposals(<n>)`; only where the scenario starts from
//! a state file). `cell_types.*.<field>` sets the
//! field of every cell type that is not a phantom (one adhesion for the two
//! types of a sorting scenario).
//!
//! [`Scenario::set_path`] changes the parsed scenario only; whether the new
//! value is valid (a plugin parameter that exists, a temperature > 0) is
//! [`Scenario::resolve`]'s business, which reports it with the same path.

use crate::model::{Initial, MeansSpec, PluginRef, Relaxation, Scenario, Scheme, TypeAssignment};
use tessera_core::engine::{CollectiveCount, PickOrder, ReferenceArea};
use tessera_core::fate::{FateClock, FateDraw};
use tessera_core::geometry::TessellationKind;
use tessera_core::registry::ParamValue;

/// What kind of value a settable path takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathKind {
    /// A real number.
    Number,
    /// A whole number ≥ 0 (a seed, a count, a number of acceptances).
    Count,
    /// A plugin's registered name.
    Name,
    /// A plugin parameter: a number or, for a choice, a name.
    Param,
    /// One of a scenario field's named options (`reference_area: Fixed`).
    Choice,
}

/// Why a value cannot be set.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SetError {
    /// The path does not exist in this scenario; the message lists the valid ones.
    #[error("{0}")]
    NoSuchPath(String),
    /// The path exists but takes another kind of value.
    #[error("{0}")]
    BadValue(String),
}

fn number(v: &ParamValue, path: &str) -> Result<f64, SetError> {
    v.number().ok_or_else(|| {
        SetError::BadValue(format!(
            "`{path}` takes a number, got the name `{}`",
            v.name().unwrap_or("")
        ))
    })
}

fn count(v: &ParamValue, path: &str) -> Result<u64, SetError> {
    let x = number(v, path)?;
    if x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x <= 9.007_199_254_740_992e15 {
        Ok(x as u64)
    } else {
        Err(SetError::BadValue(format!(
            "`{path}` takes a whole number ≥ 0, got {x}"
        )))
    }
}

fn unknown(path: &str, what: &str, valid: &[&str]) -> SetError {
    let list: Vec<String> = valid.iter().map(|v| format!("`{v}`")).collect();
    SetError::NoSuchPath(format!("`{path}`: no {what} here; valid: {}", list.join(", ")))
}

/// The option of `valid` named by `v` (a scenario choice such as
/// `reference_area`); anything else is an error that lists the names.
fn choice<T: Copy>(v: &ParamValue, path: &str, valid: &[(&str, T)]) -> Result<T, SetError> {
    let names: Vec<String> = valid.iter().map(|(n, _)| format!("`{n}`")).collect();
    match v {
        ParamValue::Name(n) => valid
            .iter()
            .find(|(m, _)| m == n)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                SetError::BadValue(format!("`{path}`: no option `{n}`; valid: {}", names.join(", ")))
            }),
        ParamValue::Number(x) => Err(SetError::BadValue(format!(
            "`{path}` takes a name, got the number {x}; valid: {}",
            names.join(", ")
        ))),
    }
}

/// `reference_means` by name: `FromInitial` or `FromState(<path>)`.
fn means(v: &ParamValue, path: &str) -> Result<MeansSpec, SetError> {
    let bad = |got: String| {
        SetError::BadValue(format!(
            "`{path}` takes `FromInitial` or `FromState(<state file>)`, got {got}"
        ))
    };
    match v {
        ParamValue::Name(n) if n == "FromInitial" => Ok(MeansSpec::FromInitial),
        ParamValue::Name(n) => match n.strip_prefix("FromState(").and_then(|r| r.strip_suffix(')')) {
            Some(p) if !p.trim().is_empty() => Ok(MeansSpec::FromState {
                path: p.trim().trim_matches('"').to_string(),
            }),
            _ => Err(bad(format!("`{n}`"))),
        },
        ParamValue::Number(x) => Err(bad(format!("the number {x}"))),
    }
}

/// `relaxation` by name: `None`, `Acceptances(<n>)` or `Proposals(<n>)`.
fn relaxation(v: &ParamValue, path: &str) -> Result<Relaxation, SetError> {
    let bad = |got: String| {
        SetError::BadValue(format!(
            "`{path}` takes `None`, `Acceptances(<n>)` or `Proposals(<n>)` (n a whole number ≥ 1), got {got}"
        ))
    };
    match v {
        ParamValue::Name(n) => match Relaxation::from_label(n) {
            Some(Relaxation::Acceptances(0) | Relaxation::Proposals(0)) | None => Err(bad(format!("`{n}`"))),
            Some(r) => Ok(r),
        },
        ParamValue::Number(x) => Err(bad(format!("the number {x}"))),
    }
}

const SECTIONS: &[&str] = &[
    "seed",
    "cell_types.<name>.<field>",
    "cell_types.*.<field>",
    "initial.<field>",
    "monte_carlo.<field>",
    "fate_cycle.<field>",
    "reference_area",
    "reference_means",
    "reference_means.<field>",
    "relaxation",
    "stop.<field>",
    "output.<field>",
    "boundary.name",
    "boundary.params.<name>",
    "fate.name",
    "fate.params.<name>",
    "energy[i].params.<name>",
    "observers[i].params.<name>",
];

/// A plugin reference's `name` or `params.<p>`.
fn set_plugin(p: &mut PluginRef, path: &str, rest: &[&str], v: &ParamValue) -> Result<PathKind, SetError> {
    match rest {
        ["name"] => match v {
            ParamValue::Name(n) => {
                p.name = n.clone();
                // The old rule's parameters would not fit the new one.
                p.params = Default::default();
                Ok(PathKind::Name)
            }
            ParamValue::Number(x) => Err(SetError::BadValue(format!(
                "`{path}` takes a plugin name, got the number {x}"
            ))),
        },
        ["params", name] if p.path.is_none() => {
            p.params.0.insert((*name).to_string(), v.clone());
            Ok(PathKind::Param)
        }
        ["params", _] => Err(SetError::NoSuchPath(format!(
            "`{path}`: a plugin library model has no `params` (its `config` is the library's own)"
        ))),
        _ => Err(unknown(path, "such plugin field", &["name", "params.<name>"])),
    }
}

/// `name[i]` split into `name` and `i`.
fn indexed(seg: &str) -> Option<(&str, usize)> {
    let (name, rest) = seg.split_once('[')?;
    let i = rest.strip_suffix(']')?.parse().ok()?;
    Some((name, i))
}

impl Scenario {
    /// Give the field at `path` the value `v`, and say what kind of value it
    /// takes. A path that does not exist in this scenario (an unknown section,
    /// a cell type it does not define, `energy[5]` of three terms, a field of
    /// the other enum alternative) is an error that lists the valid ones; so is
    /// a value of the wrong kind (a name for a number, 2.5 for a count).
    pub fn set_path(&mut self, path: &str, v: &ParamValue) -> Result<PathKind, SetError> {
        let segs: Vec<&str> = path.split('.').collect();
        let num = |v: &ParamValue| number(v, path);
        let cnt = |v: &ParamValue| count(v, path);
        match segs.as_slice() {
            ["seed"] => {
                self.seed = cnt(v)?;
                Ok(PathKind::Count)
            }
            ["cell_types", "*", field] => {
                let mut set = 0;
                for name in self.cell_types.clone().keys() {
                    if !self.cell_types[name].phantom {
                        self.set_path(&format!("cell_types.{name}.{field}"), v)?;
                        set += 1;
                    }
                }
                if set == 0 {
                    return Err(SetError::NoSuchPath(format!("`{path}`: the scenario has only phantom cell types")));
                }
                Ok(PathKind::Number)
            }
            ["cell_types", name, field] => {
                let types: Vec<&str> = self.cell_types.keys().map(String::as_str).collect();
                let types = types.join("`, `");
                let t = self
                    .cell_types
                    .get_mut(*name)
                    .ok_or_else(|| SetError::NoSuchPath(format!("`{path}`: the scenario has no cell type `{name}`; it has `{types}`")))?;
                let slot = match *field {
                    "stiffness" => &mut t.stiffness,
                    "adhesion" => &mut t.adhesion,
                    "pressure" => &mut t.pressure,
                    _ => return Err(unknown(path, "such cell-type field", &["stiffness", "adhesion", "pressure"])),
                };
                *slot = num(v)?;
                Ok(PathKind::Number)
            }
            ["initial", field] => match (&mut self.initial, *field) {
                (Initial::Random { count, .. }, "count") => {
                    *count = cnt(v)?;
                    Ok(PathKind::Count)
                }
                (Initial::Random { .. }, _) => Err(unknown(path, "such field of `Random`", &["count"])),
                (Initial::FromState { .. }, _) => Err(SetError::NoSuchPath(format!(
                    "`{path}`: the scenario starts from a state file; only `initial.types.fraction` can vary"
                ))),
            },
            ["initial", "types", "fraction"] => match &mut self.initial {
                Initial::FromState {
                    types:
                        Some(TypeAssignment::Mixed { fraction, .. } | TypeAssignment::Segregated { fraction, .. }),
                    ..
                } => {
                    *fraction = num(v)?;
                    Ok(PathKind::Number)
                }
                _ => Err(SetError::NoSuchPath(format!("`{path}`: the scenario does not re-type its initial cells"))),
            },
            ["monte_carlo", "tessellation"] => {
                let all = TessellationKind::ALL.map(|k| (k.name(), k));
                self.monte_carlo.tessellation = choice(v, path, &all)?;
                Ok(PathKind::Choice)
            }
            ["monte_carlo", "pick"] => {
                let all = PickOrder::ALL.map(|k| (k.name(), k));
                self.monte_carlo.pick = choice(v, path, &all)?;
                Ok(PathKind::Choice)
            }
            ["monte_carlo", "collective_count"] => {
                let all = CollectiveCount::ALL.map(|k| (k.name(), k));
                self.monte_carlo.collective_count = choice(v, path, &all)?;
                Ok(PathKind::Choice)
            }
            ["monte_carlo", field] => {
                let mc = &mut self.monte_carlo;
                let slot = match *field {
                    "temperature" => &mut mc.temperature,
                    "mean_step" => &mut mc.mean_step,
                    "minutes_per_acceptance" => &mut mc.minutes_per_acceptance,
                    "fraction" => match &mut mc.scheme {
                        Scheme::Collective { fraction } => fraction,
                        Scheme::Single => return Err(SetError::NoSuchPath(format!("`{path}`: the scheme is `Single`, which has no fraction"))),
                    },
                    _ => {
                        return Err(unknown(
                            path,
                            "such Monte Carlo field",
                            &[
                                "temperature",
                                "mean_step",
                                "minutes_per_acceptance",
                                "fraction",
                                "tessellation",
                                "pick",
                                "collective_count",
                            ],
                        ))
                    }
                };
                *slot = num(v)?;
                Ok(PathKind::Number)
            }
            ["fate_cycle", "clock"] => {
                let all = FateClock::ALL.map(|c| (c.name(), c));
                self.fate_cycle.clock = choice(v, path, &all)?;
                Ok(PathKind::Choice)
            }
            ["fate_cycle", "draw"] => {
                let all = FateDraw::ALL.map(|d| (d.name(), d));
                self.fate_cycle.draw = choice(v, path, &all)?;
                Ok(PathKind::Choice)
            }
            ["reference_area"] => {
                let all = ReferenceArea::ALL.map(|r| (r.name(), r));
                self.reference_area = choice(v, path, &all)?;
                Ok(PathKind::Choice)
            }
            ["reference_means"] => {
                self.reference_means = means(v, path)?;
                Ok(PathKind::Choice)
            }
            ["relaxation"] => {
                if matches!(self.initial, Initial::Random { .. }) {
                    return Err(SetError::NoSuchPath(format!(
                        "`{path}`: the scenario starts from a random placement; a relaxation relaxes a start state (`initial: FromState`)"
                    )));
                }
                self.relaxation = relaxation(v, path)?;
                Ok(PathKind::Choice)
            }
            ["fate_cycle", field] => {
                let c = &mut self.fate_cycle;
                let whole = match *field {
                    "cycle" => Some(&mut c.cycle),
                    "transition" => Some(&mut c.transition),
                    "protect_cycles" => Some(&mut c.protect_cycles),
                    _ => None,
                };
                if let Some(slot) = whole {
                    *slot = cnt(v)?;
                    return Ok(PathKind::Count);
                }
                let slot = match *field {
                    "dying_pressure" => &mut c.dying_pressure,
                    "dividing_stiffness_factor" => &mut c.dividing_stiffness_factor,
                    "dividing_adhesion_factor" => &mut c.dividing_adhesion_factor,
                    "daughter_position" => &mut c.daughter_position,
                    "population_min" => &mut c.population_min,
                    "population_max" => &mut c.population_max,
                    _ => {
                        return Err(unknown(
                            path,
                            "such fate-cycle field",
                            &[
                                "cycle",
                                "clock",
                                "draw",
                                "transition",
                                "dying_pressure",
                                "dividing_stiffness_factor",
                                "dividing_adhesion_factor",
                                "protect_cycles",
                                "daughter_position",
                                "population_min",
                                "population_max",
                            ],
                        ))
                    }
                };
                *slot = num(v)?;
                Ok(PathKind::Number)
            }
            ["reference_means", field] => match &mut self.reference_means {
                MeansSpec::Values { area, perimeter, shape } => {
                    let slot = match *field {
                        "area" => area,
                        "perimeter" => perimeter,
                        "shape" => shape,
                        _ => return Err(unknown(path, "such field of `Values`", &["area", "perimeter", "shape"])),
                    };
                    *slot = num(v)?;
                    Ok(PathKind::Number)
                }
                MeansSpec::FromInitial => Err(SetError::NoSuchPath(format!(
                    "`{path}`: the scenario's reference means are `FromInitial`; write `Values(...)` in it to vary them"
                ))),
                MeansSpec::FromState { .. } => Err(SetError::NoSuchPath(format!(
                    "`{path}`: the scenario's reference means are `FromState(...)`; write `Values(...)` in it to vary them"
                ))),
            },
            ["stop", "max_iterations"] => {
                self.stop.max_iterations = cnt(v)?;
                Ok(PathKind::Count)
            }
            ["stop", "max_acceptances"] => {
                self.stop.max_acceptances = Some(cnt(v)?);
                Ok(PathKind::Count)
            }
            ["stop", "convergence", field] => {
                let c = self
                    .stop
                    .convergence
                    .as_mut()
                    .ok_or_else(|| SetError::NoSuchPath(format!("`{path}`: the scenario has no convergence test")))?;
                match *field {
                    "window" => {
                        c.window = cnt(v)?;
                        Ok(PathKind::Count)
                    }
                    "rel_change" => {
                        c.rel_change = num(v)?;
                        Ok(PathKind::Number)
                    }
                    _ => Err(unknown(path, "such convergence field", &["window", "rel_change"])),
                }
            }
            ["stop", _] | ["stop", _, _] => Err(unknown(
                path,
                "such stop field",
                &["max_iterations", "max_acceptances", "convergence.window", "convergence.rel_change"],
            )),
            ["output", "sample_every"] => {
                self.output.sample_every = cnt(v)?;
                Ok(PathKind::Count)
            }
            ["output", _] => Err(unknown(path, "such output field that can vary", &["sample_every"])),
            ["boundary", rest @ ..] => set_plugin(&mut self.boundary, path, rest, v),
            ["fate", rest @ ..] => set_plugin(&mut self.fate, path, rest, v),
            [first, rest @ ..] if indexed(first).is_some() => {
                let (list, i) = indexed(first).unwrap_or_default();
                let refs = match list {
                    "energy" => &mut self.energy,
                    "observers" => &mut self.observers,
                    _ => return Err(unknown(path, "such list of plugins", &["energy[i]", "observers[i]"])),
                };
                let n = refs.len();
                let p = refs
                    .get_mut(i)
                    .ok_or_else(|| SetError::NoSuchPath(format!("`{path}`: the scenario has {n} {list} entries (indices 0 to {})", n.max(1) - 1)))?;
                set_plugin(p, path, rest, v)
            }
            _ => Err(unknown(path, "such field that can vary", SECTIONS)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const MIN: &str = r#"Scenario(
        name: "t", seed: 3,
        boundary: (name: "box_walls", params: (width: 50, height: 40.0)),
        cell_types: { "a": (stiffness: 1.0, adhesion: 1.0, pressure: 1.0) },
        initial: Random(count: 10, cell_type: "a"),
        energy: [(name: "perimeter_elasticity")],
        monte_carlo: (temperature: 1.0),
        stop: (max_iterations: 10),
    )"#;

    fn scenario() -> Scenario {
        crate::parse_str(MIN, Path::new("t.ron")).unwrap()
    }

    #[test]
    fn sets_every_kind_of_field() {
        let mut s = scenario();
        let n = ParamValue::Number;
        assert_eq!(
            s.set_path("cell_types.a.adhesion", &n(0.25)),
            Ok(PathKind::Number)
        );
        assert_eq!(s.cell_types["a"].adhesion, 0.25);
        assert_eq!(
            s.set_path("monte_carlo.temperature", &n(2.0)),
            Ok(PathKind::Number)
        );
        assert_eq!(s.monte_carlo.temperature, 2.0);
        assert_eq!(s.set_path("fate_cycle.cycle", &n(50.0)), Ok(PathKind::Count));
        assert_eq!(s.fate_cycle.cycle, 50);
        assert_eq!(s.set_path("fate.name", &"area".into()), Ok(PathKind::Name));
        assert_eq!(s.set_path("fate.params.p", &n(0.1)), Ok(PathKind::Param));
        assert_eq!(s.fate.name, "area");
        assert_eq!(s.fate.params.number("p"), Some(0.1));
        assert_eq!(s.set_path("boundary.params.width", &n(60.0)), Ok(PathKind::Param));
        assert_eq!(s.boundary.params.number("width"), Some(60.0));
        assert_eq!(s.set_path("energy[0].params.x", &n(1.0)), Ok(PathKind::Param));
        assert_eq!(s.set_path("initial.count", &n(20.0)), Ok(PathKind::Count));
        assert_eq!(s.set_path("seed", &n(9.0)), Ok(PathKind::Count));
        assert_eq!(s.seed, 9);
    }

    #[test]
    fn bad_paths_and_values_say_what_is_valid() {
        let mut s = scenario();
        let n = ParamValue::Number;
        let e = s.set_path("cell_types.epithelial.adhesion", &n(1.0)).unwrap_err();
        assert!(
            e.to_string().contains("no cell type `epithelial`; it has `a`"),
            "{e}"
        );
        let e = s.set_path("cell_types.a.stifness", &n(1.0)).unwrap_err();
        assert!(
            e.to_string()
                .contains("valid: `stiffness`, `adhesion`, `pressure`"),
            "{e}"
        );
        let e = s.set_path("monte_carlo.temprature", &n(1.0)).unwrap_err();
        assert!(e.to_string().contains("`temperature`"), "{e}");
        let e = s.set_path("fate_cycle.cycle", &n(2.5)).unwrap_err();
        assert!(e.to_string().contains("whole number ≥ 0, got 2.5"), "{e}");
        let e = s.set_path("monte_carlo.temperature", &"hot".into()).unwrap_err();
        assert!(
            e.to_string().contains("takes a number, got the name `hot`"),
            "{e}"
        );
        let e = s.set_path("energy[3].params.x", &n(1.0)).unwrap_err();
        assert!(e.to_string().contains("has 1 energy entries"), "{e}");
        let e = s.set_path("colour", &n(1.0)).unwrap_err();
        assert!(
            e.to_string()
                .contains("valid: `seed`, `cell_types.<name>.<field>`"),
            "{e}"
        );
        assert_eq!(s, scenario(), "a refused value changes nothing");
    }

    #[test]
    fn sets_the_readings_by_name() {
        let mut s = scenario();
        let name = |n: &str| ParamValue::Name(n.to_string());
        assert_eq!(s.set_path("reference_area", &name("Fixed")), Ok(PathKind::Choice));
        assert_eq!(s.reference_area, ReferenceArea::Fixed);
        assert_eq!(
            s.set_path("fate_cycle.clock", &name("Proposals")),
            Ok(PathKind::Choice)
        );
        assert_eq!(s.fate_cycle.clock, FateClock::Proposals);
        assert_eq!(
            s.set_path("fate_cycle.draw", &name("Exclusive")),
            Ok(PathKind::Choice)
        );
        assert_eq!(s.fate_cycle.draw, FateDraw::Exclusive);
        assert_eq!(
            s.set_path("reference_means", &name("FromState(states/relaxed.state.json)")),
            Ok(PathKind::Choice)
        );
        assert_eq!(
            s.reference_means,
            MeansSpec::FromState {
                path: "states/relaxed.state.json".into()
            }
        );
        assert_eq!(
            s.set_path("reference_means", &name("FromInitial")),
            Ok(PathKind::Choice)
        );
        assert_eq!(s.reference_means, MeansSpec::FromInitial);
        assert_eq!(
            s.set_path("monte_carlo.tessellation", &name("kinetic")),
            Ok(PathKind::Choice)
        );
        assert_eq!(s.monte_carlo.tessellation, TessellationKind::Kinetic);
        assert_eq!(
            s.set_path("monte_carlo.pick", &name("sweep")),
            Ok(PathKind::Choice)
        );
        assert_eq!(s.monte_carlo.pick, PickOrder::Sweep);
        assert_eq!(
            s.set_path("monte_carlo.collective_count", &name("stochastic")),
            Ok(PathKind::Choice)
        );
        assert_eq!(s.monte_carlo.collective_count, CollectiveCount::Stochastic);
        let e = s
            .set_path("monte_carlo.collective_count", &name("binomial"))
            .unwrap_err();
        assert!(e.to_string().contains("`rounded`, `stochastic`"), "{e}");
        // And back: every option of each choice round-trips.
        assert_eq!(
            s.set_path("reference_area", &name("TracksDomain")),
            Ok(PathKind::Choice)
        );
        assert_eq!(s.reference_area, ReferenceArea::TracksDomain);
    }

    #[test]
    fn bad_reading_names_list_the_valid_ones() {
        let mut s = scenario();
        let name = |n: &str| ParamValue::Name(n.to_string());
        let e = s.set_path("reference_area", &name("Fxed")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "`reference_area`: no option `Fxed`; valid: `TracksDomain`, `Fixed`"
        );
        let e = s
            .set_path("fate_cycle.clock", &ParamValue::Number(1.0))
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("takes a name, got the number 1; valid: `Acceptances`, `Proposals`"),
            "{e}"
        );
        let e = s.set_path("fate_cycle.draw", &name("Both")).unwrap_err();
        assert!(e.to_string().contains("valid: `Sequential`, `Exclusive`"), "{e}");
        let e = s.set_path("reference_means", &name("FromState()")).unwrap_err();
        assert!(
            e.to_string()
                .contains("`FromInitial` or `FromState(<state file>)`"),
            "{e}"
        );
        let e = s.set_path("monte_carlo.tessellation", &name("cgal")).unwrap_err();
        assert!(e.to_string().contains("valid: `spade`, `kinetic`"), "{e}");
        let e = s
            .set_path("monte_carlo.pick", &ParamValue::Number(2.0))
            .unwrap_err();
        assert!(e.to_string().contains("valid: `uniform`, `sweep`"), "{e}");
        let e = s
            .set_path("monte_carlo.tesselation", &name("kinetic"))
            .unwrap_err();
        assert!(e.to_string().contains("`tessellation`, `pick`"), "{e}");
        let e = s.set_path("fate_cycle.clok", &name("Proposals")).unwrap_err();
        assert!(e.to_string().contains("`clock`, `draw`"), "{e}");
        assert_eq!(s, scenario(), "a refused value changes nothing");
    }

    #[test]
    fn a_star_sets_every_type_but_phantoms() {
        let text = MIN.replace(
            r#"{ "a": (stiffness: 1.0, adhesion: 1.0, pressure: 1.0) }"#,
            r#"{ "a": (stiffness: 1.0, adhesion: 1.0, pressure: 1.0), "b": (stiffness: 0.5, adhesion: 1.0, pressure: 1.0), "p": (stiffness: 0.0, adhesion: 0.0, pressure: -1.0, phantom: true) }"#,
        );
        let mut s = crate::parse_str(&text, Path::new("t.ron")).unwrap();
        assert_eq!(
            s.set_path("cell_types.*.adhesion", &ParamValue::Number(30.0)),
            Ok(PathKind::Number)
        );
        assert_eq!(
            (
                s.cell_types["a"].adhesion,
                s.cell_types["b"].adhesion,
                s.cell_types["p"].adhesion
            ),
            (30.0, 30.0, 0.0)
        );
        assert_eq!(s.cell_types["b"].stiffness, 0.5, "other fields stay");
        let e = s
            .set_path("cell_types.*.adhesoin", &ParamValue::Number(1.0))
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("valid: `stiffness`, `adhesion`, `pressure`"),
            "{e}"
        );
    }
}
