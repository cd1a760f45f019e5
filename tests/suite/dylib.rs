//! User plugins from dynamic libraries: the example `clock_fate` library is
//! built by this test binary (once, with the same cargo, profile and target
//! directory), loaded through scenarios, and checked against the built-in
//! `clock` rule bit for bit; every failure mode gives a clear error.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use tessera_core::state::TissueState;

/// The library variants this binary builds.
struct Libs {
    clock: PathBuf,
    doubles: PathBuf,
    /// The doubles with the `panicking` rule fixed (feature `doubles-fixed`).
    doubles_fixed: PathBuf,
    wrong_version: PathBuf,
    wrong_layout: PathBuf,
    /// The frozen interface-1 build of the clock plugin (tests/fixtures/plugin-v1).
    v1_clock: PathBuf,
    /// The contact_inhibition example.
    contact: PathBuf,
    /// The target directory the plugins are built in.
    target_dir: PathBuf,
}

fn libs() -> &'static Libs {
    static LIBS: OnceLock<Libs> = OnceLock::new();
    LIBS.get_or_init(|| {
        // The test executable is <target>/<profile>/deps/suite-<hash>.
        let exe = std::env::current_exe().unwrap();
        let profile_dir = exe.parent().unwrap().parent().unwrap().to_path_buf();
        let target_dir = std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| profile_dir.parent().unwrap().to_path_buf());
        let release = profile_dir.file_name().is_some_and(|n| n == "release");
        let out = profile_dir.join("tessera-test-plugins");
        std::fs::create_dir_all(&out).unwrap();
        let so = |name: &str| out.join(format!("lib{name}.so"));
        // Another test may build clock_fate with other features: build and copy alone.
        let _build = crate::cargo_build::lock();
        // The default build last, so that <profile>/libclock_fate.so is the real plugin afterwards.
        // The frozen version-1 plugin is its own workspace (same target directory, so the
        // registry crates are shared); its package is `clock_fate_v1`, so its file has its own name.
        for (package, features, name) in [
            ("tests/fixtures/plugin-v1/Cargo.toml", "", "v1_clock"),
            ("contact_inhibition", "", "contact_inhibition"),
            ("clock_fate", "wrong-version", "wrong_version"),
            ("clock_fate", "wrong-layout", "wrong_layout"),
            ("clock_fate", "doubles-fixed", "doubles_fixed"),
            ("clock_fate", "test-doubles", "doubles"),
            ("clock_fate", "", "clock"),
        ] {
            let mut cmd = Command::new(env!("CARGO"));
            cmd.args(["build", "--quiet"]);
            match package.strip_suffix("Cargo.toml") {
                Some(_) => cmd.args(["--manifest-path", package, "-p", "clock_fate_v1"]),
                None => cmd.args(["-p", package]),
            };
            cmd.arg("--target-dir")
                .arg(&target_dir)
                .current_dir(env!("CARGO_MANIFEST_DIR"));
            if release {
                cmd.arg("--release");
            }
            if !features.is_empty() {
                cmd.args(["--features", features]);
            }
            let o = cmd.output().unwrap();
            assert!(o.status.success(), "building {package} {features}: {}", text(&o));
            let built = match package {
                "contact_inhibition" => "libcontact_inhibition.so",
                "clock_fate" => "libclock_fate.so",
                _ => "libclock_fate_v1.so",
            };
            std::fs::copy(profile_dir.join(built), so(name)).unwrap();
        }
        Libs {
            clock: so("clock"),
            doubles: so("doubles"),
            doubles_fixed: so("doubles_fixed"),
            wrong_version: so("wrong_version"),
            wrong_layout: so("wrong_layout"),
            v1_clock: so("v1_clock"),
            contact: so("contact_inhibition"),
            target_dir,
        }
    })
}

fn tessera(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RUST_LOG", "off")
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A small turnover scenario: 80 cells, a fate cycle every 30 acceptances,
/// ages of a few hundred acceptances, so a 6000-iteration run sees dozens of
/// deaths and divisions in a few seconds.
fn scenario(fate: &str, energy_extra: &str, observers: &str) -> String {
    format!(
        r#"Scenario(
    name: "clock_small",
    seed: 11,
    boundary: (name: "box_walls", params: (width: 90.0, height: 90.0)),
    cell_types: {{ "a": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0) }},
    initial: Random(count: 80, cell_type: "a"),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure"){energy_extra}],
    fate: {fate},
    fate_cycle: (cycle: 30, transition: 5, population_min: 0.2, population_max: 5.0),
    observers: [(name: "population"){observers}],
    monte_carlo: (temperature: 10.0, scheme: Collective(fraction: 0.05)),
    stop: (max_iterations: 6000),
    output: (sample_every: 200, pictures: false),
)
"#
    )
}

const CLOCK_CONFIG: &str =
    "division_age: 300, max_division: 0.2, steepness: 2, lifespan: 400, death_rate: 0.5";

fn dylib_fate(path: &Path, name: &str, config: &str) -> String {
    format!(
        "plugin(path: {:?}, name: {name:?}, config: ({config}))",
        path.display().to_string()
    )
}

