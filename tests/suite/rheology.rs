//! `tessera rheology table|sweep` end to end, on tiny compression scenarios
//! (60 cells in an 80 × 80 µm box, a few thousand Iter) written into a
//! temporary scenario directory with the shipped file names.

use std::path::Path;
use std::process::{Command, Output};

const RULES: [&str; 5] = ["area", "perimeter", "random", "shape", "none"];

fn scenario(rule: &str, stiffness: f64) -> String {
    let fate = if rule == "none" {
        "(name: \"none\")".to_string()
    } else {
        format!("(name: \"{rule}\", params: (p: 0.05))")
    };
    format!(
        r#"Scenario(
    name: "tiny_compression_{rule}",
    seed: 1,
    boundary: (name: "compressing_wall", params: (width: 80.0, height: 80.0, rate: 5.0)),
    cell_types: {{ "epithelial": (stiffness: {stiffness}, adhesion: 24.0, pressure: 1.0) }},
    initial: Random(count: 60, cell_type: "epithelial"),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    fate: {fate},
    fate_cycle: (cycle: 500, transition: 20, population_min: 0.2, population_max: 5.0),
    observers: [(name: "compression"), (name: "population")],
    monte_carlo: (temperature: 10.0, scheme: Single),
    stop: (max_iterations: 1000000, max_acceptances: Some(3000)),
    output: (sample_every: 50, pictures: false),
)
"#
    )
}

fn write_scenarios(dir: &Path) {
    for rule in RULES {
        std::fs::write(dir.join(format!("compression_{rule}.ron")), scenario(rule, 1.0)).unwrap();
        std::fs::write(
            dir.join(format!("compression_{rule}_half.ron")),
            scenario(rule, 0.5),
        )
        .unwrap();
    }
}

fn tessera(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(args)
        .output()
        .expect("tessera runs")
}

