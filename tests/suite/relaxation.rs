//! The relaxation stage (`relaxation: Acceptances(n)`, issue 22): a start
//! state made under other parameters relaxes under the scenario's own
//! mechanics with the boundary and fate held still, then the protocol runs
//! as a run from the relaxed state would.
//!
//! 1. The stage holds the moving wall and the fate rule (box area, cell
//!    count, no marks) and lowers the energy of a state made under other
//!    mechanics; the protocol's clock starts at 0 with the wall at its start.
//! 2. The protocol after the stage is byte for byte a run started from
//!    `relaxation.state.json` with the option off.
//! 3. A run interrupted during the stage, and again during the protocol,
//!    resumes to the same bytes as an uninterrupted one.
//! 4. Bad values are refused with their position; `set_path` reaches only
//!    scenarios that start from a state.

use crate::run_dirs::files_of;
use std::path::{Path, PathBuf};
use tessera_runner::Interrupt;
use tessera_scenario::{load_str, Overrides, PathKind, Relaxation, SetError};

pub(crate) fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tessera-relaxation-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub(crate) fn states() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/states")
}

/// The shipped area-rule compression (2 nm/Iter) from its shipped start
/// state, under other mechanics than the state was made with (γ 28 instead
/// of 25.05, λ 3 000 instead of 3 572, k_BT 3 instead of 31.14: the
/// shipped set's tissue, cooled ten times), with a fate rule
/// that would act many times within the stage if it were on (p 0.5 every
/// 100 acceptances); `relaxation` and `initial` as given.
pub(crate) fn scenario(relaxation: &str, initial: &str) -> String {
    format!(
        r#"Scenario(
    name: "relax",
    seed: 5,
    boundary: (name: "compressing_wall", params: (width: 300.0, height: 300.0, rate: 2.0, max_strain: 0.5)),
    cell_types: {{ "epithelial": (stiffness: 1.0, adhesion: 28.0, pressure: 3000.0) }},
    initial: {initial},
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    fate: (name: "area", params: (p: 0.5, death_form: logistic)),
    fate_cycle: (cycle: 100, transition: 10, population_min: 0.5, population_max: 1.5),
    reference_area: Fixed,
    observers: [(name: "compression"), (name: "population")],
    monte_carlo: (temperature: 3.0),
    stop: (max_iterations: 1000000, max_acceptances: Some(600)),
    output: (sample_every: 200, checkpoint_every: 150, checkpoint_after_seconds: 0.0),
    relaxation: {relaxation},
)"#
    )
}

pub(crate) fn shipped_start() -> String {
    format!(
        "FromState(path: \"{}\")",
        states().join("homeostatic_area.state.json").display()
    )
}

