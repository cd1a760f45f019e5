//! The reuse rule (ARCHITECTURE.md, `tessera_runner::provenance`): a campaign
//! reuses a finished run directory only when it holds the run of the same
//! resolved scenario from the same start-state bytes, since the resolved
//! scenario names a start state by its path only (issue 22, point 4: a
//! regenerated state at the same path must be run again).
//!
//! 1. A finished run is reused when nothing changed; when the state file's
//!    bytes change at the same path it is run again, from the new bytes
//!    (its cells are the new state's, its files those of a fresh run from
//!    them); the Slurm path's `reusable` says the same.
//! 2. A directory written before start states were recorded is reused
//!    while its state file is not modified after it, and run again once it is.
//! 3. An interrupted run whose start state changed is not resumed
//!    (`tessera resume` refuses it) but run again.
//! 4. A run from a generated start records nothing and is reused as before.
//! 5. A finished campaign sweep point (its `report.json` written) is reused
//!    while its runs' start states hold; when one changes, the point's
//!    reproduction runs that run again and reuses the others.
//! 6. An interrupted run of another resolved scenario (an edit changed
//!    since it started) is not resumed, which would finish the old scenario,
//!    but run again under the new one; the Slurm path's task table drops its
//!    `resume.json` so that its task does the same, and keeps that of a run
//!    of the planned scenario.

use crate::relaxation::{load, scenario, states, tmp};
use crate::run_dirs::{assert_same_files, files_of};
use std::path::Path;
use tessera_campaign::one_run::{make, MakeOptions, RunStatus};
use tessera_runner::provenance::{self, StateDigest};

/// The area-rule state and the no-fate state: two contents for one path,
/// told apart by their number of cells ([`cells_of`]).
const AREA: &str = "homeostatic_area.state.json";
const NONE: &str = "homeostatic_none.state.json";

