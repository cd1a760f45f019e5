//! Snapshot-tested reference scenarios (book, "Snapshot tests").
//!
//! Every file `scenarios/*.ron` has a *twin*: the same scenario, reduced and
//! run in-process, whose summary is an insta snapshot
//! `tests/snapshots/snapshots__<scenario>.snap`. The test enumerates the
//! directory, so a new scenario is picked up without editing this file; it
//! fails until its snapshot is reviewed and committed, and a snapshot whose
//! scenario is gone fails too.
//!
//! # How a twin is derived
//!
//! The twin is the real scenario file, parsed and edited before resolution
//! (`tessera_scenario::load_str_edited`), so it cannot drift from the
//! scenario: same plugins, same parameters, same seed, except
//!
//! - **space**: the domain side is divided by [`LENGTH_DIVISOR`] (3: a
//!   100 × 100 µm box instead of 300 × 300, about 100 cells instead of 900)
//!   at the same density: `Random(count)` is divided by 3², and a
//!   `FromState` start is the part of the shipped state file that lies in
//!   the smaller box (`[0, w/3] × [0, h/3]`), written to a temporary file —
//!   relaxed cells at the shipped density, generated deterministically from
//!   the checked-in state, so no small state needs to be checked in;
//! - **time**: every duration is divided by [`TIME_DIVISOR`] (10):
//!   `max_iterations`, `max_acceptances`, the fate `cycle` (so a twin
//!   holds as many death-and-division cycles as its scenario),
//!   `sample_every`, and the duration parameters in [`DURATIONS`] (the
//!   compressing wall's start, the MSD window, the clock rule's ages); a
//!   cycle shorter than [`TIME_DIVISOR`] acceptances (the shipped schedule
//!   tests at every acceptance) cannot be divided, so the per-cycle
//!   probabilities in [`PER_CYCLE`] are multiplied instead by
//!   `TIME_DIVISOR × twin cycle / cycle` (10 for a cycle of 1): a twin's cell
//!   then meets as many death and division tests' worth of probability as a
//!   scenario's cell, as it does when the cycle divides (factor 1);
//! - parameters in [`LENGTHS`] (domain sizes, the channel mouth) are divided
//!   by 3, and the wall speed ([`RATES`]) is multiplied by 10/3 so that the
//!   wall travels the same fraction of the (smaller) box in the (shorter) run;
//! - the fate `transition`, `protect_cycles`, the convergence test, the
//!   temperature, step and every mechanical parameter are kept: they are
//!   cell-scale, not run-scale. [`KEPT`] lists the plugin parameters with a
//!   length or time unit that are kept on purpose; a plugin parameter with
//!   such a unit that is in no list makes the test fail and say where to add
//!   it, so a new plugin cannot silently get an unscaled twin.
//!
//! Plugin libraries named by a scenario (`homeostasis_clock.ron`) are built by
//! this test (`cargo build -p clock_fate`, the test's profile) and loaded from
//! there; when the built-in registry has a rule of the same name (`clock`) the
//! twin is run a second time with the built-in rule and must give the
//! identical snapshot.
//!
//! # What a snapshot holds
//!
//! The run's `summary.json` (engine counters, cells, energies, the
//! reference area and every observer's summary), the number of cells at the
//! start, the number of time-series rows and the mean of every
//! time-series column (so what observers `sample()` along the run counts,
//! not only their final summary), and for twins with a
//! `compressing_wall` boundary the five viscoelastic fits of the energy trace
//! (`tessera_campaign::rheology::fit_run`, the code behind `tessera rheology`):
//! parameter values, τ_r, adjusted R² and acceptance. Every float is rounded
//! to [`SIGNIFICANT_FIGURES`] = 6 significant figures by [`round`]: runs are
//! bit-identical, so any precision would do, but six figures are robust to
//! how floats are printed and still far finer than any model change moves
//! a summary. `energy_relative_difference` (running against recomputed
//! energy, ~10⁻¹⁴, set by summation order) is not snapshot; it is asserted
//! below 10⁻⁹ instead.

