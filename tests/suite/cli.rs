//! End-to-end tests of the `tessera` binary.

use crate::binary;
use binary::{tessera, text};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tessera_core::state::TissueState;

const FILES: &[&str] = &[
    "scenario.resolved.ron",
    "timeseries.csv",
    "summary.json",
    "initial.svg",
    "final.svg",
    "final.state.json",
    "done.json",
];

fn tiny() -> String {
    data("tiny.ron")
}

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
        .display()
        .to_string()
}

fn run_into(dir: &Path, extra: &[&str]) -> Output {
    let d = dir.display().to_string();
    let t = tiny();
    let mut args = vec!["run", t.as_str(), "--out", d.as_str()];
    args.extend_from_slice(extra);
    tessera(&args)
}

fn read(dir: &Path, f: &str) -> Vec<u8> {
    std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display()))
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(dir, "summary.json")).expect("summary.json is JSON")
}

#[test]
fn same_seed_gives_identical_files_and_other_seed_differs() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (tmp.path().join("a"), tmp.path().join("b"), tmp.path().join("c"));
    for d in [&a, &b] {
        let o = run_into(d, &[]);
        assert!(o.status.success(), "{}", text(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        for key in [
            "stop reason",
            "iterations",
            "acceptances",
            "wall time",
            "proposals/s",
        ] {
            assert!(out.contains(key), "missing `{key}` in\n{out}");
        }
    }
    for f in FILES {
        assert_eq!(read(&a, f), read(&b, f), "{f} differs between identical runs");
    }
    // Nothing but the listed files (no temporaries left behind).
    let mut names: Vec<String> = std::fs::read_dir(&a)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = FILES.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(names, want);

    let o = run_into(&c, &["--seed", "8"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_ne!(read(&a, "final.state.json"), read(&c, "final.state.json"));
    assert_eq!(summary(&c)["seed"], 8);

    // The time series: header then one row per sample (0, 250, ..., 2000).
    let csv = String::from_utf8(read(&a, "timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("iteration,acceptances,hours,energy,n_cells"),
        "{header}"
    );
    assert!(header.contains("interior_mean_shape"), "{header}");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 9, "{csv}");
    assert!(rows.last().unwrap().starts_with("2000,"));

    let s = summary(&a);
    assert_eq!(s["scenario"], "tiny");
    assert_eq!(s["iterations"], 2000);
    assert_eq!(s["n_cells"], 60);
    assert_eq!(s["stop_reason"], "max_iterations");
    assert!(s["energy_relative_difference"].as_f64().unwrap() < 1e-9, "{s}");
    assert!(
        s["observers"]["shape_statistics"]["all.count"].as_f64() == Some(60.0),
        "{s}"
    );
    let svg = String::from_utf8(read(&a, "final.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("µm") && svg.contains("tiny"));
}

#[test]
fn refuses_non_empty_out_dir_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("out");
    std::fs::create_dir(&d).unwrap();
    std::fs::write(d.join("keep.txt"), "x").unwrap();
    let o = run_into(&d, &["--iterations", "10"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("not empty") && err.contains("--force"), "{err}");
    assert!(!d.join("summary.json").exists());

    let o = run_into(&d, &["--iterations", "10", "--force"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(d.join("summary.json").exists());
    assert!(d.join("keep.txt").exists());
}

#[test]
fn iterations_override() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("out");
    let o = run_into(&d, &["--iterations", "300"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(summary(&d)["iterations"], 300);
    let resolved = String::from_utf8(read(&d, "scenario.resolved.ron")).unwrap();
    assert!(resolved.contains("max_iterations: 300"), "{resolved}");
    // The resolved scenario is itself a valid scenario.
    let p = d.join("scenario.resolved.ron").display().to_string();
    let o = tessera(&["validate", &p]);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn validate_accepts_every_shipped_scenario() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p: PathBuf = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("ron") {
            continue;
        }
        // Scenarios that load a plugin library need it built first:
        // tests/suite/dylib.rs builds it and validates them.
        if std::fs::read_to_string(&p).unwrap().contains("plugin(") {
            continue;
        }
        n += 1;
        let o = tessera(&["validate", &p.display().to_string()]);
        assert!(o.status.success(), "{}: {}", p.display(), text(&o));
        assert!(
            String::from_utf8_lossy(&o.stdout).starts_with("ok"),
            "{}",
            text(&o)
        );
    }
    assert!(n >= 1, "no scenarios found in {}", dir.display());
}

#[test]
fn validate_reports_problems_with_exit_code_2() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("bad.ron");
    let t = std::fs::read_to_string(tiny()).unwrap();
    std::fs::write(
        &p,
        t.replace("temperature: 1.0", "temperature: -1.0")
            .replace("count: 60", "count: 0"),
    )
    .unwrap();
    let o = tessera(&["validate", &p.display().to_string()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("2 problems") && err.contains("temperature") && err.contains("initial.count"),
        "{err}"
    );

    let o = tessera(&["validate", "does/not/exist.ron"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = tessera(&["run", &p.display().to_string()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = tessera(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// `validate` builds the engine as `run` does before its first iteration,
/// so a start that `run` would refuse does not pass as "ok": here a state
/// file with two coincident generators (it parses and validates as a
/// scenario; only the tessellation refuses it).
#[test]
fn validate_refuses_what_run_would_refuse() {
    let tmp = tempfile::tempdir().unwrap();
    let p = binary::coincident_twin_scenario(tmp.path());
    let o = tessera(&["validate", &p.display().to_string()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(err.contains("initial") && err.contains("coincides"), "{err}");
    // `file:line:col: field:` points at the scenario's `initial` field.
    let line = binary::initial_line(&p);
    assert!(err.contains(&format!("twin.ron:{line}:")), "{err}");
    let o = tessera(&[
        "run",
        &p.display().to_string(),
        "--out",
        &tmp.path().join("r").display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        !tmp.path().join("r").exists(),
        "a refused run creates no directory"
    );
}

/// `tessera bench` checks its numeric flags before building anything: all
/// bad values are reported together, with exit code 2 and no panic.
#[test]
fn bench_reports_every_bad_value_with_exit_code_2() {
    let o = tessera(&[
        "bench",
        "--quick",
        "--temperature=-1",
        "--mean-step=0",
        "--stiffness=-1",
        "--pressure=NaN",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    for what in [
        "error: monte carlo: temperature must be > 0",
        "error: monte carlo: mean_step must be > 0",
        "error: --stiffness: must be ≥ 0",
        "error: --pressure: must be finite",
    ] {
        assert!(t.contains(what), "{what:?} not reported:\n{t}");
    }
    assert!(!t.contains("panicked"), "{t}");
    assert!(!t.contains("benchmarking"), "started anyway:\n{t}");

    // An earlier benchmark's JSON is kept unless --force.
    let tmp = tempfile::tempdir().unwrap();
    let json = tmp.path().join("bench.json");
    std::fs::write(&json, "earlier").unwrap();
    let o = tessera(&["bench", "--quick", "--json", json.to_str().unwrap()]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("--force"), "{t}");
    assert_eq!(std::fs::read_to_string(&json).unwrap(), "earlier");
}

#[test]
fn plugins_lists_builtins_with_descriptions() {
    let o = tessera(&["plugins"]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let reg = tessera_plugins::builtin_registry();
    for name in [
        "perimeter_elasticity",
        "adhesion",
        "pressure",
        "box_walls",
        "none",
        "shape_statistics",
    ] {
        assert!(out.contains(name), "{name} missing:\n{out}");
    }
    for (_, info) in reg.all() {
        assert!(
            out.contains(info.description),
            "description of {} missing:\n{out}",
            info.name
        );
        for p in info.params {
            assert!(
                out.contains(p.description) && out.contains(p.unit),
                "{}:\n{out}",
                p.name
            );
        }
    }
    for field in ["stiffness", "ε/µm²", "ε/µm", "pressure"] {
        assert!(out.contains(field), "{field}:\n{out}");
    }
}

#[test]
fn final_state_round_trips_and_restarts() {
    let tmp = tempfile::tempdir().unwrap();
    let first = tmp.path().join("first");
    let o = run_into(&first, &["--iterations", "500"]);
    assert!(o.status.success(), "{}", text(&o));
    let state: TissueState = serde_json::from_slice(&read(&first, "final.state.json")).expect("state parses");
    state.check_header().unwrap();
    assert_eq!(state.cells.len(), 60);
    assert_eq!(state.iterations, 500);

    // A FromState scenario next to the first run's directory.
    let t = std::fs::read_to_string(tiny()).unwrap();
    let restart = t.replace("name: \"tiny\"", "name: \"tiny_restart\"").replace(
        "Random(count: 60, cell_type: \"epithelial\")",
        "FromState(path: \"first/final.state.json\")",
    );
    assert!(restart.contains("FromState"));
    let sp = tmp.path().join("restart.ron");
    std::fs::write(&sp, restart).unwrap();
    let second = tmp.path().join("second");
    let o = tessera(&[
        "run",
        &sp.display().to_string(),
        "--out",
        &second.display().to_string(),
        "--iterations",
        "200",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let s = summary(&second);
    assert_eq!(s["n_cells"], 60);
    // The restart begins where the first run ended.
    let csv = String::from_utf8(read(&second, "timeseries.csv")).unwrap();
    let e0: f64 = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(3)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (e0 - state.total_energy).abs() <= 1e-9 * state.total_energy.abs(),
        "{e0} vs {}",
        state.total_energy
    );
}

/// A population that dies out stops the run with a clear message; every
/// output file is still written and valid.
#[test]
fn a_collapsing_population_stops_with_a_report_and_keeps_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let (s, o) = (data("dies_out.ron"), out.display().to_string());
    let r = tessera(&["run", s.as_str(), "--out", o.as_str()]);
    assert!(r.status.success(), "{}", text(&r));
    let t = text(&r);
    assert!(
        t.contains("population_out_of_band") && t.contains("left the fate cycle's band"),
        "{t}"
    );
    let sum = summary(&out);
    assert_eq!(sum["stop_reason"], "population_out_of_band");
    assert!(sum["iterations"].as_u64().unwrap() < 100_000);
    let state: TissueState = serde_json::from_slice(&read(&out, "final.state.json")).unwrap();
    assert!(state.cells.len() < 30, "{} cells left", state.cells.len());
    let rows = String::from_utf8(read(&out, "timeseries.csv")).unwrap();
    assert!(rows.lines().count() > 2);
}

/// The number of points and the fill of every cell polygon of a tissue
/// picture (the cells' group comes first; the domain outline has `fill="none"`).
fn polygons(svg: &str) -> Vec<(usize, String)> {
    svg.lines()
        .filter(|l| l.starts_with("<polygon points=\"") && !l.contains("fill=\"none\""))
        .map(|l| {
            let points = l.split('"').nth(1).unwrap_or("");
            let fill = l.split("fill=\"").nth(1).and_then(|f| f.split('"').next());
            (points.split(' ').count(), fill.unwrap_or("").to_string())
        })
        .collect()
}

/// `--colour sides` fills every cell by its number of polygon edges: the
/// picture's polygons list one point per edge, so the point count is an
/// independent reading of the quantity. Cells with the same count share one
/// fill, different counts get different fills, and the legend names it.
#[test]
fn run_colour_fills_cells_by_the_named_quantity() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = run_into(&out, &["--iterations", "300", "--colour", "sides"]);
    assert!(o.status.success(), "{}", text(&o));
    let svg = String::from_utf8(read(&out, "final.svg")).unwrap();
    assert!(svg.contains(">sides</text>"), "the legend names the quantity");
    let cells = polygons(&svg);
    assert!(cells.len() > 20, "{} cell polygons", cells.len());
    let mut by_count: std::collections::BTreeMap<usize, std::collections::BTreeSet<String>> =
        Default::default();
    for (n, fill) in cells {
        by_count.entry(n).or_default().insert(fill);
    }
    assert!(by_count.len() >= 3, "side counts present: {:?}", by_count.keys());
    for (n, fills) in &by_count {
        assert_eq!(fills.len(), 1, "cells with {n} sides have fills {fills:?}");
    }
    let distinct: std::collections::BTreeSet<&String> = by_count.values().flatten().collect();
    assert_eq!(
        distinct.len(),
        by_count.len(),
        "one fill per side count: {by_count:?}"
    );
    // The resolved scenario records the choice, so a rerun colours the same way.
    let resolved = String::from_utf8(read(&out, "scenario.resolved.ron")).unwrap();
    assert!(resolved.contains("colour: Some(\"sides\")"), "{resolved}");

    // An unknown quantity is refused before anything runs, naming the valid ones.
    let bad = tmp.path().join("bad");
    let o = run_into(&bad, &["--iterations", "10", "--colour", "sidez"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("sidez") && t.contains("sides") && t.contains("area"),
        "{t}"
    );
    assert!(!bad.join("summary.json").exists(), "nothing was run");
}

/// A run directory's `scenario.resolved.ron` reruns the run alone, from any
/// working directory: the state file it starts from (a path relative to the
/// shipped scenario) is written absolute, and the rerun's files are the
/// original's, byte for byte.
#[test]
fn a_resolved_scenario_reruns_from_its_run_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let first = tmp.path().join("first");
    let o = tessera(&[
        "run",
        "scenarios/homeostasis_none.ron",
        "--iterations",
        "400",
        "--out",
        first.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let resolved = String::from_utf8(read(&first, "scenario.resolved.ron")).unwrap();
    let state = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/states");
    let state = std::fs::canonicalize(state).unwrap();
    assert!(
        resolved.contains(&format!(
            "{:?}",
            state.join("relaxed.state.json").display().to_string()
        )),
        "{resolved}"
    );
    let again = tmp.path().join("again");
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["run", "scenario.resolved.ron", "--out"])
        .arg(&again)
        .current_dir(&first)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "timeseries.csv",
        "final.state.json",
        "summary.json",
        "scenario.resolved.ron",
    ] {
        assert!(read(&first, f) == read(&again, f), "{f} differs in the rerun");
    }
}

#[test]
fn run_set_edits_the_scenario_as_the_file_would() {
    // The reference is independent of `--set`: the same edits written into
    // a copy of the file. Every output must be the same bytes.
    let tmp = tempfile::tempdir().unwrap();
    let (edited, written) = (tmp.path().join("edited"), tmp.path().join("written"));
    let o = run_into(
        &edited,
        &[
            "--set",
            "monte_carlo.temperature=2.5",
            "--set",
            "cell_types.*.adhesion=12",
            "--iterations",
            "600",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let source = std::fs::read_to_string(tiny()).unwrap();
    let copy = source
        .replace("temperature: 1.0", "temperature: 2.5")
        .replace("adhesion: 15.0", "adhesion: 12.0");
    assert_ne!(copy, source);
    let file = tmp.path().join("tiny.ron");
    std::fs::write(&file, copy).unwrap();
    let o = tessera(&[
        "run",
        file.to_str().unwrap(),
        "--iterations",
        "600",
        "--out",
        written.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "scenario.resolved.ron",
        "timeseries.csv",
        "final.state.json",
        "summary.json",
    ] {
        assert!(
            read(&edited, f) == read(&written, f),
            "{f} differs between --set and the edited file"
        );
    }
    let resolved = String::from_utf8(read(&edited, "scenario.resolved.ron")).unwrap();
    assert!(resolved.contains("temperature: 2.5"), "{resolved}");
    // And an edit does change the run (the comparison above can fail).
    let plain = tmp.path().join("plain");
    assert!(run_into(&plain, &["--iterations", "600"]).status.success());
    assert!(read(&plain, "timeseries.csv") != read(&edited, "timeseries.csv"));
}

#[test]
fn run_set_reports_every_bad_edit_with_exit_code_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("never");
    let o = run_into(
        &out,
        &[
            "--set",
            "monte_carlo.temprature=2",
            "--set",
            "fate.params.q=0.1",
            "--set",
            "nothing",
            "--set",
            "reference_area=Fxed",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("error:").count(), 4, "{err}");
    assert!(err.contains("write PATH=VALUE"), "{err}");
    assert!(
        err.contains("`monte_carlo.temprature=2` does not apply") && err.contains("`temperature`"),
        "{err}"
    );
    assert!(err.contains("`fate.params.q=0.1` does not apply"), "{err}");
    assert!(err.contains("valid: `TracksDomain`, `Fixed`"), "{err}");
    assert!(!out.exists(), "a refused run must not create its directory");
}

#[test]
fn run_set_skips_with_a_note_what_belongs_to_other_rules() {
    // One candidate set for every scenario: `p` and `fate[area]` do not
    // apply to a scenario without death and division, so they are left out
    // and the run is the one with the other edits alone.
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let both = ["--iterations", "300", "--set", "monte_carlo.temperature=2.5"];
    let mut args = both.to_vec();
    args.extend([
        "--set",
        "fate.params.p=0.1",
        "--set",
        "fate[area].params.death_form=logistic",
    ]);
    let o = run_into(&a, &args);
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "note: --set `fate.params.p=0.1` skipped: this scenario's rule `none` has no parameter `p`"
        ),
        "{err}"
    );
    assert!(
        err.contains("note: --set `fate[area].params.death_form=logistic` skipped"),
        "{err}"
    );
    assert!(run_into(&b, &both).status.success());
    for f in ["scenario.resolved.ron", "timeseries.csv", "final.state.json"] {
        assert!(
            read(&a, f) == read(&b, f),
            "{f}: the skipped edits changed the run"
        );
    }
}
