//! `tessera reproduce` end to end in its tiny mode (two rules, one sweep
//! rate, a few hundred acceptances per run, on the shipped scenarios).

use std::path::Path;
use std::process::Command;
use tessera_campaign::reproduce::{reproduce, Config, Mode, ReproduceError, Stage, Verdict, STAGES};

fn tiny(out: &Path) -> Config {
    let mut c = Config::new("scenarios", out, Mode::Tiny);
    c.jobs = Some(2);
    c
}

#[test]
fn tiny_reproduction_writes_every_stage_and_is_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let first = reproduce(&tiny(&a), |_| {}).unwrap();
    // Same configuration and seeds, one thread instead of two: same bytes.
    let mut one = tiny(&b);
    one.jobs = Some(1);
    reproduce(&one, |_| {}).unwrap();
    let json_a = std::fs::read_to_string(a.join("report.json")).unwrap();
    let json_b = std::fs::read_to_string(b.join("report.json")).unwrap();
    assert_eq!(json_a, json_b, "same seeds must give an identical report.json");

    for f in [
        "report.md",
        "report.json",
        "timing.json",
        "homeostasis_population.svg",
    ] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    // Every figure is a chart a person can read.
    let mut figures = 0;
    for e in std::fs::read_dir(&a).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "svg") {
            let problems = tessera_report::chart::inspect::inspect(&std::fs::read_to_string(&path).unwrap());
            assert!(
                problems.is_empty(),
                "{}:\n{}",
                path.display(),
                problems.join("\n")
            );
            figures += 1;
        }
    }
    assert_eq!(
        figures, 8,
        "population, Table 3, three sweep charts, channel, demixing, mixing"
    );
    let md = std::fs::read_to_string(a.join("report.md")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&json_a).unwrap();
    for stage in STAGES {
        assert!(
            md.contains(&format!("## {}", stage.title())),
            "report.md lacks {stage:?}"
        );
        let key = serde_json::to_value(stage).unwrap();
        assert!(
            report["runs"]
                .as_array()
                .unwrap()
                .iter()
                .any(|r| r["stage"] == key),
            "report.json has no run of {stage:?}"
        );
    }
    // Tiny: 1 initial + 2 rules × (homeostasis, channel, demixing, mixing)
    // + 2 rules × 2 stiffnesses (Table 3) + 2 rules × 1 rate (sweep).
    assert_eq!(first.report.runs.len(), 1 + 8 + 4 + 2);
    // The paper's initial-optimisation numbers are compared (three means,
    // three kurtoses), each measured.
    let initial: Vec<_> = first
        .report
        .comparisons
        .iter()
        .filter(|c| c.stage == Stage::Initial)
        .collect();
    assert_eq!(initial.len(), 6);
    assert!(initial.iter().all(|c| c.verdict != Verdict::NotMeasured));
    assert!(initial.iter().any(|c| c.paper == "105.7"));
    // The α comparison counts every MSD window the homeostasis runs fitted:
    // the `msd` observer numbers its windows from 1, so an off-by-one in
    // the report (windows 0–3) would drop the last one and count fewer.
    let fitted: usize = ["area", "none"]
        .iter()
        .map(|r| {
            let s: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(a.join(format!("homeostasis/homeostasis_{r}_s1/summary.json")))
                    .unwrap(),
            )
            .unwrap();
            (1..=4)
                .filter(|k| s["observers"]["msd"][format!("window{k}.alpha")].is_number())
                .count()
        })
        .sum();
    assert!(fitted > 0, "the tiny homeostasis runs fit no MSD window");
    let alpha = first
        .report
        .comparisons
        .iter()
        .find(|c| c.stage == Stage::Homeostasis && c.claim.contains("α < 1"))
        .expect("an α comparison");
    assert!(
        alpha.ours.ends_with(&format!("({fitted} fits)")),
        "{} (expected {fitted} fits)",
        alpha.ours
    );
    // Every ordinary run succeeded and left its run directory.
    for r in first
        .report
        .runs
        .iter()
        .filter(|r| !matches!(r.stage, Stage::Table3 | Stage::Sweep))
    {
        assert!(r.error.is_none(), "{}: {:?}", r.dir, r.error);
        assert!(a.join(&r.dir).join("summary.json").is_file());
    }
}

