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

/// A campaign sweep file `<dir>/<name>.ron`: two points (k_BT 10 and 20),
/// each a tiny reproduction of the shipped scenarios, collecting `collect`
/// (the RON list's items).
fn tiny_campaign(dir: &Path, name: &str, collect: &str) -> std::path::PathBuf {
    let file = dir.join(format!("{name}.ron"));
    std::fs::write(
        &file,
        format!(
            r#"Sweep(
    name: "{name}",
    campaign: Reproduce(mode: Tiny, scenarios: "{}"),
    vary: [(path: "monte_carlo.temperature", values: List([10.0, 20.0]))],
    collect: [{collect}],
)"#,
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").display()
        ),
    )
    .unwrap();
    file
}

/// The plan of a shipped sweep file, `sweeps/<name>`.
fn shipped(name: &str) -> sweep::plan::Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps").join(name);
    sweep::plan(&path, &tessera_plugins::builtin_registry()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_shipped_screen_plans_256_seeded_reproductions() {
    let plan = shipped("calibration_screen.ron");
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
    let again = shipped("calibration_screen.ron");
    assert_eq!(again.points, plan.points, "the design is seeded");
}

#[test]
fn a_campaign_point_is_a_reproduction_scored_by_the_claims() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tiny_campaign(
        tmp.path(),
        "tiny_campaign",
        r#""claims.held", "claims.not_measured", "runs.failed", "claims.H1""#,
    );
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

#[test]
fn one_worker_runs_one_campaign_point_at_a_time_and_the_claims_land_in_claims_csv() {
    // A campaign point runs its reproduction on a pool of its own. The local
    // executor once ran its tasks on a rayon pool, whose worker, waiting on
    // the point's pool, stole the next point meanwhile: every point of the
    // screen started at once whatever `--jobs` said. With one worker, no
    // other unfinished point may have a directory when a point finishes.
    let tmp = tempfile::tempdir().unwrap();
    let file = tiny_campaign(tmp.path(), "two_points", r#""claims.held""#);
    let out = tmp.path().join("out");
    let registry = tessera_plugins::builtin_registry();
    let plan = sweep::plan(&file, &registry).unwrap_or_else(|e| panic!("{e}"));
    sweep::write_plan(&plan, &out, false).unwrap();
    let finished = std::sync::Mutex::new(Vec::new());
    let opts = sweep::LocalOptions {
        jobs: 1,
        ..Default::default()
    };
    sweep::run_local(&plan, &out, &opts, |task, _| {
        let mut done = finished.lock().unwrap();
        done.push(task.index);
        for other in &plan.tasks {
            if !done.contains(&other.index) {
                assert!(
                    !out.join(&other.run_dir).exists(),
                    "task {} started before task {} finished",
                    other.index,
                    task.index
                );
            }
        }
    })
    .unwrap();
    assert_eq!(
        *finished.lock().unwrap(),
        [0, 1],
        "one worker takes the tasks in order"
    );
    sweep::write_results(&plan, &out).unwrap();
    // claims.csv holds each point's verdicts as its report.json gives them.
    let claims = std::fs::read_to_string(out.join("claims.csv")).unwrap();
    let header: Vec<&str> = claims.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[..2], ["point", "held"]);
    assert_eq!(header.len(), 2 + 31, "{}", header.join(","));
    assert_eq!(claims.lines().count(), 3, "{claims}");
    for line in claims.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let report: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                out.join("runs")
                    .join(format!("{}-s1", cells[0]))
                    .join("report.json"),
            )
            .unwrap(),
        )
        .unwrap();
        let mut held = 0;
        for c in report["claims"].as_array().unwrap() {
            let id = c["id"].as_str().unwrap();
            let col = header.iter().position(|h| *h == id).unwrap();
            let want = match c["outcome"].as_str().unwrap() {
                "holds" => "1",
                "fails" => "0",
                _ => "",
            };
            held += usize::from(want == "1");
            assert_eq!(cells[col], want, "{id} of {}", cells[0]);
        }
        assert_eq!(cells[1], held.to_string());
    }
    let pairs = std::fs::read_to_string(out.join("tradeoffs.csv")).unwrap();
    assert_eq!(
        pairs.lines().next(),
        Some("a,b,points,both_hold,only_a,only_b,neither,phi")
    );
    for line in pairs.lines().skip(1) {
        let n: Vec<usize> = line
            .split(',')
            .skip(2)
            .take(5)
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(n[0], n[1] + n[2] + n[3] + n[4], "{line}");
        assert_eq!(n[0], 2, "both points measure both claims: {line}");
    }
}

