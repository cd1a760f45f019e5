//! Relaxation stages shared within a campaign (issue 22): each distinct
//! relaxation is computed once, and every run directory is byte for byte
//! what it is without sharing.
//!
//! 1. The key changes with everything the stage depends on (seed,
//!    temperature, a cell type's parameter, the start state's bytes at the
//!    same path, the length) and with nothing of the protocol (fate rule and
//!    cycle, wall speed, protocol length, observers, sampling, name).
//! 2. Two parallel runs that need one stage compute it once; each gets the
//!    files it writes alone (one of them at another sample interval).
//! 3. A run interrupted during a shared stage resumes it from the stage's
//!    checkpoint to the same bytes.
//! 4. A tiny reproduction with a relaxation computes as many stages as it
//!    has distinct keys and writes the run directories it writes without
//!    sharing; killed during a shared stage and resumed, it ends with the
//!    same bytes.

use crate::relaxation::{load, run, scenario, shipped_start, states, tmp, RELAX};
use crate::run_dirs::{assert_same_files, files_of, tree_of};
use std::path::Path;
use std::process::Command;
use tessera_campaign::reproduce::{planned_runs, reproduce, Config, Edit, Mode};
use tessera_runner::{relaxation_key, Interrupt, RelaxationStore, ResumeOptions, RunOptions};

fn key(text: &str) -> u64 {
    let l = load(text);
    relaxation_key(&l.resolved, &l.base_dir)
        .unwrap_or_else(|e| panic!("{e}"))
        .expect("a relaxation")
        .digest()
}

/// `text` with `from` replaced by `to`, which must occur.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    text.replace(from, to)
}

