//! Checkpoint and resume.
//!
//! 1. In process: for scenarios that together use every built-in observer
//!    and boundary, a checkpoint taken mid-run is encoded, decoded and
//!    restored into an engine freshly built from the scenario; the continued
//!    run must give the uninterrupted run's time-series rows, summary and
//!    final state bit for bit.
//! 2. Real processes: `tessera run` is killed with SIGKILL at random moments
//!    (seeded), `tessera resume` continues it (and is itself killed), and the
//!    finished run directory must be byte-identical to an uninterrupted one;
//!    with the default spade tessellation and with the kinetic one (and
//!    sweep picks).
//! 3. Bad checkpoints are errors, never panics.

use crate::run_dirs;
use run_dirs::files_of;
use std::collections::BTreeSet;
use std::convert::Infallible;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use tessera_core::checkpoint::{Checkpoint, PluginState};
use tessera_core::engine::Engine;
use tessera_core::observer::Observer;
use tessera_core::registry::PluginKind;
use tessera_core::run::{
    make_checkpoint, restore_checkpoint, run_from, LoopState, RunConfig, RunSink, Sample,
};
use tessera_scenario::{attach_fate, load_str, Loaded, Overrides};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tessera-checkpoint-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn load(text: &str, dir: &Path) -> Loaded {
    load_str(
        text,
        Path::new("checkpoint-test.ron"),
        dir,
        &Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

struct Built {
    engine: Engine,
    observers: Vec<Box<dyn Observer>>,
    names: Vec<String>,
    config: RunConfig,
}

fn build(text: &str, dir: &Path) -> Built {
    let l = load(text, dir);
    let mut engine = Engine::new(l.setup).unwrap();
    attach_fate(
        &mut engine,
        l.fate,
        l.fate_is_none,
        l.fate_cycle,
        l.reference_means,
    )
    .unwrap();
    Built {
        engine,
        observers: l.observers,
        names: l.observer_names,
        config: l.run_config,
    }
}

/// Records rows as bit patterns and keeps the encoded checkpoint of the
/// `take`-th checkpoint call (1-based; 0: none).
struct Recorder {
    rows: Vec<Vec<u64>>,
    every: u64,
    take: usize,
    calls: usize,
    saved: Option<(Vec<u8>, usize)>,
}

impl Recorder {
    fn new(every: u64, take: usize) -> Self {
        Recorder {
            rows: Vec::new(),
            every,
            take,
            calls: 0,
            saved: None,
        }
    }
}

impl RunSink for Recorder {
    type Error = Infallible;
    fn sample(&mut self, s: &Sample, observed: &[f64]) -> Result<(), Infallible> {
        let row = s.values().iter().chain(observed).map(|v| v.to_bits()).collect();
        self.rows.push(row);
        Ok(())
    }
    fn checkpoint_every(&self) -> Option<u64> {
        Some(self.every)
    }
    fn checkpoint(&mut self, e: &Engine, o: &[Box<dyn Observer>], st: &LoopState) -> Result<(), Infallible> {
        self.calls += 1;
        if self.calls == self.take {
            let cp = make_checkpoint(e, o, st, PluginState::default()).unwrap();
            self.saved = Some((cp.to_bytes().unwrap(), self.rows.len()));
        }
        Ok(())
    }
}

fn finished(b: &Built, name: &str) -> String {
    let summary = tessera_report::summarize(
        &b.engine,
        &b.observers,
        &b.names,
        name,
        1,
        tessera_core::run::StopReason::MaxIterations,
    );
    format!(
        "{}\n{}",
        serde_json::to_string(&summary).unwrap(),
        tessera_report::state_json(&b.engine)
    )
}

/// Uninterrupted run against checkpoint at call `take` + restore + continue.
fn round_trip(text: &str, dir: &Path, every: u64, take: usize) -> Vec<String> {
    let mut whole = build(text, dir);
    let mut rec = Recorder::new(every, take);
    let cfg = whole.config;
    run_from(&mut whole.engine, &mut whole.observers, &cfg, &mut rec, None).unwrap();
    let (bytes, rows_before) = rec.saved.clone().expect("the run reached the checkpoint");
    assert!(
        rows_before > 1 && rows_before < rec.rows.len(),
        "checkpoint mid-run"
    );

    let mut cont = build(text, dir);
    let cp = Checkpoint::from_bytes(&bytes).unwrap();
    let state = restore_checkpoint(&mut cont.engine, &mut cont.observers, cp).unwrap();
    let mut rec2 = Recorder::new(every, 0);
    run_from(
        &mut cont.engine,
        &mut cont.observers,
        &cfg,
        &mut rec2,
        Some(state),
    )
    .unwrap();
    assert_eq!(
        rec2.rows,
        rec.rows[rows_before..],
        "time-series rows after the checkpoint"
    );
    assert_eq!(
        finished(&cont, "x"),
        finished(&whole, "x"),
        "summary and final state"
    );
    let l = load(text, dir);
    l.observer_names
        .iter()
        .cloned()
        .chain([l.resolved.boundary.name.clone()])
        .collect()
}

const MECH: &str = r#""epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0)"#;
const ENERGY: &str = r#"energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")]"#;

fn box_scenario(extra_observers: &str) -> String {
    format!(
        r#"Scenario(
    name: "ck_box", seed: 3,
    boundary: (name: "box_walls", params: (width: 60.0, height: 60.0)),
    cell_types: {{ {MECH} }},
    initial: Random(count: 36, cell_type: "epithelial"),
    {ENERGY},
    fate: (name: "area", params: (p: 0.3)),
    fate_cycle: (cycle: 150, transition: 15),
    observers: [(name: "population"), (name: "speed", params: (interval: 50)), (name: "msd"),
                (name: "shape_statistics"){extra_observers}],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: 6000),
    output: (sample_every: 100),
)"#
    )
}