/// On Slurm a campaign sweep's task time cannot come from a pilot run (a
/// point is a whole reproduction, not a scenario): without `--time` the
/// command says so and exits 2 before anything is submitted; it used to
/// fail parsing the point file as a scenario ("Unexpected field named
/// `mode`"). With `--time` the dry run writes the batch script.
#[test]
fn a_campaign_sweep_on_slurm_asks_for_time_instead_of_a_pilot() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tiny_campaign(tmp.path(), "tiny_campaign", r#""claims.held""#);
    let out = tmp.path().join("out");
    let args = |dir: &Path| {
        vec![
            "sweep".to_string(),
            file.display().to_string(),
            "--out".to_string(),
            dir.display().to_string(),
            "--executor".to_string(),
            "slurm".to_string(),
            "--dry-run".to_string(),
        ]
    };
    let a = args(&out);
    let o = tessera(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("--time MINUTES") && t.contains("campaigns"), "{t}");
    assert!(!t.contains("Unexpected field"), "{t}");
    assert!(!out.exists(), "refused before the sweep directory is created");
    let given = tmp.path().join("given");
    let mut a = args(&given);
    a.extend(["--time".to_string(), "30".to_string()]);
    let o = tessera(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let script = std::fs::read_to_string(given.join("sweep.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --time=0-00:30:00\n"), "{script}");
}

#[test]
fn the_shipped_confirmation_runs_each_chosen_point_as_it_is_and_with_both_controls() {
    let plan = shipped("calibration_confirm.ron");
    assert!(plan.campaign && !plan.grid);
    let col = |name: &str| plan.parameters.iter().position(|p| p == name).unwrap();
    let (area, means) = (col("reference_area"), col("reference_means"));
    let n = plan.points.len() / 3;
    assert!(
        n >= 1 && plan.points.len() == 3 * n,
        "{} points",
        plan.points.len()
    );
    let name = |s: &str| sweep::Item::Name(s.into());
    let relaxed = name("FromState(states/relaxed.state.json)");
    for k in 0..n {
        // As it is, then the reference-area control, then the reference-means control.
        let [as_is, tracks, state] = [k, n + k, 2 * n + k].map(|i| &plan.points[i].values);
        assert_eq!(
            (&as_is[area], &as_is[means]),
            (&name("Fixed"), &name("FromInitial"))
        );
        assert_eq!(
            (&tracks[area], &tracks[means]),
            (&name("TracksDomain"), &name("FromInitial"))
        );
        assert_eq!((&state[area], &state[means]), (&name("Fixed"), &relaxed));
        for j in (0..plan.parameters.len()).filter(|&j| j != area && j != means) {
            assert_eq!(
                (&tracks[j], &state[j]),
                (&as_is[j], &as_is[j]),
                "{}",
                plan.parameters[j]
            );
        }
    }
    for t in &plan.tasks {
        assert_eq!(t.args[0], "reproduce");
        assert!(
            !t.args.iter().any(|a| a == "--screen" || a == "--quick"),
            "the full protocol: {:?}",
            t.args
        );
        assert!(
            t.args.windows(2).any(|w| w == ["--replicates", "3"]),
            "{:?}",
            t.args
        );
    }
}

#[test]
fn the_shipped_small_p_confirmation_is_the_books_screened_schedule_in_full_with_3_replicates() {
    // The book's "Small p, short cycles" screened this point with these
    // edits (the `--set` list of its command, with the cycle-1 schedule's
    // p and cycle); the confirmation must run exactly them, with the full
    // protocol and 3 replicates — except the phantom pressure, which the
    // book's "10 of 31 claims" section finished at the paper's −1 ε (the
    // point's −1 616 collapses the phantoms).
    let plan = shipped("calibration_confirm_small_p.ron");
    assert!(plan.campaign && !plan.grid);
    assert_eq!((plan.points.len(), plan.tasks.len()), (1, 1));
    let args = &plan.tasks[0].args;
    assert_eq!(args[0], "reproduce");
    assert!(
        !args.iter().any(|a| a == "--screen" || a == "--quick"),
        "the full protocol: {args:?}"
    );
    assert!(args.windows(2).any(|w| w == ["--replicates", "3"]), "{args:?}");
    let sets: std::collections::BTreeSet<&str> = args
        .windows(2)
        .filter(|w| w[0] == "--set")
        .map(|w| w[1].as_str())
        .collect();
    let book: std::collections::BTreeSet<&str> = [
        "fate[perimeter].params.death_form=logistic",
        "fate[perimeter].params.p0=mean_circle",
        "fate[shape].params.death_form=logistic",
        "fate_cycle.clock=Acceptances",
        "fate_cycle.draw=Sequential",
        "monte_carlo.tessellation=kinetic",
        "reference_area=Fixed",
        "relaxation=Acceptances(10000)",
        "cell_types.*.adhesion=25.05027841590345",
        "cell_types.*.pressure=3572.287704483553",
        "monte_carlo.temperature=31.138258623749785",
        "fate_cycle.transition=45",
        "fate_cycle.dying_pressure=-2402.08582081832",
        "cell_types.phantom.pressure=-1",
        "fate.params.p=0.00000033",
        "fate_cycle.cycle=1",
    ]
    .into_iter()
    .collect();
    assert_eq!(sets, book);
}