pub(crate) fn load(text: &str) -> tessera_scenario::Loaded {
    load_str(
        text,
        Path::new("relax.ron"),
        Path::new("."),
        &Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

pub(crate) fn run(text: &str, dir: &Path) {
    tessera_runner::run(load(text), dir, true, |_| true).unwrap_or_else(|e| panic!("{e}"));
}

/// Rows of a CSV file as numbers, with the header's column index of `name`.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("{name}: {header:?}"))
}

pub(crate) const RELAX: &str = "Acceptances(800)";

#[test]
fn the_stage_holds_the_wall_and_fate_and_relaxes_a_state_made_under_other_mechanics() {
    let dir = tmp("holds");
    let a = dir.join("a");
    run(&scenario(RELAX, &shipped_start()), &a);
    let start = tessera_scenario::read_state(&states().join("homeostatic_area.state.json")).unwrap();
    let relaxed = tessera_scenario::read_state(&a.join("relaxation.state.json")).unwrap();
    // The wall held: the relaxed domain is the start's (a moving wall at
    // 2 nm/Iter would have travelled 1.6 µm in 800 acceptances).
    assert_eq!(relaxed.domain, start.domain);
    // Fate held: every cell is still there, with its id, and none is marked
    // (p = 0.5 every 100 acceptances would have marked hundreds).
    let ids = |s: &tessera_core::state::TissueState| s.cells.iter().map(|c| c.id).collect::<Vec<_>>();
    assert_eq!(ids(&relaxed), ids(&start));
    assert!(relaxed
        .cells
        .iter()
        .all(|c| c.fate == tessera_core::state::FateKind::Normal));
    assert_eq!(relaxed.acceptances, 800);
    // The stage's own time series: the engine's columns only, N constant.
    let (h, rows) = csv(&a.join("relaxation.csv"));
    assert_eq!(h, tessera_core::run::SAMPLE_COLUMNS);
    let n = column(&h, "n_cells");
    assert!(rows.iter().all(|r| r[n] == start.cells.len() as f64));
    // A state made under the shipped set (k_BT 31.14) is far from
    // equilibrium at k_BT 3: cooled, the energy falls (by ≈ 600 ε in the
    // first 200 proposals, ≈ 8 × 10³ ε in its first 440 acceptances),
    // against fluctuations of about √N k_BT ≈ 90 ε; every later sample is
    // at least 300 ε (three fluctuations) below the first, and the mean of
    // the second half of the samples below that of the first half.
    let e = column(&h, "energy");
    let first = rows[0][e];
    assert!(rows[1..].iter().all(|r| r[e] < first - 300.0), "{rows:?}");
    let half = rows.len() / 2;
    let mean = |r: &[Vec<f64>]| r.iter().map(|x| x[e]).sum::<f64>() / r.len() as f64;
    assert!(mean(&rows[half..]) < mean(&rows[..half]), "{rows:?}");
    // The protocol's clock starts at 0, the wall at its start, from the
    // relaxed tissue (not the shipped one).
    let (h, rows) = csv(&a.join("timeseries.csv"));
    let row0 = &rows[0];
    assert_eq!(row0[column(&h, "acceptances")], 0.0);
    assert_eq!(row0[column(&h, "wall_x")], 0.0);
    assert_eq!(row0[column(&h, "n_cells")], start.cells.len() as f64);
    assert!((row0[column(&h, "energy")] - relaxed.total_energy).abs() < 1e-6 * relaxed.total_energy.abs());
    assert!(
        rows.last().unwrap()[column(&h, "wall_x")] > 1.0,
        "the wall moves in the protocol"
    );
}

#[test]
fn the_protocol_after_the_stage_is_a_run_from_the_relaxed_state() {
    let dir = tmp("protocol");
    let a = dir.join("a");
    run(&scenario(RELAX, &shipped_start()), &a);
    let b = dir.join("b");
    let from_relaxed = format!(
        "FromState(path: \"{}\")",
        a.join("relaxation.state.json").display()
    );
    run(&scenario("None", &from_relaxed), &b);
    for f in [
        "timeseries.csv",
        "final.state.json",
        "summary.json",
        "initial.svg",
        "final.svg",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            x == y,
            "{f} differs between the relaxed run and a run from its relaxed state"
        );
    }
    // The option off writes no stage files, and a run forced into a
    // directory that had them leaves none behind.
    assert!(!b.join("relaxation.csv").exists() && !b.join("relaxation.state.json").exists());
    let forced = dir.join("forced");
    run(&scenario(RELAX, &shipped_start()), &forced);
    run(&scenario("None", &from_relaxed), &forced);
    assert!(!forced.join("relaxation.csv").exists() && !forced.join("relaxation.state.json").exists());
    // And the stage matters: without it the protocol is another run.
    let c = dir.join("c");
    run(&scenario("None", &shipped_start()), &c);
    assert_ne!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(c.join("timeseries.csv")).unwrap()
    );
}

