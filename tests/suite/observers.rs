//! End to end: the measurement observers and their plots in a run directory.

use std::path::Path;

fn run_into(dir: &Path) -> tessera_runner::RunOutcome {
    let loaded = tessera_scenario::load(Path::new("tests/data/observers.ron")).expect("scenario loads");
    tessera_runner::run(loaded, dir, false, |_| true).expect("run succeeds")
}

#[test]
fn observers_write_finite_summaries_tables_and_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let outcome = run_into(&dir);

    for name in ["population.svg", "turnover.svg", "speed.svg", "msd.svg"] {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(svg.starts_with("<svg"), "{name} is not SVG");
        assert!(svg.trim_end().ends_with("</svg>"), "{name} is truncated");
        assert!(!svg.contains("NaN"), "{name} has NaN coordinates");
        let problems = tessera_report::chart::inspect::inspect(&svg);
        assert!(problems.is_empty(), "{name}:\n{}", problems.join("\n"));
    }

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let obs = &json["observers"];
    let finite = |o: &str, k: &str| -> f64 {
        let v = obs[o][k]
            .as_f64()
            .unwrap_or_else(|| panic!("{o}.{k} missing in {}", obs[o]));
        assert!(v.is_finite(), "{o}.{k} = {v}");
        v
    };
    // Population without a fate rule: constant, no events.
    assert_eq!(finite("population", "final_rel"), 1.0);
    assert_eq!(finite("population", "min_rel"), 1.0);
    assert_eq!(finite("population", "max_rel"), 1.0);
    assert_eq!(finite("population", "deaths"), 0.0);
    assert_eq!(finite("population", "divisions"), 0.0);
    assert_eq!(finite("population", "turnover"), 0.0);
    assert_eq!(finite("population", "final_n"), 100.0);
    // Speed: one interval per 100 acceptances.
    let acceptances = json["acceptances"].as_u64().unwrap();
    assert_eq!(finite("speed", "intervals"), (acceptances / 100) as f64);
    assert!(finite("speed", "mean") > 0.0);
    assert!(finite("speed", "mean.epithelial") > 0.0);
    // MSD: three windows of 600 acceptances fit, with their curves in msd.csv, not the summary.
    assert!(
        acceptances >= 1800,
        "the scenario must cover the three MSD windows ({acceptances})"
    );
    assert_eq!(finite("msd", "windows_completed"), 3.0);
    for k in 1..=3 {
        assert!(finite("msd", &format!("window{k}.K_alpha")) > 0.0);
        let a = finite("msd", &format!("window{k}.alpha"));
        assert!(a > 0.0 && a < 2.5, "α = {a}");
        assert!(finite("msd", &format!("window{k}.r2")) <= 1.0);
    }
    let msd_keys = obs["msd"].as_object().unwrap();
    assert!(msd_keys.keys().all(|k| !k.starts_with("curve.")));
    assert!(msd_keys.values().all(|v| v.as_f64().is_some_and(f64::is_finite)));

    let csv = std::fs::read_to_string(dir.join("msd.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("window,t_hours,msd,cells"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3 * 8, "8 lags in each of 3 windows");
    assert!(rows.iter().all(|r| r[1] > 0.0 && r[2] > 0.0 && r[3] == 100.0));

    let header = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let header = header.lines().next().unwrap().to_string();
    for c in ["n_cells_rel", "deaths", "divisions", "speed", "speed_mean"] {
        assert!(
            header.split(',').any(|h| h == c),
            "column {c} missing in {header}"
        );
    }
    assert_eq!(outcome.summary.observers["msd"].len(), msd_keys.len());
}

#[test]
fn same_seed_gives_byte_identical_measurements_and_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    run_into(&a);
    run_into(&b);
    for name in [
        "timeseries.csv",
        "summary.json",
        "msd.csv",
        "population.svg",
        "turnover.svg",
        "speed.svg",
        "msd.svg",
    ] {
        assert_eq!(
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
            "{name} differs"
        );
    }
}

#[test]
fn scenarios_without_measurement_observers_get_no_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("tiny");
    let loaded = tessera_scenario::load(Path::new("tests/data/tiny.ron")).unwrap();
    tessera_runner::run(loaded, &dir, false, |_| true).unwrap();
    for name in [
        "population.svg",
        "turnover.svg",
        "speed.svg",
        "msd.svg",
        "msd.csv",
    ] {
        assert!(!dir.join(name).exists(), "{name} written without its observer");
    }
}

#[test]
fn with_a_fate_rule_population_counts_balance() {
    // The same tissue under the random rule: every death removes one cell and
    // every division adds one, so N_end = N_start + divisions − deaths.
    let path = Path::new("tests/data/observers.ron");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace(
            r#"fate: (name: "none")"#,
            r#"fate: (name: "random", params: (p: 0.01))"#,
        )
        .replace("max_iterations: 20000", "max_iterations: 30000");
    let registry = tessera_plugins::builtin_registry();
    let loaded = tessera_scenario::load_str(
        &text,
        path,
        Path::new("tests/data"),
        &tessera_scenario::Overrides::default(),
        &registry,
    )
    .unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("fate");
    let outcome = tessera_runner::run(loaded, &dir, false, |_| true).unwrap();
    let p = &outcome.summary.observers["population"];
    let (deaths, divisions, n0) = (p["deaths"], p["divisions"], p["n_start"]);
    assert!(deaths > 0.0 && divisions > 0.0, "{p:?}");
    assert_eq!(n0, 100.0);
    assert_eq!(p["final_n"], n0 + divisions - deaths);
    assert_eq!(p["final_n"], outcome.summary.n_cells as f64);
    assert_eq!(p["turnover"], (deaths + divisions) / n0);
    assert!(p["min_rel"] <= p["final_rel"] && p["final_rel"] <= p["max_rel"]);

    // Time series: N/N_start matches n_cells, the counters never decrease and
    // balance at every row.
    let ts = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = ts.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (n, rel, d, v) = (
        col("n_cells"),
        col("n_cells_rel"),
        col("deaths"),
        col("divisions"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    for w in rows.windows(2) {
        assert!(w[1][d] >= w[0][d] && w[1][v] >= w[0][v]);
    }
    for r in &rows {
        assert_eq!(r[rel], r[n] / n0);
        assert_eq!(r[n], n0 + r[v] - r[d]);
    }
    // Cells alive at the window start only: with turnover the tracked count varies.
    let m = &outcome.summary.observers["msd"];
    assert!(
        m["window1.alpha"].is_finite() && m["window3.K_alpha"].is_finite(),
        "{m:?}"
    );
    let s = &outcome.summary.observers["speed"];
    assert!(s["mean"] > 0.0 && s["mean"].is_finite());
}