use rayon::prelude::*;
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use tessera_campaign::rheology::{self, RunSpec};
use tessera_core::registry::{ParamKind, PluginInfo, Registry};
use tessera_core::state::TissueState;
use tessera_fit::FitOptions;
use tessera_scenario::{self as scenario, Initial, PluginRef, Scenario};

/// Domain side of a scenario / of its twin.
const LENGTH_DIVISOR: f64 = 3.0;
/// Durations of a scenario / of its twin.
const TIME_DIVISOR: f64 = 10.0;
/// Significant figures of every float in a snapshot.
const SIGNIFICANT_FIGURES: usize = 6;

/// `(plugin, parameter)` pairs that are domain lengths: divided by [`LENGTH_DIVISOR`].
const LENGTHS: &[(&str, &str)] = &[
    ("box_walls", "width"),
    ("box_walls", "height"),
    ("compressing_wall", "width"),
    ("compressing_wall", "height"),
    ("channel", "width"),
    ("channel", "height"),
    ("channel", "length"),
    ("channel_invasion", "mouth_x"),
];
/// Run-scale durations: divided by [`TIME_DIVISOR`].
const DURATIONS: &[(&str, &str)] = &[
    ("compressing_wall", "start"),
    ("msd", "window_length"),
    ("clock", "division_age"),
    ("clock", "lifespan"),
];
/// Probabilities per fate cycle: multiplied by `TIME_DIVISOR × twin cycle /
/// cycle` (1 whenever the cycle divides by [`TIME_DIVISOR`]).
const PER_CYCLE: &[(&str, &str)] = &[("area", "p"), ("perimeter", "p"), ("random", "p"), ("shape", "p")];
/// Speeds: multiplied by [`TIME_DIVISOR`] / [`LENGTH_DIVISOR`].
const RATES: &[(&str, &str)] = &[("compressing_wall", "rate")];
/// Cell-scale lengths and durations: kept.
const KEPT: &[(&str, &str)] = &[
    ("compressing_wall", "quantum"),
    ("compressing_wall", "layer"),
    ("speed", "interval"),
    ("msd", "interval"),
    ("sorting", "interval"),
];
/// Units that mark a parameter as a length or a duration.
const SCALED_UNITS: &[&str] = &["µm", "µm²", "Iter", "acceptances", "nm/Iter"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `x` rounded to [`SIGNIFICANT_FIGURES`]; non-finite values become strings.
fn round(x: f64) -> Value {
    if !x.is_finite() {
        return Value::String(x.to_string());
    }
    let text = format!("{:.*e}", SIGNIFICANT_FIGURES - 1, x);
    text.parse::<f64>().map_or(Value::Null, Value::from)
}

/// Every float in `v` rounded by [`round`]; integers are kept exactly.
fn round_all(v: Value) -> Value {
    match v {
        Value::Number(n) if n.is_f64() => round(n.as_f64().unwrap_or(f64::NAN)),
        Value::Array(a) => Value::Array(a.into_iter().map(round_all).collect()),
        Value::Object(o) => Value::Object(o.into_iter().map(|(k, v)| (k, round_all(v))).collect()),
        other => other,
    }
}

/// How the twin scales `plugin`'s `param`; `per_cycle` is the factor of the
/// probabilities in [`PER_CYCLE`] (1 but for the fate rule of a scenario
/// whose cycle does not divide).
fn scale_factor(plugin: &str, param: &str, per_cycle: f64) -> Option<f64> {
    let key = (plugin, param);
    if PER_CYCLE.contains(&key) {
        Some(per_cycle)
    } else if LENGTHS.contains(&key) {
        Some(1.0 / LENGTH_DIVISOR)
    } else if DURATIONS.contains(&key) {
        Some(1.0 / TIME_DIVISOR)
    } else if RATES.contains(&key) {
        Some(TIME_DIVISOR / LENGTH_DIVISOR)
    } else {
        None
    }
}

/// A scaled value of `plugin`'s `param`, a probability ([`PER_CYCLE`])
/// capped at one.
fn capped(plugin: &str, param: &str, v: f64) -> f64 {
    if PER_CYCLE.contains(&(plugin, param)) {
        v.min(1.0)
    } else {
        v
    }
}

fn shorter(n: u64) -> u64 {
    ((n as f64 / TIME_DIVISOR).round() as u64).max(1)
}

/// Scale the run-scale parameters of one plugin reference (given or default);
/// `per_cycle` as in [`scale_factor`].
fn scale_plugin(r: &mut PluginRef, info: Option<&PluginInfo>, per_cycle: f64) -> Result<(), String> {
    if let Some(info) = info {
        for spec in info.params {
            match scale_factor(&r.name, spec.name, per_cycle) {
                Some(f) => {
                    let ParamKind::Number { default, .. } = spec.kind else {
                        return Err(format!(
                            "parameter `{}` of plugin `{}` is a choice, not a length or a duration",
                            spec.name, r.name
                        ));
                    };
                    let v = r.params.number(spec.name).unwrap_or(default) * f;
                    r.params.set_number(spec.name, capped(&r.name, spec.name, v));
                }
                None if KEPT.contains(&(r.name.as_str(), spec.name)) => {}
                None if SCALED_UNITS.contains(&spec.unit) => {
                    return Err(format!(
                        "parameter `{}` of plugin `{}` has unit {}, but tests/suite/snapshots.rs does not say how \
                         its twin scales it: add it to LENGTHS, DURATIONS, RATES or KEPT there",
                        spec.name, r.name, spec.unit
                    ))
                }
                None => {}
            }
        }
    }
    // A plugin library's RON config: scale the keys the tables name.
    if let Some(config) = &r.config {
        let mut map = config_numbers(config)
            .ok_or_else(|| format!("config of plugin `{}` is not a struct of numbers", r.name))?;
        for (k, v) in map.iter_mut() {
            if let Some(f) = scale_factor(&r.name, k, per_cycle) {
                *v = capped(&r.name, k, *v * f);
            }
        }
        let body: Vec<String> = map.iter().map(|(k, v)| format!("{k}: {v:?}")).collect();
        let text = format!("({})", body.join(", "));
        r.config =
            Some(ron::value::RawValue::from_boxed_ron(text.into_boxed_str()).map_err(|e| e.to_string())?);
    }
    Ok(())
}

/// A plugin config `(key: number, …)` as a map.
fn config_numbers(config: &ron::value::RawValue) -> Option<BTreeMap<String, f64>> {
    let ron::Value::Map(map) = ron::from_str::<ron::Value>(config.get_ron()).ok()? else {
        return None;
    };
    map.into_iter()
        .map(|(k, v)| match (k, v) {
            (ron::Value::String(k), ron::Value::Number(n)) => Some((k, n.into_f64())),
            _ => None,
        })
        .collect()
}

/// The part of the state file `path` in `[lo, lo + side/3]²`, written to `out`.
fn small_state(path: &Path, out: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut state: TissueState =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for v in &state.domain {
        for k in 0..2 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    let top = [
        lo[0] + (hi[0] - lo[0]) / LENGTH_DIVISOR,
        lo[1] + (hi[1] - lo[1]) / LENGTH_DIVISOR,
    ];
    state.cells.retain(|c| c.x < top[0] && c.y < top[1]);
    state.domain = vec![[lo[0], lo[1]], [top[0], lo[1]], [top[0], top[1]], [lo[0], top[1]]];
    state.reference_area = (top[0] - lo[0]) * (top[1] - lo[1]) / state.cells.len().max(1) as f64;
    state.total_energy = state.cells.iter().map(|c| c.energy).sum();
    let json = serde_json::to_string(&state).map_err(|e| e.to_string())?;
    std::fs::write(out, json).map_err(|e| format!("{}: {e}", out.display()))
}

/// The example plugin library, built once with the test's profile.
fn plugin_library() -> Result<&'static Path, String> {
    static LIB: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    LIB.get_or_init(|| {
        // The test executable is <target>/<profile>/deps/suite-<hash>.
        let exe = std::env::current_exe().map_err(|e| e.to_string())?;
        let profile = exe
            .ancestors()
            .nth(2)
            .ok_or("no profile directory")?
            .to_path_buf();
        let target = profile.parent().ok_or("no target directory")?;
        // Another test may build clock_fate with other features: build and copy alone.
        let _build = crate::cargo_build::lock();
        let mut cmd = Command::new(env!("CARGO"));
        cmd.args(["build", "--quiet", "-p", "clock_fate", "--target-dir"])
            .arg(target)
            .current_dir(root());
        if profile.file_name().is_some_and(|n| n == "release") {
            cmd.arg("--release");
        }
        let o = cmd.output().map_err(|e| e.to_string())?;
        if !o.status.success() {
            return Err(format!(
                "building clock_fate: {}",
                String::from_utf8_lossy(&o.stderr)
            ));
        }
        // Copy before the lock is released: other tests rebuild the library with test features.
        let dir = profile.join("tessera-snapshot-plugins");
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let lib = dir.join("libclock_fate.so");
        std::fs::copy(profile.join("libclock_fate.so"), &lib).map_err(|e| e.to_string())?;
        Ok(lib)
    })
    .as_ref()
    .map(PathBuf::as_path)
    .map_err(Clone::clone)
}

/// Turn scenario `sc` into its twin; `work` holds the twin's small state.
fn derive_twin(sc: &mut Scenario, base: &Path, work: &Path, registry: &Registry) -> Result<(), String> {
    // A library plugin (`path`) is scaled through its config only.
    let builtin = |r: &PluginRef, info: Option<PluginInfo>| if r.path.is_some() { None } else { info };
    let i = builtin(
        &sc.boundary,
        registry.boundary(&sc.boundary.name).ok().map(|e| e.info),
    );
    scale_plugin(&mut sc.boundary, i.as_ref(), 1.0)?;
    let cycle = shorter(sc.fate_cycle.cycle);
    let per_cycle = TIME_DIVISOR * cycle as f64 / sc.fate_cycle.cycle as f64;
    let i = builtin(&sc.fate, registry.fate(&sc.fate.name).ok().map(|e| e.info));
    scale_plugin(&mut sc.fate, i.as_ref(), per_cycle)?;
    for o in &mut sc.observers {
        let i = builtin(o, registry.observer(&o.name).ok().map(|e| e.info));
        scale_plugin(o, i.as_ref(), 1.0)?;
    }
    for e in &mut sc.energy {
        let i = builtin(e, registry.energy(&e.name).ok().map(|e| e.info));
        scale_plugin(e, i.as_ref(), 1.0)?;
    }
    for r in std::iter::once(&mut sc.fate)
        .chain(sc.observers.iter_mut())
        .chain(sc.energy.iter_mut())
    {
        if r.path.is_some() {
            r.path = Some(plugin_library()?.display().to_string());
        }
    }
    match &mut sc.initial {
        Initial::Random { count, .. } => {
            *count = ((*count as f64 / (LENGTH_DIVISOR * LENGTH_DIVISOR)).round() as u64).max(1);
        }
        Initial::FromState { path, .. } => {
            let small = work.join("start.state.json");
            small_state(&base.join(&*path), &small)?;
            *path = small.display().to_string();
        }
    }
    sc.stop.max_iterations = shorter(sc.stop.max_iterations);
    sc.stop.max_acceptances = sc.stop.max_acceptances.map(shorter);
    sc.fate_cycle.cycle = cycle;
    sc.output.sample_every = shorter(sc.output.sample_every);
    sc.output.pictures = false;
    Ok(())
}

/// Rows of a `timeseries.csv` and, per column, the mean of its finite values
/// (what `sample()` reported along the run, not only at the end).
fn column_means(path: &Path) -> Result<(usize, Map<String, Value>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let mut sums = vec![(0.0, 0u64); header.len()];
    let mut rows = 0;
    for line in lines {
        rows += 1;
        for (acc, cell) in sums.iter_mut().zip(line.split(',')) {
            if let Some(v) = cell.trim().parse::<f64>().ok().filter(|v| v.is_finite()) {
                acc.0 += v;
                acc.1 += 1;
            }
        }
    }
    let means = header
        .iter()
        .zip(&sums)
        .map(|(name, &(sum, n))| {
            let mean = if n > 0 { round(sum / n as f64) } else { Value::Null };
            (name.trim().to_string(), mean)
        })
        .collect();
    Ok((rows, means))
}

/// Run the twin of `file` (with `edit` applied after derivation) and build its snapshot value.
fn run_twin(file: &Path, edit: &dyn Fn(&mut Scenario)) -> Result<Value, String> {
    let text = std::fs::read_to_string(file).map_err(|e| e.to_string())?;
    let base = file.parent().unwrap_or(Path::new("."));
    let work = tempfile::tempdir().map_err(|e| e.to_string())?;
    let registry = tessera_plugins::builtin_registry();
    let mut derived = Ok(());
    let loaded = scenario::load_str_edited(&text, file, base, &registry, |sc| {
        derived = derive_twin(sc, base, work.path(), &registry);
        edit(sc);
    });
    derived?;
    let loaded = loaded.map_err(|e| e.to_string())?;
    let start_cells = loaded.setup.cells.len();
    let wall_rate = (loaded.resolved.boundary.name == "compressing_wall")
        .then(|| loaded.resolved.boundary.params.number("rate"))
        .flatten();
    let out = work.path().join("run");
    let outcome = tessera_runner::run(loaded, &out, false, |_| true).map_err(|e| e.to_string())?;
    let rel = outcome
        .summary
        .energy_relative_difference
        .unwrap_or(f64::INFINITY);
    if rel >= 1e-9 {
        return Err(format!(
            "running energy differs from the recomputed one by {rel:e} (relative)"
        ));
    }
    let mut summary = serde_json::to_value(&outcome.summary).map_err(|e| e.to_string())?;
    let fields = summary.as_object_mut().ok_or("summary is not an object")?;
    fields.remove("energy_relative_difference");
    // Library provenance (path, SHA-256 of the built library) changes with
    // the compiler and is absent from built-in runs by design; the dylib
    // tests check it. A twin is about the run, not where its rule came from.
    fields.remove("plugins");
    fields.remove("plugin_changes");
    let (rows, means) = column_means(&out.join("timeseries.csv"))?;
    fields.insert("start_cells".into(), json!(start_cells));
    fields.insert("timeseries_rows".into(), json!(rows));
    fields.insert("timeseries_means".into(), Value::Object(means));
    if let Some(rate) = wall_rate {
        let spec = RunSpec {
            scenario: file.to_path_buf(),
            seed: outcome.summary.seed,
            rate: None,
            acceptances: None,
            sample_every: None,
            cycle_scale: None,
            edits: Vec::new(),
            out: out.clone(),
        };
        let fit = rheology::fit_run(&spec, rate, &FitOptions::default()).map_err(|e| e.to_string())?;
        let models: Vec<Value> = fit
            .fits
            .iter()
            .map(|m| {
                let params: Map<String, Value> = m
                    .params
                    .iter()
                    .map(|p| (p.name.to_string(), round(p.value())))
                    .collect();
                json!({
                    "model": m.model,
                    "name": m.name,
                    "params": params,
                    "tau_r": round(m.tau_r.value),
                    "adj_r2": round(m.adj_r2),
                    "accepted": m.accepted,
                })
            })
            .collect();
        fields.insert("fits".into(), Value::Array(models));
    }
    Ok(round_all(summary))
}

/// A twin whose fate rule comes from a library also runs with the built-in
/// rule of the same name, if there is one; both must agree exactly.
fn builtin_twin(file: &Path, first: &Value) -> Result<(), String> {
    let text = std::fs::read_to_string(file).map_err(|e| e.to_string())?;
    let sc = scenario::parse_str(&text, file).map_err(|e| e.to_string())?;
    if sc.fate.path.is_none() || tessera_plugins::builtin_registry().fate(&sc.fate.name).is_err() {
        return Ok(());
    }
    let second = run_twin(file, &|sc| {
        let map = sc
            .fate
            .config
            .take()
            .and_then(|c| config_numbers(&c))
            .unwrap_or_default();
        sc.fate.path = None;
        sc.fate
            .params
            .0
            .extend(map.into_iter().map(|(k, v)| (k, v.into())));
    })?;
    if &second == first {
        Ok(())
    } else {
        Err(format!(
            "the built-in `{}` rule gives a different run from the library's (fields that differ: {})",
            sc.fate.name,
            differing_fields(first, &second).join(", ")
        ))
    }
}

/// The top-level fields of two summaries that differ, to say what a twin broke.
fn differing_fields(a: &Value, b: &Value) -> Vec<String> {
    let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
        return vec!["(not objects)".into()];
    };
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| k.to_string())
        .collect()
}