fn show(o: &Output) -> String {
    format!(
        "status {:?}\n{}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A temporary directory with the ten tiny scenarios, and `<tmp>/<out>`.
fn campaign(out: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    write_scenarios(tmp.path());
    let out = tmp.path().join(out);
    (tmp, out)
}

#[test]
fn table_runs_every_scenario_and_puts_the_paper_beside_ours() {
    let (tmp, out) = campaign("t3");
    let (sc, o) = (tmp.path().to_str().unwrap(), out.to_str().unwrap());
    let r = tessera(&[
        "rheology",
        "table",
        "--scenarios",
        sc,
        "--out",
        o,
        "--replicates",
        "1",
        "--jobs",
        "2",
    ]);
    assert!(r.status.success(), "{}", show(&r));
    // stderr is a pipe here: a plain line per finished run, the last 10/10.
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains(" 10/10 runs done"), "{err}");
    let md = std::fs::read_to_string(out.join("table3.md")).unwrap();
    // Two stiffness blocks × five rules, each row with the paper's values.
    for rule in RULES {
        assert_eq!(md.matches(&format!("| {rule} |")).count(), 2, "{md}");
    }
    assert!(
        md.contains("| 264.8 ± 53.4 |") || md.contains("| 265 ± 53 |"),
        "paper's perimeter μ: {md}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("table3.json")).unwrap()).unwrap();
    let runs = json["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 10);
    for run in runs {
        assert_eq!(run["fits"].as_array().unwrap().len(), 5, "five models per run");
        assert!(
            run["final_strain"].as_f64().unwrap() > 0.1,
            "the wall moved: {run}"
        );
    }
    // Each run directory is a normal run directory, named relative to the
    // campaign directory (which can be moved).
    assert!(out.join("runs/compression_area_s1/final.state.json").is_file());
    assert!(
        runs.iter()
            .any(|r| r["spec"]["out"] == "runs/compression_area_s1"),
        "{:?}",
        runs.iter().map(|r| &r["spec"]["out"]).collect::<Vec<_>>()
    );

    // A second campaign into the same directory is refused.
    let again = tessera(&[
        "rheology",
        "table",
        "--scenarios",
        sc,
        "--out",
        o,
        "--replicates",
        "1",
    ]);
    assert_eq!(again.status.code(), Some(2), "{}", show(&again));

    // --force --reuse fits the finished runs again without re-running them.
    let summary = out.join("runs/compression_area_s1/summary.json");
    let before = std::fs::metadata(&summary).unwrap().modified().unwrap();
    std::fs::remove_file(out.join("table3.md")).unwrap();
    let args = [
        "rheology",
        "table",
        "--scenarios",
        sc,
        "--out",
        o,
        "--replicates",
        "1",
    ];
    let refit = tessera(&[&args[..], &["--force", "--reuse"]].concat());
    assert!(refit.status.success(), "{}", show(&refit));
    assert_eq!(
        std::fs::metadata(&summary).unwrap().modified().unwrap(),
        before,
        "not re-run"
    );
    let again_md = std::fs::read_to_string(out.join("table3.md")).unwrap();
    assert_eq!(again_md.lines().count(), md.lines().count());
}

#[test]
fn sweep_writes_curves_for_every_rule_and_rate() {
    let (tmp, out) = campaign("sweep");
    let sc = tmp.path().to_str().unwrap();
    // --quick scales the run length (100 µm of wall travel / rate) by 0.1, at least 200 Iter.
    let sweep = |out: &Path, extra: &[&str]| {
        let o = out.to_str().unwrap();
        let args = [
            "rheology",
            "sweep",
            "--scenarios",
            sc,
            "--out",
            o,
            "--rates",
            "20,40",
            "--quick",
        ];
        tessera(&[&args[..], extra].concat())
    };
    let r = sweep(&out, &[]);
    assert!(r.status.success(), "{}", show(&r));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 5 * 2, "{csv}");
    for f in ["sweep_mu.svg", "sweep_eta.svg", "sweep_tau.svg"] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("strain rate"), "{f}");
        let problems = tessera_report::chart::inspect::inspect(&svg);
        assert!(problems.is_empty(), "{f}:\n{}", problems.join("\n"));
    }
    // sweep.json names each run directory relative to the sweep directory:
    // moved elsewhere, the directory reads the same, and re-collecting it
    // there (`--force --reuse`: every run reused) writes the same bytes.
    let json_text = std::fs::read_to_string(out.join("sweep.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&json_text).unwrap();
    let runs = json["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 10);
    let moved = tmp.path().join("moved");
    std::fs::rename(&out, &moved).unwrap();
    for run in runs {
        let dir = Path::new(run["spec"]["out"].as_str().unwrap());
        assert!(dir.is_relative(), "{}", run["spec"]);
        assert!(moved.join(dir).join("summary.json").is_file(), "{}", run["spec"]);
    }
    let summary = moved
        .join(runs[0]["spec"]["out"].as_str().unwrap())
        .join("summary.json");
    let before = std::fs::metadata(&summary).unwrap().modified().unwrap();
    let r = sweep(&moved, &["--force", "--reuse"]);
    assert!(r.status.success(), "{}", show(&r));
    assert_eq!(
        std::fs::metadata(&summary).unwrap().modified().unwrap(),
        before,
        "not re-run"
    );
    assert_eq!(
        std::fs::read_to_string(moved.join("sweep.json")).unwrap(),
        json_text,
        "sweep.json of the moved directory"
    );

    // Bad flags and a broken scenario are reported together, before any
    // run, and nothing is created.
    std::fs::write(tmp.path().join("compression_shape.ron"), "Scenario(").unwrap();
    let fresh = tmp.path().join("fresh");
    let bad = tessera(&[
        "rheology",
        "sweep",
        "--scenarios",
        sc,
        "--out",
        fresh.to_str().unwrap(),
        "--rates",
        "0,2,NaN",
        "--jobs",
        "0",
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", show(&bad));
    let err = String::from_utf8_lossy(&bad.stderr);
    for what in [
        "--rates: 0 is not a strain rate",
        "--rates: NaN is not a strain rate",
        "--jobs must be at least 1",
        "compression_shape.ron:1:",
    ] {
        assert!(err.contains(what), "{what:?} not reported:\n{err}");
    }
    assert!(!fresh.exists(), "the output directory was created");
}

#[test]
fn bench_accuracy_quick_writes_its_table_and_charts_into_a_new_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("nested/accuracy");
    let r = tessera(&["bench", "accuracy", "--quick", "--out", out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", show(&r));
    let md = std::fs::read_to_string(out.join("accuracy.md")).unwrap();
    for method in [
        "single, 0.5 µm",
        "collective 20 %",
        "single, 2 µm",
        "full rebuild",
        "collective 1 %, 0.5 µm, kinetic",
        "single, 0.5 µm, kinetic, sweep",
    ] {
        assert!(md.contains(method), "{method} missing:\n{md}");
    }
    for f in [
        "accuracy_shape_mean.svg",
        "accuracy_shape_sd.svg",
        "accuracy_energy.svg",
        "accuracy_alpha.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(svg.starts_with("<svg"), "{f}");
        let problems = tessera_report::chart::inspect::inspect(&svg);
        assert!(problems.is_empty(), "{f}:\n{}", problems.join("\n"));
    }
    // The tissue is the shipped scenario's (900 cells), and α is measured.
    assert!(md.contains("homeostasis_equilibrated_none, N = 900"), "{md}");
    assert!(md.contains("RMS err α"), "{md}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("accuracy.json")).unwrap()).unwrap();
    let alpha = json["reference"]["alpha"].as_f64().unwrap();
    // Generators of a caged tissue: sub-ballistic, and they do move.
    assert!(alpha > 0.0 && alpha < 2.0, "{alpha}");
}

#[test]
fn bench_accuracy_rejects_a_missing_or_invalid_scenario_without_panicking() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.ron");
    std::fs::write(&bad, "Scenario(name: \"x\")").unwrap();
    for scenario in [tmp.path().join("missing.ron"), bad] {
        let r = tessera(&[
            "bench",
            "accuracy",
            "--quick",
            "--scenario",
            scenario.to_str().unwrap(),
            "--out",
            tmp.path().join("out").to_str().unwrap(),
            "--force",
        ]);
        assert_eq!(r.status.code(), Some(2), "{}", show(&r));
        assert!(
            String::from_utf8_lossy(&r.stderr).contains("error:"),
            "{}",
            show(&r)
        );
    }
}