#[test]
fn the_key_holds_what_the_relaxation_depends_on_and_nothing_of_the_protocol() {
    let base = scenario(RELAX, &shipped_start());
    let k = key(&base);
    let differ = [
        ("seed", edit(&base, "seed: 5,", "seed: 6,")),
        ("temperature", edit(&base, "temperature: 3.0", "temperature: 3.1")),
        ("cell type", edit(&base, "adhesion: 28.0", "adhesion: 28.5")),
        ("length", scenario("Acceptances(801)", &shipped_start())),
        ("proposals", scenario("Proposals(800)", &shipped_start())),
    ];
    for (what, t) in &differ {
        assert_ne!(key(t), k, "{what}: the relaxation differs, so must its key");
    }
    let same = [
        (
            "fate rule",
            edit(
                &base,
                r#"(name: "area", params: (p: 0.5, death_form: logistic))"#,
                r#"(name: "none")"#,
            ),
        ),
        ("fate cycle", edit(&base, "cycle: 100,", "cycle: 250,")),
        ("wall speed", edit(&base, "rate: 2.0", "rate: 5.0")),
        ("protocol length", edit(&base, "Some(600)", "Some(900)")),
        ("observers", edit(&base, r#"(name: "compression"), "#, "")),
        ("sampling", edit(&base, "sample_every: 200", "sample_every: 50")),
        (
            "checkpoints",
            edit(&base, "checkpoint_every: 150", "checkpoint_every: 40"),
        ),
        ("name", edit(&base, r#"name: "relax""#, r#"name: "other""#)),
    ];
    for (what, t) in &same {
        assert_eq!(
            key(t),
            k,
            "{what}: only the protocol differs, so the key must not"
        );
    }
    // The state's bytes, not its path: one path, two contents.
    let dir = tmp("key-bytes");
    let path = dir.join("start.state.json");
    let at = |state: &str| {
        std::fs::copy(states().join(state), &path).unwrap();
        key(&scenario(
            RELAX,
            &format!("FromState(path: \"{}\")", path.display()),
        ))
    };
    assert_eq!(
        at("homeostatic_area.state.json"),
        k,
        "the same bytes at another path"
    );
    assert_ne!(
        at("homeostatic_none.state.json"),
        k,
        "other bytes at the same path"
    );
    let none = load(&scenario("None", &shipped_start()));
    assert!(relaxation_key(&none.resolved, &none.base_dir).unwrap().is_none());
}

/// The base scenario's protocol with another fate rule and four times the
/// sampling: the same relaxation key, other run files.
fn other_protocol() -> String {
    let base = scenario(RELAX, &shipped_start());
    let t = edit(
        &base,
        r#"(name: "area", params: (p: 0.5, death_form: logistic))"#,
        r#"(name: "none")"#,
    );
    edit(&t, "sample_every: 200", "sample_every: 50")
}

#[test]
fn two_parallel_runs_needing_one_stage_compute_it_once_with_the_files_each_writes_alone() {
    let dir = tmp("parallel");
    let texts = [scenario(RELAX, &shipped_start()), other_protocol()];
    let store = RelaxationStore::new(dir.join("relaxations"));
    for t in &texts {
        let l = load(t);
        store.expect(&l.resolved, &l.base_dir).unwrap();
    }
    let barrier = std::sync::Barrier::new(2);
    std::thread::scope(|s| {
        for (i, t) in texts.iter().enumerate() {
            let (store, barrier, d) = (&store, &barrier, dir.join(format!("shared{i}")));
            s.spawn(move || {
                let loaded = load(t);
                barrier.wait();
                let options = RunOptions {
                    force: true,
                    relaxations: Some(store),
                    ..Default::default()
                };
                tessera_runner::run_with(loaded, &d, &options, |_| true).unwrap_or_else(|e| panic!("{e}"));
            });
        }
    });
    assert_eq!(
        (store.computed(), store.shared()),
        (1, 1),
        "one stage for two runs"
    );
    for (i, t) in texts.iter().enumerate() {
        let alone = dir.join(format!("alone{i}"));
        run(t, &alone);
        assert_same_files(
            &files_of(&dir.join(format!("shared{i}"))),
            &files_of(&alone),
            &format!("run {i} shared against alone"),
        );
    }
}

#[test]
fn a_run_interrupted_in_a_shared_stage_resumes_it_from_its_checkpoint_to_the_same_bytes() {
    let dir = tmp("shared-resume");
    // Long enough (checkpoints every 150 acceptances) to be caught mid-stage.
    let text = scenario("Acceptances(3000)", &shipped_start());
    let store = RelaxationStore::new(dir.join("relaxations"));
    let b = dir.join("b");
    let interrupt = Interrupt::new();
    let done = std::sync::atomic::AtomicBool::new(false);
    let result = std::thread::scope(|s| {
        s.spawn(|| {
            // Interrupt once the shared stage has written a checkpoint.
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                let cp = std::fs::read_dir(store.dir()).into_iter().flatten().flatten();
                if cp
                    .into_iter()
                    .any(|e| e.path().join("relaxation.checkpoint.bin").is_file())
                {
                    interrupt.request();
                    return;
                }
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        });
        let options = RunOptions {
            force: true,
            interrupt: interrupt.clone(),
            relaxations: Some(&store),
        };
        let r = tessera_runner::run_with(load(&text), &b, &options, |_| true);
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        r
    });
    assert!(
        matches!(
            result,
            Err(tessera_runner::RunError::Interrupted { checkpoint: true, .. })
        ),
        "{:?}",
        result.err()
    );
    assert!(
        !b.join("relaxation.state.json").exists(),
        "interrupted in the stage"
    );
    assert_eq!(store.computed(), 0);
    let options = ResumeOptions {
        relaxations: Some(&store),
        ..Default::default()
    };
    tessera_runner::resume_with(&b, &options, |_| true).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(store.computed(), 1);
    let a = dir.join("a");
    run(&text, &a);
    assert_same_files(
        &files_of(&b),
        &files_of(&a),
        "interrupted and resumed against alone",
    );
}

/// The report's and timing's wall times differ between two reproductions.
const TIMED: [&str; 2] = ["timing.json", "report.md"];

fn tiny(out: &Path, share: bool) -> Config {
    let mut c = Config::new("scenarios", out, Mode::Tiny);
    c.jobs = Some(2);
    c.edits = vec![Edit::parse("relaxation=Acceptances(300)").unwrap()];
    c.share_relaxations = share;
    c
}

#[test]
fn a_reproduction_computes_each_distinct_relaxation_once_and_writes_the_same_run_directories() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("shared"), tmp.path().join("alone"));
    let shared = reproduce(&tiny(&a, true), |_| {}).unwrap();
    let alone = reproduce(&tiny(&b, false), |_| {}).unwrap();
    assert_eq!(alone.relaxations, None);
    let r = shared.relaxations.unwrap();
    let runs = planned_runs(&tiny(&a, true)).unwrap();
    let keys: std::collections::BTreeSet<u64> = runs
        .iter()
        .filter_map(|p| relaxation_key(&p.loaded.resolved, &p.loaded.base_dir).unwrap())
        .map(|k| k.digest())
        .collect();
    let relaxed = runs
        .iter()
        .filter(|p| p.loaded.resolved.relaxation_stage().is_some())
        .count();
    // Tiny's 14 runs from a state (the initial optimisation starts at
    // random) relax 7 distinct ways: homeostasis (both rules, one state),
    // Table 3 (four states), the sweep (the baseline area and none states
    // of Table 3, sampled otherwise), the channel (one state) and de-mixing
    // with mixing (one state, both re-typed as the stiff type).
    assert_eq!((relaxed, keys.len()), (14, 7));
    assert_eq!((r.computed, r.shared), (7, 7), "each distinct relaxation once");
    assert!(
        !a.join("relaxations").exists(),
        "the shared stages go with the reproduction"
    );
    assert_same_files(&tree_of(&a, &TIMED), &tree_of(&b, &TIMED), "shared against alone");
}

#[test]
fn a_reproduction_killed_in_a_shared_stage_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let reproduce = |out: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_tessera"));
        c.args([
            "reproduce",
            "--tiny",
            "--jobs",
            "2",
            "--set",
            "relaxation=Acceptances(600)",
            "--out",
        ])
        .arg(out)
        .current_dir(env!("CARGO_MANIFEST_DIR"));
        c
    };
    let o = reproduce(&a).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("relaxation stages: 7 computed, 7 taken from another run's"),
        "{err}"
    );
    let mut child = reproduce(&b)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // A stage being computed: its key is written, its state not yet.
    let in_stage = || {
        std::fs::read_dir(b.join("relaxations"))
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| e.path().join("key.txt").is_file() && !e.path().join("relaxation.state.json").exists())
    };
    let started = std::time::Instant::now();
    while !in_stage() {
        assert!(started.elapsed().as_secs() < 300, "no shared stage began");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the reproduction ended before a shared stage"
        );
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!b.join("report.json").exists());
    let o = reproduce(&b).arg("--resume").output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_files(
        &tree_of(&b, &TIMED),
        &tree_of(&a, &TIMED),
        "killed and resumed against uninterrupted",
    );
}