fn scenario_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .expect("scenarios/ is readable")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    files
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[test]
fn every_scenario_twin_matches_its_snapshot() {
    let files = scenario_files();
    assert!(
        files.len() >= 38,
        "expected the shipped scenarios, found {}",
        files.len()
    );
    let snapshots = root().join("tests/snapshots");
    let results: Vec<(String, Result<Value, String>)> = files
        .par_iter()
        .map(|f| {
            let r = run_twin(f, &|_| {}).and_then(|v| builtin_twin(f, &v).map(|()| v));
            (stem(f), r)
        })
        .collect();

    let mut failed: Vec<String> = Vec::new();
    let mut messages: Vec<String> = Vec::new();
    for (name, result) in &results {
        let value = match result {
            Ok(v) => v,
            Err(e) => {
                failed.push(name.clone());
                messages.push(format!("{name}: the twin did not run: {e}"));
                continue;
            }
        };
        let known = snapshots.join(format!("snapshots__{name}.snap")).is_file();
        let mut settings = insta::Settings::clone_current();
        settings.set_description(format!("twin of scenarios/{name}.ron (tests/suite/snapshots.rs)"));
        settings.set_omit_expression(true);
        // The files keep the names they had when this module was a test binary of its own.
        settings.set_snapshot_path(&snapshots);
        settings.set_prepend_module_to_snapshot(false);
        let file_name = format!("snapshots__{name}");
        let ok = catch_unwind(AssertUnwindSafe(|| {
            settings.bind(|| insta::assert_json_snapshot!(file_name.as_str(), value));
        }))
        .is_ok();
        if !ok {
            failed.push(name.clone());
            if !known {
                messages.push(format!(
                    "{name}: new scenario without a reviewed snapshot: run `cargo insta test --review --test \
                     suite -- snapshots::` (or `INSTA_UPDATE=always cargo test --test suite snapshots::`), check the new \
                     tests/snapshots/snapshots__{name}.snap and commit it; if its plugins have run-scale \
                     parameters, add them to the tables at the top of tests/suite/snapshots.rs"
                ));
            }
        }
    }
    // A snapshot whose scenario is gone.
    let names: Vec<&str> = results.iter().map(|(n, _)| n.as_str()).collect();
    for entry in std::fs::read_dir(&snapshots).into_iter().flatten().flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if let Some(name) = file
            .strip_prefix("snapshots__")
            .and_then(|f| f.strip_suffix(".snap"))
        {
            if !names.contains(&name) {
                failed.push(name.to_string());
                messages.push(format!(
                    "tests/snapshots/{file}: no scenarios/{name}.ron any more: delete the snapshot"
                ));
            }
        }
    }
    assert!(
        failed.is_empty() && messages.is_empty(),
        "{}\nFAILED SNAPSHOTS: {}",
        messages.join("\n"),
        failed.join(" ")
    );
}

#[test]
fn rounding_keeps_six_significant_figures() {
    assert_eq!(round(123456.789), json!(123457.0));
    assert_eq!(round(-0.000123456789), json!(-0.000123457));
    assert_eq!(round(1.0), json!(1.0));
    assert_eq!(round(f64::NAN), json!("NaN"));
    assert_eq!(
        round_all(json!({"n": 7, "x": [2.0000004]})),
        json!({"n": 7, "x": [2.0]})
    );
}