#[test]
fn every_builtin_observer_and_boundary_resumes_bit_for_bit() {
    let dir = tmp("inproc");
    let mut covered = BTreeSet::new();
    // Box walls, fate events (deaths, divisions), MSD, speed, population,
    // shapes; per-term energies and centroid MSD and speed (recomputed on restore).
    covered.extend(round_trip(
        &box_scenario(
            r#", (name: "energy_terms"),
                (name: "msd", params: (window_length: 2000, interval: 50, lags: 6, position: centroid)),
                (name: "speed", params: (interval: 50, position: centroid))"#,
        ),
        &dir,
        400,
        4,
    ));

    // A state to start the channel and sorting tissues from.
    let mut b = build(&box_scenario(""), &dir);
    let mut rec = Recorder::new(0, 0);
    let cfg = b.config;
    run_from(&mut b.engine, &mut b.observers, &cfg, &mut rec, None).unwrap();
    std::fs::write(dir.join("box.state.json"), tessera_report::state_json(&b.engine)).unwrap();

    // The compressing wall and its observer.
    let compression = format!(
        r#"Scenario(
    name: "ck_wall", seed: 4,
    boundary: (name: "compressing_wall", params: (width: 60.0, height: 60.0, rate: 20.0, max_strain: 0.5)),
    cell_types: {{ {MECH} }},
    initial: Random(count: 36, cell_type: "epithelial"),
    {ENERGY},
    fate: (name: "random", params: (p: 0.2)),
    fate_cycle: (cycle: 200, transition: 10),
    observers: [(name: "compression"), (name: "population")],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: 4000),
    output: (sample_every: 100),
)"#
    );
    covered.extend(round_trip(&compression, &dir, 300, 3));

    // The channel with phantom cells.
    let channel = format!(
        r#"Scenario(
    name: "ck_channel", seed: 5,
    boundary: (name: "channel", params: (width: 60.0, height: 60.0, width_fraction: 0.33, length: 30.0)),
    cell_types: {{ {MECH}, "phantom": (stiffness: 0.0, adhesion: 0.0, pressure: -1.0, phantom: true) }},
    initial: FromState(path: "box.state.json", phantoms: (cell_type: "phantom")),
    {ENERGY},
    fate: (name: "perimeter", params: (p: 0.3)),
    fate_cycle: (cycle: 200, transition: 10),
    observers: [(name: "channel_invasion", params: (mouth_x: 60.0)), (name: "speed", params: (interval: 50))],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: 4000),
    output: (sample_every: 100),
)"#
    );
    covered.extend(round_trip(&channel, &dir, 300, 3));

    // Two types and the sorting observer.
    let sorting = format!(
        r#"Scenario(
    name: "ck_sorting", seed: 6,
    boundary: (name: "box_walls", params: (width: 60.0, height: 60.0)),
    cell_types: {{ "stiff": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0),
                   "soft": (stiffness: 0.5, adhesion: 24.0, pressure: 1.0) }},
    initial: FromState(path: "box.state.json", types: Mixed(first: "stiff", second: "soft", fraction: 0.5)),
    {ENERGY},
    fate: (name: "shape", params: (p: 0.3)),
    fate_cycle: (cycle: 200, transition: 10),
    observers: [(name: "sorting")],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: 4000),
    output: (sample_every: 100),
)"#
    );
    covered.extend(round_trip(&sorting, &dir, 300, 3));

    // A new observer or boundary must be added to one of these scenarios.
    let registry = tessera_plugins::builtin_registry();
    let missing: Vec<String> = registry
        .all()
        .into_iter()
        .filter(|(k, _)| matches!(k, PluginKind::Observer | PluginKind::Boundary))
        .map(|(_, info)| info.name.to_string())
        .filter(|n| !covered.contains(n))
        .collect();
    assert!(
        missing.is_empty(),
        "not covered by a checkpoint round trip: {missing:?}"
    );
}