struct Run {
    out: PathBuf,
    output: Output,
    _dir: tempfile::TempDir,
}

fn run(text: &str) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("scenario.ron");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("run");
    let output = tessera(&[
        "run",
        &file.display().to_string(),
        "--out",
        &out.display().to_string(),
    ]);
    Run {
        out,
        output,
        _dir: dir,
    }
}

fn read(r: &Run, f: &str) -> Vec<u8> {
    std::fs::read(r.out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"))
}

fn summary(r: &Run) -> serde_json::Value {
    serde_json::from_slice(&read(r, "summary.json")).unwrap()
}

/// `validate` a scenario text; returns (exit code, stderr, the file's path).
fn validate(text: &str) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.ron");
    std::fs::write(&file, text).unwrap();
    let o = tessera(&["validate", &file.display().to_string()]);
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        file.display().to_string(),
    )
}

/// 1-based `line:col` of `key: ` in the first line of `text` containing `anchor`.
fn position_of(text: &str, anchor: &str, key: &str) -> String {
    let (i, line) = text
        .lines()
        .enumerate()
        .find(|(_, l)| l.contains(anchor))
        .unwrap();
    let col = line.find(&format!("{key}: ")).unwrap() + 1;
    format!("{}:{col}", i + 1)
}

#[test]
fn dylib_rule_equals_the_builtin_rule_bit_for_bit() {
    let libs = libs();
    let builtin = run(&scenario(
        &format!("(name: \"clock\", params: ({CLOCK_CONFIG}))"),
        "",
        "",
    ));
    let dylib = run(&scenario(&dylib_fate(&libs.clock, "clock", CLOCK_CONFIG), "", ""));
    assert!(builtin.output.status.success(), "{}", text(&builtin.output));
    assert!(dylib.output.status.success(), "{}", text(&dylib.output));
    for f in ["final.state.json", "timeseries.csv"] {
        assert!(read(&builtin, f) == read(&dylib, f), "{f} differs");
    }
    // summary.json also: the library's record (`plugins`) apart.
    let mut s = summary(&dylib);
    assert_eq!(s["plugins"][0]["name"], "clock");
    s.as_object_mut().unwrap().remove("plugins");
    assert_eq!(s, summary(&builtin));
    // The rule really acted: both deaths and divisions happened.
    let pop = &summary(&dylib)["observers"]["population"];
    let (deaths, divisions) = (
        pop["deaths"].as_f64().unwrap(),
        pop["divisions"].as_f64().unwrap(),
    );
    assert!(
        deaths >= 5.0 && divisions >= 5.0,
        "{deaths} deaths, {divisions} divisions"
    );
    // And the parameters matter: another lifespan gives another run.
    let other = run(&scenario(
        &dylib_fate(
            &libs.clock,
            "clock",
            &CLOCK_CONFIG.replace("lifespan: 400", "lifespan: 500"),
        ),
        "",
        "",
    ));
    assert!(read(&other, "final.state.json") != read(&dylib, "final.state.json"));
}