/// Every bad flag and every scenario that cannot be loaded is reported in
/// one error, before anything is run or written.
#[test]
fn every_scenario_problem_is_reported_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = tmp.path().join("scenarios");
    copy_dir(Path::new("scenarios"), &scenarios);
    std::fs::remove_file(scenarios.join("mixing_none.ron")).unwrap();
    let broken = scenarios.join("homeostasis_area.ron");
    let text = std::fs::read_to_string(&broken)
        .unwrap()
        .replace("temperature", "temprature");
    std::fs::write(&broken, text).unwrap();
    let out = tmp.path().join("out");
    let mut cfg = Config::new(&scenarios, &out, Mode::Tiny);
    cfg.jobs = Some(0);
    let err = reproduce(&cfg, |_| {}).unwrap_err();
    let ReproduceError::Config(problems) = &err else {
        panic!("expected the collected problems, got {err}");
    };
    assert!(err.is_bad_input());
    let all = problems.join("\n");
    assert_eq!(problems.len(), 3, "{all}");
    assert!(all.contains("--jobs must be at least 1"), "{all}");
    assert!(all.contains("mixing_none.ron: cannot read"), "{all}");
    assert!(
        all.contains("homeostasis_area.ron:") && all.contains("temprature"),
        "{all}"
    );
    assert!(!out.exists(), "the output directory was created");

    let missing = Config::new(tmp.path().join("nowhere"), &out, Mode::Tiny);
    let err = reproduce(&missing, |_| {}).unwrap_err();
    assert!(err.to_string().contains("is not a directory"), "{err}");
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

/// The number of times the reproduction in `stderr` was planned (the
/// library's debug event, logged with [`PLAN_LOG`]).
pub fn plannings(stderr: &str) -> usize {
    stderr.matches("planned the reproduction").count()
}

/// `RUST_LOG` that logs each planning of a reproduction and nothing else.
pub const PLAN_LOG: &str = "tessera_campaign::reproduce::plan=debug";

/// `tessera reproduce` plans the set once: the CLI finds every problem
/// before it locks the output directory and then runs that plan, neither
/// planning again nor checking the directory again.
#[test]
fn the_cli_plans_a_reproduction_once() {
    let tmp = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["reproduce", "--tiny", "--out"])
        .arg(tmp.path().join("r"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RUST_LOG", PLAN_LOG)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(tmp.path().join("r/report.json").is_file(), "{err}");
    assert_eq!(plannings(&err), 1, "{err}");
}

#[test]
fn a_non_empty_output_directory_is_refused_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("keep.txt"), "x").unwrap();
    let err = reproduce(&tiny(tmp.path()), |_| {}).unwrap_err();
    assert!(matches!(err, ReproduceError::Out(_)), "{err}");
    assert!(err.is_bad_input());
    // Nothing was written next to the existing file.
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);

    let out = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["reproduce", "--quick", "--out"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("not empty"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);
}

#[test]
fn zero_replicates_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let mut c = tiny(&tmp.path().join("o"));
    c.replicates = 0;
    let err = reproduce(&c, |_| {}).unwrap_err();
    assert!(err.is_bad_input());
    assert!(!tmp.path().join("o").exists());
}

/// `tessera reproduce` without a terminal prints a line per finished run and
/// one about every `TESSERA_PROGRESS_SECONDS` (30 s by default) between them;
/// while it runs, a second reproduction into its directory is refused (exit
/// 2); SIGTERM stops it cleanly (the running run checkpoints, no other
/// starts, no report, exit 75) and `--resume` finishes it into the report an
/// uninterrupted reproduction writes, byte for byte.
#[test]
fn sigterm_stops_a_reproduction_and_resume_finishes_it_identically() {
    use std::io::BufRead;
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let reproduce = |out: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_tessera"));
        c.args(["reproduce", "--tiny", "--jobs", "1", "--out"])
            .arg(out)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("TESSERA_PROGRESS_SECONDS", "0.05");
        c
    };
    let o = reproduce(&a).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    let runs: usize = out
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{out}"));
    // One line per finished run, and the lines between them.
    let lines = err.lines().filter(|l| l.contains(" runs done")).count();
    assert!(lines > runs, "{lines} progress lines for {runs} runs:\n{err}");

    let mut child = reproduce(&b)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        let mut all = String::new();
        for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line.clone());
            all.push_str(&line);
            all.push('\n');
        }
        all
    });
    // Once the second run has finished, the third is running.
    let mut seen = Vec::new();
    while let Ok(line) = rx.recv() {
        let second = line.contains(&format!(" 2/{runs} runs done"));
        seen.push(line);
        if second {
            break;
        }
    }
    // While it runs, a second reproduction into its directory is refused,
    // whether it would resume it or start over.
    for extra in ["--resume", "--force"] {
        let o = reproduce(&b).arg(extra).output().unwrap();
        let t = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra}: {t}");
        assert!(
            t.contains("is in use: another tessera process is writing it"),
            "{extra}: {t}"
        );
    }
    let st = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let status = child.wait().unwrap();
    let err = reader.join().unwrap();
    assert_eq!(status.code(), Some(75), "{}\n{err}", seen.join("\n"));
    assert!(
        err.contains("interrupted:") && err.contains("--resume` finishes it"),
        "{err}"
    );
    assert!(
        !b.join("report.json").exists(),
        "an interrupted reproduction writes no report"
    );

    let o = reproduce(&b).arg("--resume").output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(a.join("report.json")).unwrap(),
        std::fs::read_to_string(b.join("report.json")).unwrap(),
        "the resumed reproduction's report differs from the uninterrupted one's"
    );
    assert!(
        !b.join(".tessera.lock").exists(),
        "the lock goes with the reproduction"
    );
}