#[test]
fn bad_checkpoints_are_errors() {
    let dir = tmp("bad");
    let mut b = build(&box_scenario(""), &dir);
    let mut rec = Recorder::new(200, 2);
    let cfg = b.config;
    run_from(&mut b.engine, &mut b.observers, &cfg, &mut rec, None).unwrap();
    let (bytes, _) = rec.saved.unwrap();
    assert!(Checkpoint::from_bytes(&bytes).is_ok());
    for cut in [0, 5, 12, 20, bytes.len() / 2, bytes.len() - 1] {
        assert!(
            Checkpoint::from_bytes(&bytes[..cut]).is_err(),
            "truncated at {cut}"
        );
    }
    let mut rng = tessera_core::rng_from_seed(9);
    for _ in 0..200 {
        use rand::RngExt;
        let mut m = bytes.clone();
        let i = rng.random_range(0..m.len());
        m[i] ^= 1 << rng.random_range(0..8);
        assert!(Checkpoint::from_bytes(&m).is_err(), "flipped a bit at {i}");
    }
    let mut other = bytes.clone();
    other[8] = 99; // the version
    let e = Checkpoint::from_bytes(&other).unwrap_err().to_string();
    assert!(e.contains("version 99"), "{e}");

    // A checkpoint of one scenario does not go into an engine of another.
    let cp = Checkpoint::from_bytes(&bytes).unwrap();
    let two_types = box_scenario("").replace(
        MECH,
        r#""epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0), "other": (stiffness: 1.0, adhesion: 1.0, pressure: 1.0)"#,
    );
    let mut c = build(&two_types, &dir);
    let e = restore_checkpoint(&mut c.engine, &mut c.observers, cp)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cell types"), "{e}");
}

// ---------------------------------------------------------------------------
// Real processes and SIGKILL.
// ---------------------------------------------------------------------------

fn tessera() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tessera"))
}

/// What a reader sees in a run directory at any moment: whole files, and a
/// time series of whole rows.
fn assert_readable(dir: &Path, columns: usize) {
    for (name, bytes) in files_of(dir) {
        if name.starts_with('.') && name.ends_with(".tmp") {
            continue; // a write the kill interrupted; the named file is untouched
        }
        let text = String::from_utf8_lossy(&bytes);
        match name.as_str() {
            "timeseries.csv" => {
                assert!(text.is_empty() || text.ends_with('\n'), "torn last row");
                for line in text.lines() {
                    assert_eq!(line.split(',').count(), columns, "row {line:?}");
                }
            }
            "resume.json" | "summary.json" | "final.state.json" => {
                serde_json::from_str::<serde_json::Value>(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            n if n.ends_with(".svg") => assert!(text.trim_end().ends_with("</svg>"), "{name} torn"),
            _ => {}
        }
    }
}

#[test]
fn kill_9_at_random_moments_then_resume_is_bit_identical() {
    let dir = kill_9_and_resume("kill", "monte_carlo: (temperature: 10.0)", &[2026, 7, 42]);
    // A finished run has nothing to resume; a directory that is no run is refused.
    let again = tessera().arg("resume").arg(dir.join("b42")).output().unwrap();
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("finished"));
    let none = tessera().arg("resume").arg(&dir).output().unwrap();
    assert_eq!(none.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&none.stderr).contains("not a run directory"));
}