/// A short compression from the state file `state`, with no fate rule, so
/// that the run ends with the start state's cells.
fn text(initial: &str) -> String {
    let t = scenario("None", initial);
    let fate = r#"(name: "area", params: (p: 0.5, death_form: logistic))"#;
    assert!(t.contains(fate) && t.contains("Some(600)"));
    t.replace(fate, r#"(name: "none")"#)
        .replace("Some(600)", "Some(60)")
}

fn from_state(state: &Path) -> String {
    text(&format!("FromState(path: \"{}\")", state.display()))
}

fn put(state: &Path, shipped: &str) {
    std::fs::copy(states().join(shipped), state).unwrap();
}

fn run_in(t: &str, dir: &Path) -> RunStatus {
    let options = MakeOptions {
        reuse: true,
        ..Default::default()
    };
    make(load(t), dir, &options)
}

/// The number of cells of the shipped state `shipped`: how a run shows
/// which of the two states it started from.
fn cells_of(shipped: &str) -> u64 {
    tessera_scenario::read_state(&states().join(shipped))
        .unwrap()
        .cells
        .len() as u64
}

fn n_cells(dir: &Path) -> u64 {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    s["n_cells"].as_u64().unwrap()
}

/// A directory `name` with a state file holding the area state, the
/// scenario from it and the run directory to make.
struct Setup {
    dir: std::path::PathBuf,
    state: std::path::PathBuf,
    text: String,
    run: std::path::PathBuf,
}

fn setup(name: &str) -> Setup {
    // The runs show which state they started from by their N.
    assert_ne!(
        cells_of(AREA),
        cells_of(NONE),
        "the tests need {AREA} and {NONE} to differ in N"
    );
    let dir = tmp(name);
    let state = dir.join("start.state.json");
    put(&state, AREA);
    Setup {
        text: from_state(&state),
        run: dir.join("run"),
        state,
        dir,
    }
}

#[test]
fn a_finished_run_is_reused_only_from_the_same_start_state_bytes() {
    let Setup {
        dir,
        state,
        text: t,
        run,
    } = setup("reuse-bytes");
    assert_eq!(run_in(&t, &run), RunStatus::Ran);
    assert_eq!(n_cells(&run), cells_of(AREA), "the area state's cells, none died");
    let area_final = std::fs::read(run.join("final.state.json")).unwrap();
    assert_eq!(
        provenance::recorded(&run).unwrap(),
        Some(StateDigest::of(&std::fs::read(states().join(AREA)).unwrap()))
    );
    assert_eq!(run_in(&t, &run), RunStatus::Reused, "nothing changed");

    // The same path, other bytes: a regenerated state. The resolved text is
    // the same (it names the path), the run is not.
    put(&state, NONE);
    assert_eq!(
        load(&t).resolved_ron(),
        std::fs::read_to_string(run.join("scenario.resolved.ron")).unwrap()
    );
    let planned = tessera_campaign::slurm::PlannedRun {
        dir: run.clone(),
        loaded: load(&t),
        cost: 1.0,
    };
    assert!(
        !tessera_campaign::slurm::reusable(&planned),
        "the Slurm path's rule"
    );
    assert_eq!(run_in(&t, &run), RunStatus::Ran, "the start state changed");
    assert_eq!(n_cells(&run), cells_of(NONE), "it started from the new bytes");
    assert!(std::fs::read(run.join("final.state.json")).unwrap() != area_final);
    assert_eq!(
        provenance::recorded(&run).unwrap(),
        Some(StateDigest::of(&std::fs::read(states().join(NONE)).unwrap()))
    );
    // Byte for byte the run a fresh directory makes from the new bytes.
    let fresh = dir.join("fresh");
    assert_eq!(run_in(&t, &fresh), RunStatus::Ran);
    assert_same_files(&files_of(&run), &files_of(&fresh), "rerun against fresh");
    assert_eq!(run_in(&t, &run), RunStatus::Reused, "and reused from then on");
    let planned = tessera_campaign::slurm::PlannedRun {
        dir: run.clone(),
        loaded: load(&t),
        cost: 1.0,
    };
    assert!(tessera_campaign::slurm::reusable(&planned));
}

#[test]
fn a_directory_without_a_digest_is_reused_until_its_start_state_is_modified() {
    let Setup {
        state, text: t, run, ..
    } = setup("reuse-legacy");
    assert_eq!(run_in(&t, &run), RunStatus::Ran);
    // What a build before start-state digests left.
    std::fs::remove_file(run.join("start_state.json")).unwrap();
    assert_eq!(
        run_in(&t, &run),
        RunStatus::Reused,
        "the state is older than the run"
    );
    assert!(
        !run.join("start_state.json").exists(),
        "a reused directory is left as it is"
    );
    // The state written again after the run (a regeneration, a checkout):
    // its bytes may differ, so the run is made again (here with the same
    // bytes: the rule cannot tell, and does not guess).
    let resolved = std::fs::metadata(run.join("scenario.resolved.ron"))
        .unwrap()
        .modified()
        .unwrap();
    std::fs::File::options()
        .write(true)
        .open(&state)
        .unwrap()
        .set_modified(resolved + std::time::Duration::from_secs(60))
        .unwrap();
    assert_eq!(
        run_in(&t, &run),
        RunStatus::Ran,
        "the state is newer than the run"
    );
    assert!(run.join("start_state.json").is_file(), "recorded from now on");
    assert_eq!(run_in(&t, &run), RunStatus::Reused);
}

#[test]
fn an_interrupted_run_whose_start_state_changed_is_run_again_not_resumed() {
    let Setup {
        state, text: t, run, ..
    } = setup("reuse-resume");
    let options = tessera_runner::RunOptions {
        force: true,
        ..Default::default()
    };
    options.interrupt.request();
    let r = tessera_runner::run_with(load(&t), &run, &options, |_| true);
    assert!(
        matches!(r, Err(tessera_runner::RunError::Interrupted { .. })),
        "{:?}",
        r.err()
    );
    assert!(tessera_runner::is_resumable(&run));
    put(&state, NONE);
    let e = tessera_runner::resume(&run, |_| true).unwrap_err().to_string();
    assert!(
        e.contains("changed since the run started") && e.contains("--force"),
        "{e}"
    );
    assert_eq!(run_in(&t, &run), RunStatus::Ran, "run again, not resumed");
    assert_eq!(n_cells(&run), cells_of(NONE));
}

#[test]
fn a_run_from_a_generated_start_records_nothing_and_is_reused() {
    let dir = tmp("reuse-generated");
    let t = text(r#"Random(count: 400, cell_type: "epithelial")"#);
    let run = dir.join("run");
    assert_eq!(run_in(&t, &run), RunStatus::Ran);
    assert!(!run.join("start_state.json").exists());
    assert_eq!(provenance::recorded(&run).unwrap(), None);
    assert_eq!(run_in(&t, &run), RunStatus::Reused);
}

#[test]
fn a_finished_campaign_point_runs_again_only_the_runs_whose_start_state_changed() {
    let tmp = tempfile::tempdir().unwrap();
    // A copy of the shipped scenarios, whose states the test rewrites.
    let scenarios = tmp.path().join("scenarios");
    std::fs::create_dir_all(scenarios.join("states")).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    for sub in ["", "states"] {
        for e in std::fs::read_dir(shipped.join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                std::fs::copy(&p, scenarios.join(sub).join(p.file_name().unwrap())).unwrap();
            }
        }
    }
    let file = tmp.path().join("point.ron");
    std::fs::write(
        &file,
        format!(
            r#"Sweep(
    name: "one_point",
    campaign: Reproduce(mode: Tiny, scenarios: "{}"),
    vary: [(path: "monte_carlo.temperature", values: List([10.0]))],
    collect: ["claims.held"],
)"#,
            scenarios.display()
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let sweep = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_tessera"))
            .args(args)
            .output()
            .unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(o.status.success(), "{text}");
        text
    };
    let (f, o) = (file.to_str().unwrap(), out.to_str().unwrap());
    sweep(&["sweep", f, "--out", o]);
    let point = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let changed = point.join("table3/runs/compression_none_half_s1");
    let kept = point.join("table3/runs/compression_area_half_s1");
    let modified = |d: &Path| {
        std::fs::metadata(d.join("summary.json"))
            .unwrap()
            .modified()
            .unwrap()
    };
    let (changed_at, kept_at) = (modified(&changed), modified(&kept));
    let text = sweep(&["sweep", "--resume", o]);
    assert!(
        text.contains("1 reused"),
        "nothing changed: the point is reused\n{text}"
    );
    assert_eq!(modified(&changed), changed_at);

    // The one state only that run starts from, rewritten with other bytes
    // (the same tissue: a newline more).
    let state = scenarios.join("states/homeostatic_none_half.state.json");
    let mut bytes = std::fs::read(&state).unwrap();
    bytes.push(b'\n');
    std::fs::write(&state, &bytes).unwrap();
    let text = sweep(&["sweep", "--resume", o]);
    assert!(
        !text.contains("1 reused"),
        "the point is not reused as it is\n{text}"
    );
    assert!(
        text.contains("homeostatic_none_half.state.json changed since the run started"),
        "the log says why\n{text}"
    );
    assert_eq!(
        provenance::recorded(&changed).unwrap(),
        Some(StateDigest::of(&bytes)),
        "the run from the rewritten state ran again"
    );
    assert!(modified(&changed) > changed_at);
    assert_eq!(
        modified(&kept),
        kept_at,
        "a run from an unchanged state is reused"
    );
    let text = sweep(&["sweep", "--resume", o]);
    assert!(
        text.contains("1 reused"),
        "and the point is reused from then on\n{text}"
    );
}

/// Interrupt the run of `t` in `run` before its first step, leaving a checkpoint.
fn interrupted(t: &str, run: &Path) {
    let options = tessera_runner::RunOptions {
        force: true,
        ..Default::default()
    };
    options.interrupt.request();
    let r = tessera_runner::run_with(load(t), run, &options, |_| true);
    assert!(
        matches!(r, Err(tessera_runner::RunError::Interrupted { .. })),
        "{:?}",
        r.err()
    );
    assert!(tessera_runner::is_resumable(run));
}

#[test]
fn an_interrupted_run_of_another_scenario_is_run_again_under_the_new_one() {
    let Setup {
        dir, text: t, run, ..
    } = setup("reuse-resume-edited");
    interrupted(&t, &run);
    let edited = t.replace("temperature: 3.0", "temperature: 2.0");
    assert_ne!(edited, t);
    // The Slurm path: a run of the planned scenario keeps its checkpoint,
    // a run of another loses it.
    let planned = |text: &str| tessera_campaign::slurm::PlannedRun {
        dir: run.clone(),
        loaded: load(text),
        cost: 1.0,
    };
    let tessera = Path::new("/usr/bin/true");
    tessera_campaign::slurm::campaign_tasks(&dir.join("same"), &[planned(&t)], tessera).unwrap();
    assert!(tessera_runner::is_resumable(&run), "the same scenario: resumed");
    tessera_campaign::slurm::campaign_tasks(&dir.join("other"), &[planned(&edited)], tessera).unwrap();
    assert!(
        !tessera_runner::is_resumable(&run),
        "another scenario: not resumed"
    );
    // The local path.
    interrupted(&t, &run);
    assert_eq!(run_in(&edited, &run), RunStatus::Ran, "run again, not resumed");
    let fresh = dir.join("fresh");
    assert_eq!(run_in(&edited, &fresh), RunStatus::Ran);
    assert_same_files(&files_of(&run), &files_of(&fresh), "the edited scenario's run");
    // And the same scenario is still resumed.
    interrupted(&t, &run);
    assert_eq!(run_in(&t, &run), RunStatus::Resumed);
}
