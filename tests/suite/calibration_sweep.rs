//! Sweeps over a campaign (issue 22): the shipped calibration screen plans
//! 256 reproductions with the readings as categorical dimensions, a campaign
//! point runs a whole (tiny) reproduction with its values in every scenario
//! and its claims land in results.csv, and `tessera reproduce --set` reports
//! bad paths and values before anything runs.

use std::path::Path;
use std::process::{Command, Output};
use tessera_campaign::sweep;

fn tessera(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("tessera runs")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn the_shipped_screen_plans_256_seeded_reproductions() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/calibration_screen.ron");
    let registry = tessera_plugins::builtin_registry();
    let plan = sweep::plan(&path, &registry).unwrap_or_else(|e| panic!("{e}"));
    assert!(plan.campaign);
    assert_eq!((plan.points.len(), plan.tasks.len()), (256, 256));
    let col = |name: &str| plan.parameters.iter().position(|p| p == name).unwrap();
    let (cycle, clock) = (col("fate_cycle.cycle"), col("fate_cycle.clock"));
    for p in &plan.points {
        match &p.values[cycle] {
            sweep::Item::Number(c) => assert!(c.fract() == 0.0 && (250.0..=5000.0).contains(c), "cycle {c}"),
            other => panic!("cycle {other}"),
        }
    }
    // A two-way reading splits the unit interval at 1/2; every projection of
    // 256 Sobol points is a (0, 8, 1)-net, shifted or not, so exactly half
    // the points take each name.
    for j in clock..plan.parameters.len() {
        let first = plan
            .points
            .iter()
            .filter(|p| p.values[j] == plan.points[0].values[j])
            .count();
        assert_eq!(first, 128, "{}", plan.parameters[j]);
    }
    let args = &plan.tasks[0].args;
    assert_eq!(&args[..2], ["reproduce", "--screen"]);
    assert!(
        args.windows(2).any(|w| w == ["--set", "reference_area=Fixed"]),
        "{args:?}"
    );
    let ids: std::collections::BTreeSet<&str> = plan.points.iter().map(|p| p.id.as_str()).collect();
    assert_eq!(ids.len(), 256);
    let again = sweep::plan(&path, &registry).unwrap();
    assert_eq!(again.points, plan.points, "the design is seeded");
}

#[test]
fn a_campaign_point_is_a_reproduction_scored_by_the_claims() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("tiny_campaign.ron");
    std::fs::write(
        &file,
        format!(
            r#"Sweep(
    name: "tiny_campaign",
    campaign: Reproduce(mode: Tiny, scenarios: "{}"),
    vary: [(path: "monte_carlo.temperature", values: List([10.0, 20.0]))],
    collect: ["claims.held", "claims.not_measured", "runs.failed", "claims.H1"],
)"#,
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").display()
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = tessera(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "point,seed,monte_carlo.temperature,claims.held,claims.not_measured,runs.failed,claims.H1,status,stop_reason"
    );
    assert_eq!(lines.len(), 3, "{csv}");
    for line in &lines[1..] {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[7], "done", "{line}");
        let held: f64 = cells[3].parse().unwrap();
        let unmeasured: f64 = cells[4].parse().unwrap();
        assert!(held + unmeasured <= 31.0 && unmeasured < 31.0, "{line}");
        assert_eq!(cells[5], "0", "no run failed: {line}");
    }
    // The point's value is in every scenario of its reproduction.
    let plan = sweep::read_plan(&out).unwrap();
    let hot = plan
        .points
        .iter()
        .find(|p| p.values[0] == sweep::Item::Number(20.0))
        .unwrap();
    let run = out.join("runs").join(format!("{}-s1", hot.id));
    let report = std::fs::read_to_string(run.join("report.json")).unwrap();
    assert!(
        report.contains("\"monte_carlo.temperature\""),
        "report.json lists its edits"
    );
    for dir in [
        "homeostasis/homeostasis_area_s1",
        "table3/runs/compression_none_s1",
        "channel/channel_none_s1",
    ] {
        let resolved = std::fs::read_to_string(run.join(dir).join("scenario.resolved.ron"))
            .unwrap_or_else(|e| panic!("{dir}: {e}"));
        assert!(resolved.contains("temperature: 20.0"), "{dir}:\n{resolved}");
    }
    // Again: every point is reused, and the results are the same bytes.
    let o = tessera(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--force",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("2 reused"), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(out.join("results.csv")).unwrap(), csv);
}

#[test]
fn reproduce_set_refuses_bad_paths_and_values_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let o = tessera(&[
        "reproduce",
        "--tiny",
        "--set",
        "monte_carlo.temprature=30",
        "--set",
        "reference_area=Fxed",
        "--set",
        "fate[perimetr].params.p0=mean_circle",
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("applies to no scenario") && t.contains("`temperature`"),
        "{t}"
    );
    assert!(t.contains("valid: `TracksDomain`, `Fixed`"), "{t}");
    assert!(
        t.contains("no rule `perimetr`; valid: `none`, `random`, `area`, `perimeter`, `shape`"),
        "{t}"
    );
    assert!(!out.exists(), "nothing was written");
    let o = tessera(&[
        "reproduce",
        "--tiny",
        "--set",
        "nonsense",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("write PATH=VALUE"), "{}", text(&o));
}