/// The same with the kinetic tessellation and sweep picks
/// (`monte_carlo.tessellation: kinetic, pick: sweep`): the checkpoint holds
/// the kinetic mesh and the sweep cursor, and `tessera resume` rebuilds the
/// engine from `scenario.resolved.ron`, which names both.
#[test]
fn kill_9_then_resume_a_kinetic_run_is_bit_identical() {
    let dir = kill_9_and_resume(
        "kill_kinetic",
        "monte_carlo: (temperature: 10.0, tessellation: kinetic, pick: sweep)",
        &[5, 11],
    );
    let resolved = std::fs::read_to_string(dir.join("a/scenario.resolved.ron")).unwrap();
    assert!(
        resolved.contains("pick: sweep") && resolved.contains("tessellation: kinetic"),
        "{resolved}"
    );
}

/// Runs the box scenario (with `monte_carlo` in place of its own) to the
/// end in `DIR/a`, then for each seed in `DIR/b<seed>` kills `tessera run`
/// and each `tessera resume` with SIGKILL at seeded random moments, resumes
/// to the end and asserts that the directory is byte-identical to `a`.
/// Returns DIR.
fn kill_9_and_resume(name: &str, monte_carlo: &str, seeds: &[u64]) -> PathBuf {
    let dir = tmp(name);
    let scenario = dir.join("kill.ron");
    // ~4 s in a test build; checkpoints every 400 acceptances, from the start.
    let text = box_scenario("")
        .replace("name: \"ck_box\"", "name: \"kill\"")
        .replace("monte_carlo: (temperature: 10.0)", monte_carlo)
        .replace("count: 36", "count: 64")
        .replace("width: 60.0, height: 60.0", "width: 80.0, height: 80.0")
        .replace("max_iterations: 6000", "max_iterations: 30000")
        .replace(
            "output: (sample_every: 100)",
            "output: (sample_every: 100, checkpoint_every: 400, checkpoint_after_seconds: 0.0)",
        );
    assert!(text.contains(monte_carlo), "{text}");
    std::fs::write(&scenario, &text).unwrap();

    let a = dir.join("a");
    let t0 = Instant::now();
    let st = tessera()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&a)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let whole = t0.elapsed();
    let reference = files_of(&a);
    let names: Vec<&str> = reference.iter().map(|(n, _)| n.as_str()).collect();
    assert!(
        !names.contains(&"checkpoint.bin") && !names.contains(&"resume.json"),
        "{names:?}"
    );
    let header = String::from_utf8_lossy(&reference.iter().find(|f| f.0 == "timeseries.csv").unwrap().1)
        .lines()
        .next()
        .unwrap()
        .to_string();
    let columns = header.split(',').count();

    // Kill the run, then each resume, at seeded random fractions of the
    // uninterrupted wall time: early (maybe before the first checkpoint),
    // mid-run and late.
    // Three series of kills, each from its own seed.
    for &seed in seeds {
        let b = dir.join(format!("b{seed}"));
        let mut rng = tessera_core::rng_from_seed(seed);
        let mut from_checkpoint = 0;
        let mut kills = 0;
        let mut finished = false;
        for attempt in 0..5 {
            use rand::RngExt;
            let had_checkpoint = b.join("checkpoint.bin").exists();
            let mut cmd = tessera();
            if attempt == 0 {
                cmd.arg("run").arg(&scenario).arg("--out").arg(&b);
            } else {
                cmd.arg("resume").arg(&b);
            }
            let mut child = cmd
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap();
            let f: f64 = rng.random_range(0.05..0.3);
            std::thread::sleep(Duration::from_secs_f64(whole.as_secs_f64() * f));
            let _ = child.kill(); // SIGKILL
            let status = child.wait().unwrap();
            if had_checkpoint {
                from_checkpoint += 1;
            }
            if status.success() {
                finished = true; // it ended before the kill
                break;
            }
            kills += 1;
            assert_readable(&b, columns);
        }
        if !finished {
            from_checkpoint += usize::from(b.join("checkpoint.bin").exists());
            let out = tessera().arg("resume").arg(&b).output().unwrap();
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        }
        assert!(kills >= 2, "only {kills} kills landed before the run finished");
        assert!(
            from_checkpoint >= 1,
            "no resume started from a checkpoint: the test did not exercise one"
        );
        let resumed = files_of(&b);
        let rnames: Vec<&str> = resumed.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(rnames, names, "the same files");
        for ((n, x), (_, y)) in reference.iter().zip(&resumed) {
            assert!(x == y, "{n} differs after kill -9 and resume");
        }
    }
    dir
}

