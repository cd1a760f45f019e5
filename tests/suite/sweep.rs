//! `tessera sweep`: validation before anything runs, results that do not
//! depend on the number of workers, points that rerun alone, growing a sweep
//! and `--resume` (which finishes what is missing and nothing else).

use crate::binary;
use binary::{tessera, text};
use std::path::{Path, PathBuf};
use std::process::Output;

fn tiny() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/tiny.ron")
        .display()
        .to_string()
}

/// A sweep file over tests/data/tiny.ron in `dir`: adhesion × temperature.
fn sweep_file(dir: &Path, name: &str, adhesion: &str, replicates: u32) -> PathBuf {
    let path = dir.join(format!("{name}.ron"));
    let text = format!(
        r#"Sweep(
    name: "{name}",
    base: "{}",
    set: {{ "stop.max_iterations": 600 }},
    vary: [
        (path: "cell_types.epithelial.adhesion", values: {adhesion}),
        (path: "monte_carlo.temperature", values: Log(from: 0.5, to: 2.0, count: 2)),
    ],
    replicates: {replicates},
    collect: ["final_energy", "observers.shape_statistics.all.shape.mean", "acceptances"],
)
"#,
        tiny()
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn sweep(args: &[&str]) -> Output {
    let mut a = vec!["sweep"];
    a.extend_from_slice(args);
    tessera(&a)
}

#[test]
fn every_problem_of_a_sweep_is_reported_with_its_position_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("bad.ron");
    std::fs::write(
        &path,
        format!(
            r#"Sweep(
    name: "bad",
    base: "{}",
    vary: [
        (path: "cell_types.epithelial.adhesoin", values: List([1.0])),
        (path: "monte_carlo.temperature", values: Linear(from: 1.0, to: 2.0, count: 0)),
        (path: "fate_cycle.cycle", values: List([10.5])),
        (path: "cell_types.epithelial.stiffness", values: List([1.0, -3.0])),
    ],
    replicates: 0,
    collect: ["n_cels", "observers.speed.mean"],
)
"#,
            tiny()
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = sweep(&[path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    let p = path.display().to_string();
    for want in [
        format!("{p}:5:10: vary[0].path: `cell_types.epithelial.adhesoin`: no such cell-type field"),
        format!("{p}:6:43: vary[1].values: an empty range: `count` must be ≥ 1"),
        format!("{p}:7:36: vary[2].values: `fate_cycle.cycle` takes a whole number ≥ 0, got 10.5"),
        format!("{p}:10:5: replicates: zero replicates"),
        format!("{p}:11:15: collect[0]: `n_cels` is not a value of summary.json"),
        format!(
            "{p}:11:25: collect[1]: the base scenario has no observer `speed`; it has `shape_statistics`"
        ),
    ] {
        assert!(t.contains(&want), "missing «{want}» in\n{t}");
    }
    assert!(!out.exists(), "nothing is created for a bad sweep");

    // Every point's scenario is resolved too: a negative stiffness at one
    // point is reported at the values of the parameter that set it.
    let bad_point = tmp.path().join("bad_point.ron");
    std::fs::write(
        &bad_point,
        format!(
            "Sweep(name: \"b\", base: \"{}\",\n  vary: [(path: \"cell_types.epithelial.stiffness\", values: List([1.0, -3.0]))])",
            tiny()
        ),
    )
    .unwrap();
    let o = sweep(&[bad_point.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains(&format!(
            "{}:2:52: vary[0].values: cell_types.epithelial.stiffness:",
            bad_point.display()
        )) && t.contains("(at cell_types.epithelial.stiffness = -3)"),
        "{t}"
    );
    assert!(!out.exists());
}

#[test]
fn results_do_not_depend_on_the_workers_and_points_rerun_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path(), "grid", "List([10.0, 20.0])", 2);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let oa = sweep(&[
        file.to_str().unwrap(),
        "--out",
        a.to_str().unwrap(),
        "--jobs",
        "1",
    ]);
    assert_eq!(oa.status.code(), Some(0), "{}", text(&oa));
    let ob = sweep(&[
        file.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert_eq!(ob.status.code(), Some(0), "{}", text(&ob));
    // Not a terminal: one plain line per finished run.
    assert_eq!(
        String::from_utf8_lossy(&ob.stderr).matches("] runs/").count(),
        8,
        "{}",
        text(&ob)
    );
    for f in [
        "results.csv",
        "results.json",
        "plan.json",
        "charts/final_energy.svg",
    ] {
        assert_eq!(
            read(&a.join(f)),
            read(&b.join(f)),
            "{f} differs between --jobs 1 and 2"
        );
    }
    let csv = read(&a.join("results.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "point,seed,cell_types.epithelial.adhesion,monte_carlo.temperature,final_energy,\
         observers.shape_statistics.all.shape.mean,acceptances,status,stop_reason"
    );
    assert_eq!(lines.len(), 9, "{csv}");
    // Grid order (adhesion slowest), seeds 7 and 8 of the base, all done.
    let cols: Vec<Vec<&str>> = lines[1..].iter().map(|l| l.split(',').collect()).collect();
    let keys: Vec<(&str, &str, &str)> = cols.iter().map(|c| (c[1], c[2], c[3])).collect();
    assert_eq!(
        keys,
        [
            ("7", "10", "0.5"),
            ("8", "10", "0.5"),
            ("7", "10", "2"),
            ("8", "10", "2"),
            ("7", "20", "0.5"),
            ("8", "20", "0.5"),
            ("7", "20", "2"),
            ("8", "20", "2")
        ]
    );
    assert!(
        cols.iter().all(|c| c[7] == "done" && c[8] == "max_iterations"),
        "{csv}"
    );
    // Each point has one id; seeds share it; different points differ.
    assert_eq!(cols[0][0], cols[1][0]);
    assert_ne!(cols[0][0], cols[2][0]);
    // The collected values are the run directories' summaries.
    let run = a.join(format!("runs/{}-s8", cols[1][0]));
    let summary: serde_json::Value = serde_json::from_str(&read(&run.join("summary.json"))).unwrap();
    assert_eq!(cols[1][4], summary["final_energy"].as_f64().unwrap().to_string());
    // Heat map over the 2 × 2 grid.
    assert!(read(&a.join("charts/final_energy.svg")).contains("<svg"));

    // A point reruns alone with `tessera run`, from its point file or from
    // its run directory's resolved scenario, into the same bytes.
    let point = a.join(format!("points/{}.ron", cols[1][0]));
    let alone = tmp.path().join("alone");
    let o = tessera(&[
        "run",
        point.to_str().unwrap(),
        "--seed",
        "8",
        "--out",
        alone.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let again = tmp.path().join("again");
    let resolved = run.join("scenario.resolved.ron");
    let o = tessera(&[
        "run",
        resolved.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    for f in [
        "summary.json",
        "timeseries.csv",
        "scenario.resolved.ron",
        "final.state.json",
    ] {
        assert_eq!(read(&run.join(f)), read(&alone.join(f)), "{f}: point file rerun");
        assert_eq!(
            read(&run.join(f)),
            read(&again.join(f)),
            "{f}: resolved scenario rerun"
        );
    }

    // An earlier sweep is never overwritten unless asked.
    let o = sweep(&[file.to_str().unwrap(), "--out", a.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("holds an earlier sweep"), "{}", text(&o));

    // Growing it (a third adhesion value, a third seed) reuses the 8 finished runs.
    let grown = sweep_file(tmp.path(), "grid", "List([10.0, 20.0, 30.0])", 3);
    let o = sweep(&[grown.to_str().unwrap(), "--out", a.to_str().unwrap(), "--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("18 (10 ran, 0 resumed, 8 reused, 0 failed)"),
        "{}",
        text(&o)
    );
    let grown_csv = read(&a.join("results.csv"));
    for old in &lines[1..] {
        assert!(grown_csv.contains(old), "the grown sweep keeps row {old}");
    }
}

#[test]
fn resume_finishes_what_is_missing_and_nothing_else() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path(), "res", "List([10.0, 20.0])", 2);
    let (full, part) = (tmp.path().join("full"), tmp.path().join("part"));
    let o = sweep(&[file.to_str().unwrap(), "--out", full.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = sweep(&[file.to_str().unwrap(), "--out", part.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // Damage the second sweep: one run never ran, one was killed before it
    // finished (its summary not yet written, `resume.json` still there), and
    // the results are gone.
    let runs: Vec<PathBuf> = {
        let mut v: Vec<PathBuf> = std::fs::read_dir(part.join("runs"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        v.sort();
        v
    };
    std::fs::remove_dir_all(&runs[0]).unwrap();
    std::fs::remove_file(runs[3].join("summary.json")).unwrap();
    std::fs::write(
        runs[3].join("resume.json"),
        format!(
            "{{\"format\": \"tessera-resume\", \"version\": 1, \"base_dir\": \"{}\"}}\n",
            part.join("points").display()
        ),
    )
    .unwrap();
    std::fs::remove_file(part.join("results.csv")).unwrap();
    let o = sweep(&["--resume", part.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("8 (1 ran, 1 resumed, 6 reused, 0 failed)"),
        "{}",
        text(&o)
    );
    assert_eq!(read(&full.join("results.csv")), read(&part.join("results.csv")));
    assert_eq!(read(&full.join("results.json")), read(&part.join("results.json")));
    for r in [&runs[0], &runs[3]] {
        let name = r.file_name().unwrap();
        for f in ["summary.json", "timeseries.csv", "final.state.json"] {
            assert_eq!(
                read(&full.join("runs").join(name).join(f)),
                read(&r.join(f)),
                "{f} of a finished run"
            );
        }
    }
}

#[test]
fn collect_writes_the_results_of_what_is_finished_and_runs_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path(), "col", "List([10.0, 20.0])", 1);
    let dir = tmp.path().join("s");
    let o = sweep(&[file.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let whole = read(&dir.join("results.csv"));
    let mut runs: Vec<PathBuf> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    runs.sort();
    std::fs::remove_dir_all(&runs[1]).unwrap();
    let o = sweep(&["--resume", dir.to_str().unwrap(), "--collect"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("collected: 3 of 4 runs finished; nothing ran"),
        "{}",
        text(&o)
    );
    assert!(!runs[1].exists(), "--collect ran the missing run");
    let csv = read(&dir.join("results.csv"));
    let name = runs[1].file_name().unwrap().to_str().unwrap();
    let (id, seed) = name.rsplit_once("-s").unwrap();
    for (old, new) in whole.lines().zip(csv.lines()) {
        if new.starts_with(&format!("{id},{seed},")) {
            assert!(new.ends_with(",not_run,"), "{new}");
        } else {
            assert_eq!(old, new);
        }
    }
    // Only with --resume.
    let o = sweep(&[file.to_str().unwrap(), "--collect"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// The planner checks each point as `tessera run` does before its first
/// iteration (the engine built from it): a base whose state file has two
/// coincident generators parses and resolves, but no run of it could start,
/// so the sweep is refused before anything runs, the problem reported once
/// at the base scenario's `initial`.
#[test]
fn a_sweep_of_runs_that_could_not_start_is_refused_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let twin = binary::coincident_twin_scenario(tmp.path());
    let file = tmp.path().join("doomed.ron");
    std::fs::write(
        &file,
        r#"Sweep(
    name: "doomed",
    base: "twin.ron",
    vary: [(path: "monte_carlo.temperature", values: List([1.0, 2.0]))],
)"#,
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = sweep(&[file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    let at = format!("{}:{}:", twin.display(), binary::initial_line(&twin));
    assert!(
        t.contains(&at) && t.contains("initial: cannot start the simulation"),
        "{t}"
    );
    assert_eq!(t.matches("coincides with the generator").count(), 1, "{t}");
    assert!(!out.exists(), "nothing is created for a doomed sweep");
}

/// Without `--time`, the Slurm executor's limit is twice a per-run estimate
/// plus a minute: the largest proposal budget × the cost per proposal a
/// pilot measures; the script says how it was derived. A dry run needs no
/// Slurm.
#[test]
fn a_slurm_dry_run_derives_the_time_limit_from_a_pilot_and_says_how() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("long.ron");
    // Ten million proposals per run: a limit of many minutes, so that the
    // arithmetic below is not hidden by the one-minute floor.
    std::fs::write(
        &file,
        format!(
            r#"Sweep(
    name: "long",
    base: "{}",
    set: {{ "stop.max_iterations": 10000000 }},
    vary: [(path: "monte_carlo.temperature", values: List([0.5, 2.0]))],
)"#,
            tiny()
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = sweep(&[
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--executor",
        "slurm",
        "--dry-run",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    let script = read(&out.join("sweep.sbatch"));
    let why = script
        .lines()
        .find(|l| l.starts_with("# The time limit of each task: twice the estimated run time"))
        .unwrap_or_else(|| panic!("no comment on the limit in\n{script}"));
    // "… the estimate: 10000000 proposals (…) × 12.345 µs per proposal (a pilot of 5000 proposals …) = 123 s."
    let number_before = |marker: &str| -> f64 {
        let head = &why[..why.find(marker).unwrap_or_else(|| panic!("{marker}: {why}"))];
        head.split_whitespace().last().unwrap().parse().unwrap()
    };
    assert_eq!(number_before(" proposals (the largest"), 1e7, "{why}");
    assert_eq!(number_before(" proposals of point"), 5000.0, "{why}");
    let micros = number_before(" µs per proposal");
    assert!(micros > 0.0 && micros < 1e4, "{why}");
    let seconds = 1e7 * micros * 1e-6;
    // Twice the estimate plus a minute, rounded up to minutes (±1 for the
    // rounding of the printed cost).
    let minutes = (2.0 * seconds + 60.0) / 60.0;
    let limit = script
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --time="))
        .unwrap_or_else(|| panic!("{script}"));
    let parts: Vec<f64> = limit.split(['-', ':']).map(|p| p.parse().unwrap()).collect();
    let given = parts[0] * 1440.0 + parts[1] * 60.0 + parts[2];
    assert!(
        (given - minutes.ceil()).abs() <= 1.0,
        "{limit} for {seconds} s: {why}"
    );
    assert!(t.contains(&format!("time:      {limit} per run")), "{t}");
    assert!(!out.join(".pilot").exists(), "the pilot's directory is removed");

    // A given limit wins, and the script says so.
    let given = tmp.path().join("given");
    let o = sweep(&[
        file.to_str().unwrap(),
        "--out",
        given.to_str().unwrap(),
        "--executor",
        "slurm",
        "--dry-run",
        "--time",
        "7",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let script = read(&given.join("sweep.sbatch"));
    assert!(script.contains("#SBATCH --time=0-00:07:00\n"), "{script}");
    assert!(
        script.contains("# The time limit of each task: as given (--time).\n"),
        "{script}"
    );
}

/// Inside a Slurm allocation the local executor runs as many runs at a time
/// as the task has CPUs (`SLURM_CPUS_PER_TASK`), not one per core of the
/// node; `--jobs` still wins.
#[test]
fn the_local_executor_honours_slurm_cpus_per_task() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path(), "cpus", "List([10.0])", 1);
    let run = |out: &str, extra: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_tessera"))
            .arg("sweep")
            .arg(&file)
            .arg("--out")
            .arg(tmp.path().join(out))
            .args(extra)
            .env("SLURM_CPUS_PER_TASK", "3")
            .env_remove("RAYON_NUM_THREADS")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let err = run("a", &[]);
    assert!(err.contains("= 2 runs, 3 at a time"), "{err}");
    let err = run("b", &["--jobs", "1"]);
    assert!(err.contains("= 2 runs, 1 at a time"), "{err}");
}

/// The Slurm executor's flags without `--executor slurm` are refused before
/// anything runs or is created (exit 2, every such flag named): a local
/// `--dry-run` used to run the whole campaign. The same for `reproduce` and
/// `rheology`, which share the flags.
#[test]
fn slurm_flags_without_the_slurm_executor_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep_file(tmp.path(), "local", "List([10.0])", 1);
    let out = tmp.path().join("out");
    let (f, o) = (file.to_str().unwrap(), out.to_str().unwrap());
    for args in [
        vec!["sweep", f, "--out", o, "--dry-run", "--time", "5"],
        vec!["reproduce", "--tiny", "--out", o, "--dry-run", "--time", "5"],
        vec![
            "rheology",
            "table",
            "--quick",
            "--out",
            o,
            "--dry-run",
            "--time",
            "5",
        ],
    ] {
        let r = tessera(&args);
        let t = text(&r);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {t}");
        for flag in ["--dry-run", "--time"] {
            assert!(
                t.contains(&format!(
                    "{flag} is a flag of the Slurm executor: add `--executor slurm`"
                )),
                "{args:?}: {t}"
            );
        }
        assert!(!out.exists(), "{args:?} created {}", out.display());
    }
}

/// While a sweep runs, its directory is its own: a second sweep into it and
/// a `--resume` of it are refused as in use (exit 2); the lock goes with the
/// sweep. Its log has a line about every 30 s (here 0.2 s) between the
/// lines of finished runs.
#[test]
fn two_sweeps_of_one_directory_refuse_each_other() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("slow.ron");
    // Two runs of a few seconds each, one at a time.
    std::fs::write(
        &file,
        format!(
            r#"Sweep(
    name: "slow",
    base: "{}",
    set: {{ "stop.max_iterations": 400000, "output.sample_every": 10000 }},
    vary: [(path: "monte_carlo.temperature", values: List([0.5, 2.0]))],
)"#,
            tiny()
        ),
    )
    .unwrap();
    let dir = tmp.path().join("out");
    let first = std::process::Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["sweep", file.to_str().unwrap(), "--jobs", "1", "--out"])
        .arg(&dir)
        .env("TESSERA_PROGRESS_SECONDS", "0.2")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !dir.join("plan.json").is_file() {
        assert!(t0.elapsed().as_secs() < 60, "the first sweep wrote no plan");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let d = dir.to_str().unwrap();
    for args in [
        vec![file.to_str().unwrap(), "--force", "--out", d],
        vec!["--resume", d],
    ] {
        let o = sweep(&args);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {t}");
        assert!(
            t.contains("is in use: another tessera process is writing it"),
            "{args:?}: {t}"
        );
    }
    let out = first.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    // Not a terminal: a line per finished run, and one about every
    // TESSERA_PROGRESS_SECONDS (30 s by default) while the runs go on.
    assert_eq!(err.matches("] runs/").count(), 2, "{err}");
    assert!(
        err.contains(" 0/2 runs done"),
        "a line before the first run ends:\n{err}"
    );
    assert!(
        !dir.join(".tessera.lock").exists(),
        "the lock goes with the sweep"
    );
    let o = sweep(&["--resume", d]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

#[test]
fn a_zip_design_plans_the_listed_points_and_refuses_lists_of_unequal_length() {
    let tmp = tempfile::tempdir().unwrap();
    let registry = tessera_plugins::builtin_registry();
    let write = |name: &str, temperatures: &str| {
        let path = tmp.path().join(format!("{name}.ron"));
        std::fs::write(
            &path,
            format!(
                r#"Sweep(
    name: "{name}",
    base: "{}",
    vary: [
        (path: "cell_types.epithelial.adhesion", values: List([1.0, 2.0, 3.0])),
        (path: "monte_carlo.temperature", values: {temperatures}),
    ],
    design: Zip,
)
"#,
                tiny()
            ),
        )
        .unwrap();
        path
    };
    // Three points, pairs in list order: not the 3 × 3 grid of the same lists.
    let plan =
        tessera_campaign::sweep::plan(&write("zip", "Linear(from: 0.5, to: 1.5, count: 3)"), &registry)
            .unwrap_or_else(|e| panic!("{e}"));
    let n = tessera_campaign::sweep::Item::Number;
    let values: Vec<_> = plan.points.iter().map(|p| p.values.clone()).collect();
    assert_eq!(
        values,
        vec![vec![n(1.0), n(0.5)], vec![n(2.0), n(1.0)], vec![n(3.0), n(1.5)]]
    );
    assert!(!plan.grid, "a zip is not a grid: no heat map of it");
    // Lists of different lengths: every length named, exit 2, nothing made.
    let bad = write("unequal", "List([1.0, 2.0])");
    let out = tmp.path().join("out");
    let o = sweep(&[bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("design: `Zip` takes the i-th value of every parameter, so every list must be equally long; they have 3 for `cell_types.epithelial.adhesion`, 2 for `monte_carlo.temperature`"),
        "{t}"
    );
    assert!(!out.exists());
}