#[test]
fn shipped_clock_scenario_validates_with_the_built_library() {
    let libs = libs();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let text = std::fs::read_to_string(dir.join("homeostasis_clock.ron"))
        .unwrap()
        .replace(
            "../target/release/libclock_fate.so",
            &libs.clock.display().to_string(),
        )
        .replace("\"states/", &format!("\"{}/states/", dir.display()));
    let (code, err, _) = validate(&text);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn dylib_energy_term_and_observer_take_part() {
    let libs = libs();
    let fate = dylib_fate(&libs.clock, "clock", CLOCK_CONFIG);
    let spring = |kappa: &str| {
        format!(
            ", plugin(path: {:?}, name: \"area_spring\", config: (kappa: {kappa}))",
            libs.clock.display().to_string()
        )
    };
    let mean_age = format!(
        ", plugin(path: {:?}, name: \"mean_age\")",
        libs.clock.display().to_string()
    );
    let base = run(&scenario(&fate, "", ""));
    let zero = run(&scenario(&fate, &spring("0.0"), ""));
    let stiff = run(&scenario(&fate, &spring("0.01"), &mean_age));
    for r in [&base, &zero, &stiff] {
        assert!(r.output.status.success(), "{}", text(&r.output));
    }
    // A zero term adds exactly 0.0 to every cell energy: nothing changes.
    assert!(read(&base, "timeseries.csv") == read(&zero, "timeseries.csv"));
    // A non-zero term changes the dynamics.
    assert!(read(&base, "final.state.json") != read(&stiff, "final.state.json"));
    // mean_age in the last row equals the mean of (acceptances − birth) over the final state.
    let state: TissueState = serde_json::from_slice(&read(&stiff, "final.state.json")).unwrap();
    let expected = state
        .cells
        .iter()
        .map(|c| (state.acceptances - c.birth) as f64)
        .sum::<f64>()
        / state.cells.len() as f64;
    let csv = String::from_utf8(read(&stiff, "timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "mean_age").unwrap();
    let last: f64 = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(col)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (last - expected).abs() <= 1e-9 * expected.max(1.0),
        "{last} vs {expected}"
    );
    assert!(
        summary(&stiff)["observers"]["mean_age"]["max_mean_age"]
            .as_f64()
            .unwrap()
            >= last
    );
}

/// Every load failure is exit code 2 with the scenario's file, the line of
/// the offending field and a message saying what is wrong.
#[test]
fn load_failures_are_clear_errors_at_the_scenario_line() {
    let libs = libs();
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("libfake.so");
    std::fs::write(&fake, "this is a text file, not a library\n").unwrap();
    let libm = [
        "/lib/x86_64-linux-gnu/libm.so.6",
        "/usr/lib/x86_64-linux-gnu/libm.so.6",
        "/lib64/libm.so.6",
        "/usr/lib/libm.so.6",
    ]
    .into_iter()
    .map(PathBuf::from)
    .find(|p| p.exists())
    .expect("a system libm to use as a shared library that is not a plugin");
    let missing = dir.path().join("libmissing.so");
    let cases: Vec<(String, &str, &str)> = vec![
        (
            dylib_fate(&missing, "clock", ""),
            "fate.path",
            "no such plugin library",
        ),
        (
            dylib_fate(&fake, "clock", ""),
            "fate.path",
            "not a shared library",
        ),
        (
            dylib_fate(&libm, "clock", ""),
            "fate.path",
            "not a Tessera plugin",
        ),
        (
            dylib_fate(&libs.wrong_version, "clock", ""),
            "fate.path",
            "implements interface version 3, this tessera implements versions 1 to 2",
        ),
        (
            dylib_fate(&libs.wrong_layout, "clock", ""),
            "fate.path",
            "incompatible plugin interface",
        ),
        (
            dylib_fate(&libs.clock, "clockwork", ""),
            "fate.name",
            "no fate rule `clockwork` in this plugin; it has: clock",
        ),
        (
            dylib_fate(&libs.clock, "clock", "lifespan: -5, max_division: 2"),
            "fate.config.lifespan",
            "`lifespan` must be > 0 and finite (acceptances), got -5",
        ),
        (
            dylib_fate(&libs.clock, "clock", "lifespan: -5, max_division: 2"),
            "fate.config.max_division",
            "`max_division` must be in [0, 1], got 2",
        ),
        (
            dylib_fate(&libs.clock, "clock", "lifespn: 3"),
            "fate.config.lifespn",
            "`lifespn` is not a field of this config; the fields are: division_age,",
        ),
    ];
    for (fate, field, message) in cases {
        let text = scenario(&fate, "", "");
        let (code, err, file) = validate(&text);
        assert_eq!(code, 2, "{fate}: {err}");
        let key = field.rsplit('.').next().unwrap();
        let at = format!("{file}:{}: {field}: ", position_of(&text, "fate: plugin(", key));
        assert!(
            err.contains(&at) && err.contains(field) && err.contains(message),
            "want {at} {field} {message:?} in\n{err}"
        );
    }
    // The wrong-layout message comes from abi_stable's layout check and names the type and what differs.
    let (_, err, _) = validate(&scenario(&dylib_fate(&libs.wrong_layout, "clock", ""), "", ""));
    assert!(
        err.contains("type `TesseraPlugin`") && err.contains("mismatched package"),
        "{err}"
    );
    // A name of the wrong kind, and several problems at once, all reported together.
    let text = scenario(
        &dylib_fate(&libs.clock, "clock", "death_rate: 7"),
        &format!(
            ", plugin(path: {:?}, name: \"clock\")",
            libs.clock.display().to_string()
        ),
        &format!(
            ", plugin(path: {:?}, name: \"mean_age\", config: (x: 1))",
            libs.clock.display().to_string()
        ),
    );
    let (code, err, _) = validate(&text);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("3 problems"), "{err}");
    assert!(
        err.contains("no energy term `clock` in this plugin; it has: area_spring"),
        "{err}"
    );
    assert!(err.contains("`death_rate` must be in [0, 1], got 7"), "{err}");
    assert!(err.contains("observers[1].config"), "{err}");
}

/// The run stopped with a message naming the plugin; exit code 1; every file
/// of the run directory is complete and parses.
fn assert_stopped_cleanly(r: &Run, names: &[&str]) {
    let t = text(&r.output);
    assert_eq!(r.output.status.code(), Some(1), "{t}");
    for n in names {
        assert!(t.contains(n), "want {n:?} in\n{t}");
    }
    let s = summary(r);
    assert_eq!(s["stop_reason"], "plugin_failed");
    let failure = s["failure"].as_str().unwrap();
    assert!(names.iter().all(|n| failure.contains(n)), "{failure}");
    let state: TissueState = serde_json::from_slice(&read(r, "final.state.json")).unwrap();
    assert!(!state.cells.is_empty());
    let csv = String::from_utf8(read(r, "timeseries.csv")).unwrap();
    let width = csv.lines().next().unwrap().split(',').count();
    assert!(csv.lines().count() >= 2 && csv.lines().all(|l| l.split(',').count() == width));
    let leftovers: Vec<_> = std::fs::read_dir(&r.out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn panics_are_caught_at_the_boundary_and_stop_the_run_cleanly() {
    let libs = libs();
    let lib = libs.doubles.display().to_string();
    // Fate rule: panics from acceptance 300 on (the 10th cycle).
    let r = run(&scenario(
        &dylib_fate(&libs.doubles, "panicking", "at: 300"),
        "",
        "",
    ));
    assert_stopped_cleanly(
        &r,
        &[
            "fate rule `panicking`",
            &lib,
            "panicked: deliberate test panic at acceptance 300",
        ],
    );
    assert_eq!(summary(&r)["acceptances"], 300);
    // Energy term: panics on its 2000th call (after the initial energies of 80 cells).
    let r = run(&scenario(
        &dylib_fate(&libs.doubles, "clock", CLOCK_CONFIG),
        &format!(", plugin(path: {lib:?}, name: \"panicking\", config: (calls: 2000))"),
        "",
    ));
    assert_stopped_cleanly(
        &r,
        &[
            "energy term `panicking`",
            &lib,
            "panicked: deliberate test panic in an energy term",
        ],
    );
    // Observer: panics at the first sample with acceptances ≥ 100.
    let r = run(&scenario(
        "(name: \"none\")",
        "",
        &format!(", plugin(path: {lib:?}, name: \"panicking\", config: (at: 100))"),
    ));
    assert_stopped_cleanly(
        &r,
        &[
            "observer `panicking`",
            &lib,
            "panicked: deliberate test panic in an observer",
        ],
    );
}

#[test]
fn nan_and_out_of_range_probabilities_stop_the_run_naming_the_rule() {
    let libs = libs();
    let lib = libs.doubles.display().to_string();
    let cases = [
        (
            "death: NaN, division: 0.1",
            "death probability NaN outside [0, 1]",
        ),
        (
            "death: 0.0, division: 1.5",
            "division probability 1.5 outside [0, 1]",
        ),
        (
            "death: -0.1, division: 0.0",
            "death probability -0.1 outside [0, 1]",
        ),
    ];
    for (config, message) in cases {
        let r = run(&scenario(&dylib_fate(&libs.doubles, "invalid", config), "", ""));
        assert_stopped_cleanly(&r, &["fate rule `invalid`", &lib, message]);
        // The first cycle is at acceptance 30; nothing was marked.
        let s = summary(&r);
        assert_eq!(s["acceptances"], 30, "{s}");
        assert_eq!(s["observers"]["population"]["deaths"], 0.0);
    }
}

/// The engine checks every rule, built-in or not: a statically linked rule
/// that returns NaN stops the run with `PluginFailed` and a message.
#[test]
fn the_engine_rejects_invalid_probabilities_of_any_rule() {
    use tessera_core::cell::Mechanics;
    use tessera_core::engine::{MonteCarloConfig, MoveScheme};
    use tessera_core::fate::{
        FateConfig, FateContext, FateProbabilities, FateRule, FateSetup, ReferenceMeans,
    };
    use tessera_core::run::{RunConfig, RunSink, Sample, StopReason};

    struct Nan;
    impl FateRule for Nan {
        fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
            let bad = ctx.now >= 40 && ctx.cell.id == 3;
            FateProbabilities {
                death: 0.0,
                division: if bad { f64::NAN } else { 0.0 },
            }
        }
    }
    struct Null;
    impl RunSink for Null {
        type Error = ();
        fn sample(&mut self, _: &Sample, _: &[f64]) -> Result<(), ()> {
            Ok(())
        }
    }
    let mech = Mechanics {
        stiffness: 1.0,
        adhesion: 24.0,
        pressure: 1.0,
    };
    let mc = MonteCarloConfig {
        temperature: 10.0,
        scheme: MoveScheme::Collective { fraction: 0.05 },
        mean_step: 0.5,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    let mut e = tessera_plugins::random_box_engine(40, 60.0, mech, mc, 2).unwrap();
    let means = ReferenceMeans::of(e.tessellation());
    let config = FateConfig {
        cycle: 20,
        ..FateConfig::default()
    };
    e.set_fate(FateSetup {
        rule: Box::new(Nan),
        config,
        means,
    })
    .unwrap();
    let cfg = RunConfig {
        max_iterations: 10_000,
        max_acceptances: None,
        convergence: None,
        sample_every: 100,
    };
    let report = tessera_core::run::run(&mut e, &mut [], &cfg, &mut Null).unwrap();
    assert_eq!(report.reason, StopReason::PluginFailed);
    let msg = report.failure.unwrap();
    assert!(
        msg.starts_with("fate rule returned division probability NaN outside [0, 1] (cell 3, acceptance 40)"),
        "{msg}"
    );
    assert_eq!(e.stats().accepted, 40);
}

// ---------------------------------------------------------------------------
// Interface version 2 (issue 21)
// ---------------------------------------------------------------------------

fn path_of(p: &Path) -> String {
    p.display().to_string()
}

/// One column of `timeseries.csv`.
fn column(r: &Run, name: &str) -> Vec<f64> {
    let csv = String::from_utf8(read(r, "timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

fn sha256sum(p: &Path) -> String {
    let o = Command::new("sha256sum")
        .arg(p)
        .output()
        .expect("sha256sum (coreutils)");
    assert!(o.status.success(), "{}", text(&o));
    String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .next()
        .unwrap()
        .to_string()
}

/// A version-1 plugin (the frozen build of tests/fixtures/plugin-v1) loads
/// and runs exactly as the version-2 build of the same rule.
#[test]
fn a_version_1_plugin_still_loads_and_runs_bit_for_bit() {
    let libs = libs();
    let observers = |lib: &Path| format!(", plugin(path: {:?}, name: \"mean_age\")", path_of(lib));
    let v1 = run(&scenario(
        &dylib_fate(&libs.v1_clock, "clock", CLOCK_CONFIG),
        "",
        &observers(&libs.v1_clock),
    ));
    let v2 = run(&scenario(
        &dylib_fate(&libs.clock, "clock", CLOCK_CONFIG),
        "",
        &observers(&libs.clock),
    ));
    for r in [&v1, &v2] {
        assert!(r.output.status.success(), "{}", text(&r.output));
    }
    assert!(
        summary(&v2)["observers"]["population"]["deaths"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert!(read(&v1, "final.state.json") == read(&v2, "final.state.json"));
    assert!(read(&v1, "timeseries.csv") == read(&v2, "timeseries.csv"));
    let versions: Vec<u64> = [&v1, &v2]
        .iter()
        .map(|r| summary(r)["plugins"][0]["interface_version"].as_u64().unwrap())
        .collect();
    assert_eq!(versions, [1, 2]);
}

/// The contact inhibition example: a rule that reads the neighbour count
/// through interface 2, its observer, and its shipped scenario.
#[test]
fn contact_inhibition_reads_the_neighbour_count() {
    let libs = libs();
    let rule = |max: u32| {
        dylib_fate(
            &libs.contact,
            "contact_inhibition",
            &format!("max_neighbours: {max}, division: 0.3"),
        )
    };
    let observer = format!(
        ", plugin(path: {:?}, name: \"neighbour_count\")",
        path_of(&libs.contact)
    );
    // Every cell has at least one neighbouring cell: with max_neighbours 1 none may divide.
    let none = run(&scenario(&rule(1), "", &observer));
    let some = run(&scenario(&rule(100), "", &observer));
    for r in [&none, &some] {
        assert!(r.output.status.success(), "{}", text(&r.output));
    }
    let divisions = |r: &Run| {
        summary(r)["observers"]["population"]["divisions"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(divisions(&none), 0.0);
    assert!(divisions(&some) > 0.0);
    // A finite planar graph has mean degree below 6 (E ≤ 3V − 6); some cells, not all, touch the wall.
    for (m, w) in column(&some, "mean_neighbours")
        .iter()
        .zip(column(&some, "wall_share"))
    {
        assert!(*m > 3.0 && *m < 6.0, "mean neighbour count {m}");
        assert!(w > 0.0 && w < 1.0, "wall share {w}");
    }
    // The shipped scenario validates with the built library.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("plugins/contact_inhibition");
    let text = std::fs::read_to_string(dir.join("scenario.ron"))
        .unwrap()
        .replace(
            "../../target/release/libcontact_inhibition.so",
            &path_of(&libs.contact),
        );
    let (code, err, _) = validate(&text);
    assert_eq!(code, 0, "{err}");
}

/// The resolved scenario and summary.json record the library's SHA-256
/// and the plugin's config with its defaults, also when `config` is left out.
#[test]
fn runs_record_the_library_hash_and_the_resolved_config() {
    let libs = libs();
    let fate = format!(
        "plugin(path: {:?}, name: \"contact_inhibition\")",
        path_of(&libs.contact)
    );
    let r = run(&scenario(&fate, "", ""));
    assert!(r.output.status.success(), "{}", text(&r.output));
    let sha = sha256sum(&libs.contact);
    let resolved = String::from_utf8(read(&r, "scenario.resolved.ron")).unwrap();
    assert!(
        resolved.contains(&format!("sha256: Some(\"{sha}\")")),
        "{resolved}"
    );
    let config = "(max_neighbours: 6, division: 0.1, death: 0.5, small: 0.5, mean: current)";
    assert!(resolved.contains(config), "{resolved}");
    let s = summary(&r);
    let p = &s["plugins"][0];
    assert_eq!(p["field"], "fate");
    assert_eq!(p["sha256"], sha.as_str());
    assert_eq!(p["config"], config);
    assert_eq!(p["interface_version"], 2);
    // `tessera plugins --library` lists the same defaults.
    let o = tessera(&["plugins", "--library", &path_of(&libs.contact)]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("contact_inhibition") && t.contains("neighbour_count"),
        "{t}"
    );
    assert!(t.contains("max_neighbours") && t.contains(&sha), "{t}");
}

/// Config errors name the plugin's own field and say what was expected.
#[test]
fn config_errors_name_the_field_and_the_expected_kind() {
    let libs = libs();
    let fate = dylib_fate(
        &libs.contact,
        "contact_inhibition",
        "max_neighbours: 6.5, mean: median, death: 2",
    );
    let (code, err, _) = validate(&scenario(&fate, "", ""));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("3 problems"), "{err}");
    assert!(err.contains("fate.config.max_neighbours"), "{err}");
    assert!(
        err.contains("`max_neighbours` is `6.5`: expected a whole number"),
        "{err}"
    );
    assert!(
        err.contains("fate.config.mean") && err.contains("relaxed"),
        "{err}"
    );
    assert!(err.contains("fate.config.death"), "{err}");
    assert!(!err.contains("Expected comma"), "{err}");
}

/// Load errors are short and say what to do.
#[test]
fn load_errors_are_short_and_say_what_to_do() {
    let libs = libs();
    let dir = tempfile::tempdir().unwrap();
    // A missing library: the resolved absolute path and a build hint.
    let file = dir.path().join("s.ron");
    std::fs::write(
        &file,
        scenario("plugin(path: \"nowhere/libmy_rule.so\", name: \"x\")", "", ""),
    )
    .unwrap();
    let o = tessera(&["validate", &path_of(&file)]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    let abs = dir.path().canonicalize().unwrap().join("nowhere/libmy_rule.so");
    assert!(
        err.contains(&format!("{}: no such plugin library", abs.display())),
        "{err}"
    );
    assert!(err.contains("cargo build --release"), "{err}");
    // Not a library: the dynamic loader's own reason.
    let fake = dir.path().join("libfake.so");
    std::fs::write(&fake, "this is a text file, not a library\n").unwrap();
    for f in [fake.clone(), PathBuf::from("/bin/ls")] {
        let (code, err, _) = validate(&scenario(&dylib_fate(&f, "clock", ""), "", ""));
        assert_eq!(code, 2, "{err}");
        let reason = err
            .split("not a shared library: ")
            .nth(1)
            .unwrap_or_else(|| panic!("{err}"));
        assert!(
            reason.trim().len() > "dlopen failed".len() && !reason.trim().starts_with("dlopen failed\n"),
            "{err}"
        );
    }
    // A layout mismatch: one short line naming the field, and what to do.
    let (code, err, _) = validate(&scenario(&dylib_fate(&libs.wrong_layout, "clock", ""), "", ""));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.len() < 1500 && err.lines().count() <= 4,
        "{} bytes:\n{err}",
        err.len()
    );
    assert!(err.contains("type `TesseraPlugin`"), "{err}");
    assert!(err.contains("rebuild your plugin against tessera-abi"), "{err}");
}

/// A panic is reported once, with where it happened, and no colour codes
/// reach a standard error that is not a terminal.
#[test]
fn a_panic_is_reported_once_without_colour_codes() {
    let libs = libs();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.ron");
    std::fs::write(
        &file,
        scenario(&dylib_fate(&libs.doubles, "panicking", "at: 300"), "", ""),
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["run", &path_of(&file), "--out", &path_of(&dir.path().join("run"))])
        .env_remove("RUST_LOG")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.matches("deliberate test panic").count(), 1, "{err}");
    assert!(err.contains("doubles.rs:"), "{err}");
    assert!(!err.contains('\u{1b}'), "{err:?}");
}

/// A library observer that declares `TERM_ENERGIES` gets every cell's
/// per-term energies (they sum to the total energy); one that does not gets none.
#[test]
fn library_observers_get_the_quantities_they_declare() {
    let libs = libs();
    let obs = |declare: bool| {
        format!(
            ", plugin(path: {:?}, name: \"term_energy_sum\", config: (declare: {declare}))",
            path_of(&libs.doubles)
        )
    };
    let fate = dylib_fate(&libs.clock, "clock", CLOCK_CONFIG);
    let yes = run(&scenario(&fate, "", &obs(true)));
    let no = run(&scenario(&fate, "", &obs(false)));
    for r in [&yes, &no] {
        assert!(r.output.status.success(), "{}", text(&r.output));
    }
    // Summation order differs (per cell then per term, vs. the engine's running total): 1e-9 relative.
    for (sum, energy) in column(&yes, "term_energy_sum").iter().zip(column(&yes, "energy")) {
        assert!((sum - energy).abs() <= 1e-9 * energy.abs(), "{sum} vs {energy}");
    }
    assert!(column(&no, "term_energy_sum").iter().all(|s| *s == 0.0));
    // Declaring a quantity does not change the dynamics.
    assert!(read(&yes, "final.state.json") == read(&no, "final.state.json"));
}

/// A run stopped by a plugin keeps its checkpoint (with the state of a
/// library observer); `resume` refuses until the library is fixed and the
/// user accepts it, then continues from the checkpoint bit for bit as a
/// run with the fixed library from the start.
#[test]
fn a_run_stopped_by_a_plugin_resumes_with_the_fixed_library() {
    let libs = libs();
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("librule.so");
    let text_with = |lib: &Path| {
        scenario(
            &dylib_fate(lib, "panicking", "at: 1500"),
            "",
            &format!(", plugin(path: {:?}, name: \"mean_age\")", path_of(lib)),
        )
        .replace(
            "pictures: false)",
            "pictures: false, checkpoint_every: 200, checkpoint_after_seconds: 0)",
        )
    };
    // The reference: the fixed library from the start.
    std::fs::copy(&libs.doubles_fixed, &lib).unwrap();
    let reference = run(&text_with(&lib));
    assert!(reference.output.status.success(), "{}", text(&reference.output));
    // The broken library stops the run.
    std::fs::copy(&libs.doubles, &lib).unwrap();
    let broken = run(&text_with(&lib));
    assert_eq!(broken.output.status.code(), Some(1), "{}", text(&broken.output));
    assert_eq!(summary(&broken)["stop_reason"], "plugin_failed");
    assert!(
        broken.out.join("checkpoint.bin").exists(),
        "the checkpoint was not kept"
    );
    let out = path_of(&broken.out);
    // Unchanged library: refused, saying what to do.
    let o = tessera(&["resume", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--accept-changed-plugin"), "{}", text(&o));
    // Fixed, but not accepted: refused, naming the change.
    std::fs::copy(&libs.doubles_fixed, &lib).unwrap();
    let o = tessera(&["resume", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("changed"), "{}", text(&o));
    // Accepted: it continues from the checkpoint and ends as the reference did.
    let o = tessera(&["resume", "--accept-changed-plugin", &out]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(read(&broken, "final.state.json") == read(&reference, "final.state.json"));
    assert!(read(&broken, "timeseries.csv") == read(&reference, "timeseries.csv"));
    let s = summary(&broken);
    assert_eq!(s["stop_reason"], summary(&reference)["stop_reason"]);
    let change = &s["plugin_changes"][0];
    assert_eq!(change["sha256_before"], sha256sum(&libs.doubles).as_str());
    assert_eq!(change["sha256_after"], sha256sum(&libs.doubles_fixed).as_str());
    assert!(change["from_acceptance"].as_u64().unwrap() > 0, "{change}");
    assert_eq!(
        s["observers"]["mean_age"],
        summary(&reference)["observers"]["mean_age"]
    );
}

/// `tessera new-plugin` writes a crate outside the tree that builds against
/// this checkout, passes its own tests, and runs with its scenario, for each
/// kind of model (fate rule, energy term, observer).
/// Cargo options for a crate outside this workspace that is built in this
/// workspace's target directory: its registry dependencies get the
/// optimisation this workspace gives them (`[profile.dev.package."*"]` and
/// `[profile.dev.package.syn]` in the root `Cargo.toml`), so they are the
/// same artifacts, compiled once, and not again at the outside crate's own
/// default. A user's build compiles them at its own profile; nothing in the
/// crate depends on it.
const SHARED_DEPENDENCIES: [&str; 4] = [
    "--config",
    "profile.dev.package.\"*\".opt-level=2",
    "--config",
    "profile.dev.package.syn.opt-level=0",
];

#[test]
fn new_plugin_scaffold_builds_and_runs_outside_the_tree() {
    let manifest = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml")).unwrap();
    for table in [
        "[profile.dev.package.\"*\"]\nopt-level = 2\n",
        "[profile.dev.package.syn]\nopt-level = 0\n",
    ] {
        assert!(
            manifest.contains(table),
            "SHARED_DEPENDENCIES no longer matches the root Cargo.toml's {table}"
        );
    }
    let libs = libs();
    let dir = tempfile::tempdir().unwrap();
    for (kind, name, field) in [
        ("fate", "my_rule", "fate"),
        ("energy", "my_energy", "energy[3]"),
        ("observer", "my_observer", "observers[1]"),
    ] {
        let krate = dir.path().join(name);
        let o = tessera(&["new-plugin", name, "--kind", kind, "--dir", &path_of(&krate)]);
        assert!(o.status.success(), "{kind}: {}", text(&o));
        // The same dependency versions as this checkout, and its target directory, so
        // nothing is downloaded or compiled twice.
        std::fs::copy(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.lock"),
            krate.join("Cargo.lock"),
        )
        .unwrap();
        let cargo = |args: &[&str]| {
            let o = Command::new(env!("CARGO"))
                .args(args)
                .args(SHARED_DEPENDENCIES)
                .arg("--target-dir")
                .arg(&libs.target_dir)
                .current_dir(&krate)
                .output()
                .unwrap();
            assert!(o.status.success(), "{kind}: cargo {args:?}: {}", text(&o));
        };
        cargo(&["build", "--quiet", "--lib"]);
        cargo(&["test", "--quiet"]);
        let built = libs.target_dir.join(format!("debug/lib{name}.so"));
        std::fs::create_dir_all(krate.join("target/release")).unwrap();
        std::fs::copy(&built, krate.join(format!("target/release/lib{name}.so"))).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
            .args(["run", "scenario.ron", "--out", "runs/one", "--iterations", "3000"])
            .current_dir(&krate)
            .env("RUST_LOG", "off")
            .output()
            .unwrap();
        assert!(o.status.success(), "{kind}: {}", text(&o));
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(krate.join("runs/one/summary.json")).unwrap()).unwrap();
        assert_eq!(s["plugins"][0]["name"], name, "{kind}: {s}");
        assert_eq!(s["plugins"][0]["field"], field, "{kind}: {s}");
    }
}

/// `tessera-abi` is depended on from outside this workspace, so a copy of it
/// alone must package (no inherited manifest fields, no path dependencies,
/// the files its manifest names, such as the README, exist) and build.
#[test]
fn the_interface_crate_packages_and_builds_on_its_own() {
    let libs = libs();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("tessera-abi");
    fn copy_tree(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let p = e.unwrap().path();
            let dest = to.join(p.file_name().unwrap());
            if p.is_dir() {
                copy_tree(&p, &dest);
            } else {
                std::fs::copy(&p, &dest).unwrap();
            }
        }
    }
    copy_tree(&root.join("abi/src"), &copy.join("src"));
    for f in ["Cargo.toml", "README.md"] {
        std::fs::copy(root.join("abi").join(f), copy.join(f)).unwrap_or_else(|e| panic!("abi/{f}: {e}"));
    }
    // The workspace's lock file: the same dependency versions, nothing downloaded.
    std::fs::copy(root.join("Cargo.lock"), copy.join("Cargo.lock")).unwrap();
    for args in [
        &["package", "--offline", "--allow-dirty", "--no-verify", "--quiet"][..],
        &["build", "--offline", "--quiet"][..],
    ] {
        let o = Command::new(env!("CARGO"))
            .args(args)
            .args(SHARED_DEPENDENCIES)
            .arg("--target-dir")
            .arg(&libs.target_dir)
            .current_dir(&copy)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "cargo {args:?} in a copy of abi/: {}",
            text(&o)
        );
    }
}

/// A library rule and a library observer see what built-in rules see: the
/// rule checks each cell's view (perimeter = shared edges + wall edges, age,
/// position and centroid in the box, distinct neighbours, the type's
/// mechanics; an error would stop the run naming the cell), and the
/// observer's sums meet identities known independently: the cells tile the
/// 90 × 90 µm box (Σ A = 8 100 µm², Σ A·centroid = 8 100 · (45, 45), Σ wall
/// = 360 µm), neighbours are symmetric, and at the end the positions, fate
/// states and pressures equal the state file's.
#[test]
fn library_views_hold_what_the_engine_holds() {
    let libs = libs();
    let config = "size: 90.0, stiffness: 1.0, adhesion: 24.0, pressure: 1.0";
    let obs = format!(
        ", plugin(path: {:?}, name: \"view_sums\")",
        path_of(&libs.doubles)
    );
    let r = run(&scenario(
        &dylib_fate(&libs.doubles, "checks_view", config),
        "",
        &obs,
    ));
    assert!(r.output.status.success(), "{}", text(&r.output));
    let s = summary(&r);
    assert!(
        s["observers"]["population"]["deaths"].as_f64().unwrap() > 5.0,
        "{s}"
    );
    let col = |k: &str| column(&r, k);
    let close =
        |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{what}: {a} vs {b}");
    for i in 0..col("v_area").len() {
        close(col("v_area")[i], 8100.0, "Σ A");
        close(col("v_area_cx")[i], 8100.0 * 45.0, "Σ A·cx");
        close(col("v_area_cy")[i], 8100.0 * 45.0, "Σ A·cy");
        close(col("v_wall")[i], 360.0, "Σ wall");
        close(col("v_perimeter_gap")[i], 0.0, "Σ P − shared − wall");
        assert_eq!(col("v_neighbour_asym")[i], 0.0, "neighbours are symmetric");
        close(col("v_shared_asym")[i], 0.0, "shared lengths are symmetric");
        close(col("v_mean_area_gap")[i], 0.0, "mean area");
        assert_eq!(col("v_age_gap")[i], 0.0, "age = now − birth");
    }
    // The last sample is the end of the run, which the state file holds.
    assert_eq!(
        *col("iteration").last().unwrap(),
        s["iterations"].as_f64().unwrap()
    );
    let state: serde_json::Value = serde_json::from_slice(&read(&r, "final.state.json")).unwrap();
    let cells = state["cells"].as_array().unwrap();
    let sum = |f: &dyn Fn(&serde_json::Value) -> f64| cells.iter().map(f).sum::<f64>();
    let last = |k: &str| *col(k).last().unwrap();
    close(last("v_x"), sum(&|c| c["x"].as_f64().unwrap()), "Σ x");
    close(last("v_y"), sum(&|c| c["y"].as_f64().unwrap()), "Σ y");
    close(
        last("v_pressure"),
        sum(&|c| c["pressure"].as_f64().unwrap()),
        "Σ λ",
    );
    for (k, fate) in [
        ("v_dying", "dying"),
        ("v_dividing", "dividing"),
        ("v_protected", "protected"),
    ] {
        assert_eq!(
            last(k),
            sum(&|c| (c["fate"] == fate) as u8 as f64),
            "{fate} cells"
        );
    }
}