/// Send `signal` (a `kill` name: TERM, INT) to a child process.
fn signal(child: &std::process::Child, signal: &str) {
    let st = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(st.success(), "kill -{signal} failed");
}

/// Wait (at most 60 s) until `path` exists.
fn wait_for(path: &Path) {
    let t0 = Instant::now();
    while !path.exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// SIGTERM (what Slurm sends at a time limit and on preemption): the run
/// writes a checkpoint at once and exits with the distinct code 75; a
/// resume gives the uninterrupted run's files bit for bit. While it runs,
/// the directory is locked: a second run with --force and a resume are
/// refused (exit 2), and without a terminal it prints plain progress lines.
#[test]
fn sigterm_checkpoints_exits_75_and_resume_is_bit_identical_and_the_dir_is_locked() {
    let dir = tmp("sigterm");
    let scenario = dir.join("term.ron");
    // Long enough that the signal lands mid-run; checkpoints are left at
    // their defaults (the first after 60 s: none), so the one the resume
    // starts from is the signal's.
    let text = box_scenario("")
        .replace("name: \"ck_box\"", "name: \"term\"")
        .replace("max_iterations: 6000", "max_iterations: 400000");
    std::fs::write(&scenario, &text).unwrap();
    let a = dir.join("a");
    let st = tessera()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&a)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let reference = files_of(&a);

    let b = dir.join("b");
    let child = tessera()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&b)
        .env("TESSERA_PROGRESS_SECONDS", "0.05")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(&b.join("resume.json"));
    // Two writers of one directory refuse each other.
    for args in [vec!["run", "--force", "--out"], vec!["resume"]] {
        let mut cmd = tessera();
        if args[0] == "run" {
            cmd.arg("run").arg(&scenario).arg("--force").arg("--out");
        } else {
            cmd.arg("resume");
        }
        let o = cmd.arg(&b).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("in use"), "{args:?}: {err}");
    }
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, "TERM");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(75), "{err}");
    assert!(
        err.contains("interrupted") && err.contains("checkpoint written"),
        "{err}"
    );
    // About every 0.05 s here (30 s by default): acceptances, hours, energy, rate, ETA.
    let line = err
        .lines()
        .find(|l| l.contains("acceptances/s"))
        .unwrap_or_else(|| panic!("{err}"));
    for part in ["acceptances,", " h, E ", "ETA"] {
        assert!(line.contains(part), "{line}");
    }
    assert!(b.join("checkpoint.bin").is_file() && b.join("resume.json").is_file());
    assert!(
        !b.join("summary.json").exists(),
        "an interrupted run writes no summary"
    );
    assert!(
        !b.join(".tessera.lock").exists(),
        "the lock is released and removed"
    );
    // The done marker says how the process ended (a batch system reads it).
    let done = |d: &Path| std::fs::read_to_string(d.join("done.json")).unwrap();
    assert_eq!(
        done(&b),
        "{\n  \"exit_code\": 75,\n  \"status\": \"interrupted\"\n}\n"
    );
    assert_eq!(
        done(&a),
        "{\n  \"exit_code\": 0,\n  \"status\": \"finished\"\n}\n"
    );
    let r = tessera().arg("resume").arg(&b).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(
        done(&b),
        done(&a),
        "the resume's marker replaces the interrupted one"
    );
    let resumed = files_of(&b);
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&resumed), names(&reference));
    for ((n, x), (_, y)) in reference.iter().zip(&resumed) {
        assert!(x == y, "{n} differs after SIGTERM and resume");
    }
}