/// Run `text` in `dir`, interrupted once the sink has seen `after` samples
/// (of the stage, then of the protocol); returns whether it was interrupted.
fn run_interrupted(text: &str, dir: &Path, after: usize, resume: bool) -> bool {
    let interrupt = Interrupt::new();
    let stop = interrupt.clone();
    let mut seen = 0;
    let progress = move |_: &tessera_core::run::Sample| {
        seen += 1;
        if seen == after {
            stop.request();
        }
        true
    };
    let result = if resume {
        let options = tessera_runner::ResumeOptions {
            interrupt,
            ..Default::default()
        };
        tessera_runner::resume_with(dir, &options, progress)
    } else {
        let options = tessera_runner::RunOptions {
            force: true,
            interrupt,
            relaxations: None,
        };
        tessera_runner::run_with(load(text), dir, &options, progress)
    };
    match result {
        Ok(_) => false,
        Err(tessera_runner::RunError::Interrupted { checkpoint, .. }) => {
            assert!(checkpoint, "the interruption wrote its checkpoint");
            true
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn a_run_interrupted_in_the_stage_and_in_the_protocol_resumes_bit_for_bit() {
    let dir = tmp("resume");
    let text = scenario(RELAX, &shipped_start());
    let a = dir.join("a");
    run(&text, &a);
    let b = dir.join("b");
    // The stage samples every 200 proposals: its second sample is mid-stage.
    assert!(run_interrupted(&text, &b, 2, false));
    assert!(b.join("relaxation.checkpoint.bin").is_file());
    assert!(
        !b.join("relaxation.state.json").exists(),
        "interrupted in the stage"
    );
    // Resumed, the stage finishes and the protocol is interrupted at its second sample.
    let stage_rows = std::fs::read_to_string(a.join("relaxation.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(run_interrupted(&text, &b, stage_rows + 1, true));
    assert!(b.join("relaxation.state.json").is_file() && b.join("checkpoint.bin").is_file());
    assert!(!b.join("relaxation.checkpoint.bin").exists());
    assert!(!run_interrupted(&text, &b, usize::MAX, true));
    let (x, y) = (files_of(&a), files_of(&b));
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&x), names(&y));
    for ((n, p), (_, q)) in x.iter().zip(&y) {
        assert!(p == q, "{n} differs after interruptions and resumes");
    }
}

#[test]
fn bad_relaxations_are_refused_with_their_position_and_set_reaches_only_state_starts() {
    let reg = tessera_plugins::builtin_registry();
    let check = |relaxation: &str, initial: &str, want: &str| {
        let text = scenario(relaxation, initial);
        let e = load_str(
            &text,
            Path::new("relax.ron"),
            Path::new("."),
            &Overrides::default(),
            &reg,
        )
        .expect_err(relaxation);
        let msg = e.to_string();
        assert!(msg.contains(want), "{relaxation}: {msg}");
    };
    // Line 15 is `relaxation: …` in `scenario`.
    check(
        "Acceptances(0)",
        &shipped_start(),
        "relax.ron:15:5: relaxation: `Acceptances(0)`: a relaxation is at least 1",
    );
    check(
        "Acceptances(10)",
        "Random(count: 20, cell_type: \"epithelial\")",
        "relax.ron:15:5: relaxation: a relaxation relaxes a start state",
    );
    check("Sweeps(10)", &shipped_start(), "relax.ron:15:");
    check("Sweeps(10)", &shipped_start(), "`Acceptances`");

    let mut s = tessera_scenario::parse_str(&scenario("None", &shipped_start()), Path::new("r.ron")).unwrap();
    let name = |v: &str| tessera_core::registry::ParamValue::Name(v.into());
    assert_eq!(
        s.set_path("relaxation", &name("Acceptances(10000)")),
        Ok(PathKind::Choice)
    );
    assert_eq!(s.relaxation, Relaxation::Acceptances(10_000));
    assert!(matches!(
        s.set_path("relaxation", &name("Acceptances(0)")),
        Err(SetError::BadValue(_))
    ));
    assert!(matches!(
        s.set_path("relaxation", &tessera_core::registry::ParamValue::Number(3.0)),
        Err(SetError::BadValue(_))
    ));
    let mut r = tessera_scenario::parse_str(
        &scenario("None", "Random(count: 20, cell_type: \"epithelial\")"),
        Path::new("r.ron"),
    )
    .unwrap();
    assert!(matches!(
        r.set_path("relaxation", &name("Acceptances(10)")),
        Err(SetError::NoSuchPath(_))
    ));
}

#[test]
fn a_relaxation_of_proposals_counts_proposals() {
    let dir = tmp("proposals");
    let text = scenario("Proposals(500)", &shipped_start()).replace("Some(600)", "Some(50)");
    run(&text, &dir);
    let (h, rows) = csv(&dir.join("relaxation.csv"));
    let last = rows.last().unwrap();
    assert_eq!(last[column(&h, "iteration")], 500.0);
    let accepted = last[column(&h, "acceptances")];
    // Acceptance ratios here are 0.2–0.3 (the first probe of this scenario).
    assert!(accepted > 0.0 && accepted < 500.0, "{accepted}");
    let relaxed = tessera_scenario::read_state(&dir.join("relaxation.state.json")).unwrap();
    assert_eq!((relaxed.iterations, relaxed.acceptances as f64), (500, accepted));
}

/// `tessera run` of a scenario with a relaxation stage shows its progress in
/// two labelled phases: without a terminal, a line when the stage starts
/// ("relaxing: 800 acceptances before the protocol"), the stage's lines
/// counting its acceptances of 800, a line when the protocol starts, then
/// the protocol's lines ("running: …"), never again "relaxing".
#[test]
fn the_cli_labels_the_relaxation_and_the_protocol_progress() {
    let dir = tmp("progress");
    let file = dir.join("relax.ron");
    std::fs::write(&file, scenario(RELAX, &shipped_start())).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_tessera"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("run"))
        .env("TESSERA_PROGRESS_SECONDS", "0.001")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    let at = |what: &str| {
        let found: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].contains(what)).collect();
        assert_eq!(found.len(), 1, "{what:?} once:\n{err}");
        found[0]
    };
    let start = at("relaxing: 800 acceptances before the protocol");
    let switch = at("relaxed; running the protocol (at most 1000000 iterations)");
    assert!(start < switch, "{err}");
    for (i, line) in lines.iter().enumerate() {
        if line.contains("relaxing: ") && line.contains("acceptances/s") {
            assert!(
                start < i && i < switch && line.contains("% of 800 acceptances"),
                "{line}\n{err}"
            );
        }
        if line.contains("running: ") {
            assert!(i > switch, "{line}\n{err}");
        }
    }
}
