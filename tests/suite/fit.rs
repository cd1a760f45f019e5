//! End-to-end tests of `tessera fit`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// What one `tessera` invocation did.
struct Ran {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

impl Ran {
    fn ok(&self) -> bool {
        self.code == Some(0)
    }
}

impl std::fmt::Display for Ran {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "exit {:?}\n--- stdout\n{}\n--- stderr\n{}",
            self.code, self.stdout, self.stderr
        )
    }
}

fn tessera<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Ran {
    let o: Output = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("tessera runs");
    Ran {
        code: o.status.code(),
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

const MU: f64 = 2.0; // pN/nm
const ETA: f64 = 400.0; // pN·Iter/nm
const RATE: f64 = 2.0; // nm/Iter

/// Maxwell energy (Table 2, model 1), pN·nm.
fn maxwell(t: f64) -> f64 {
    0.5 * MU * (RATE * ETA / MU * (1.0 - (-MU * t / ETA).exp())).powi(2)
}

/// Deterministic pseudo-noise in [−1, 1] (a sine hash; no RNG needed).
fn wiggle(i: usize) -> f64 {
    let v = (i as f64 * 12.9898).sin() * 43758.5453;
    2.0 * (v - v.floor()) - 1.0
}

/// A CSV `time,energy,cells` of a Maxwell trace with ±0.5 % noise, from t = 0
/// (E = 0 exactly) to 1500 Iter, shifted by (`dx`, `dy`) and energies divided by `per_unit`.
fn maxwell_csv(dir: &Path, name: &str, dx: f64, dy: f64, per_unit: f64) -> PathBuf {
    let mut s = String::from("time,energy,cells\n");
    for i in 0..=150 {
        let t = 10.0 * i as f64;
        let e = if i == 0 {
            0.0
        } else {
            maxwell(t) * (1.0 + 0.005 * wiggle(i))
        };
        s.push_str(&format!("{},{},900\n", t + dx, e / per_unit + dy));
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

/// `tessera fit CSV --x X --y Y --strain-rate RATE --out OUT EXTRA…`.
fn fit_cols(csv: &Path, out: &Path, cols: (&str, &str), rate: &str, extra: &[&str]) -> Ran {
    let mut args: Vec<String> = vec!["fit".into(), csv.display().to_string()];
    for (flag, v) in [("--x", cols.0), ("--y", cols.1), ("--strain-rate", rate)] {
        args.extend([flag.to_string(), v.to_string()]);
    }
    args.extend(["--out".to_string(), out.display().to_string()]);
    args.extend(extra.iter().map(|s| s.to_string()));
    tessera(&args)
}

/// The usual fit of a `time,energy` file at ε̇ = 2 nm/Iter.
fn fit(csv: &Path, out: &Path, extra: &[&str]) -> Ran {
    fit_cols(csv, out, ("time", "energy"), "2", extra)
}

fn fit_json(dir: &Path) -> serde_json::Value {
    let s = std::fs::read_to_string(dir.join("fit.json")).unwrap();
    serde_json::from_str(&s).expect("fit.json is JSON")
}

fn param(v: &serde_json::Value, model: usize, name: &str) -> f64 {
    v[model - 1]["params"][name]
        .as_f64()
        .unwrap_or_else(|| panic!("model {model} {name}: {v}"))
}

#[test]
fn fit_writes_json_and_svg_deterministically() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = maxwell_csv(tmp.path(), "trace.csv", 0.0, 0.0, 1.0);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for d in [&a, &b] {
        let o = fit(&csv, d, &[]);
        assert!(o.ok(), "{}", o);
        let out = o.stdout.clone();
        assert!(
            out.contains("model 1 maxwell") && out.contains("ACCEPTED"),
            "{out}"
        );
    }
    let ja = std::fs::read(a.join("fit.json")).unwrap();
    assert_eq!(
        ja,
        std::fs::read(b.join("fit.json")).unwrap(),
        "fit.json differs between identical runs"
    );
    assert_eq!(
        std::fs::read(a.join("fit.svg")).unwrap(),
        std::fs::read(b.join("fit.svg")).unwrap()
    );
    let raw = String::from_utf8(ja).unwrap();
    assert!(
        !raw.contains("NaN") && !raw.contains(": inf") && !raw.contains("Infinity"),
        "{raw}"
    );

    let v = fit_json(&a);
    let list = v.as_array().expect("a list");
    assert_eq!(list.len(), 5);
    for (i, m) in list.iter().enumerate() {
        assert_eq!(m["model"].as_u64(), Some(i as u64 + 1));
        for key in ["name", "params", "ci95", "adj_r2", "accepted"] {
            assert!(m.get(key).is_some(), "model {} lacks `{key}`: {m}", i + 1);
        }
        // Every parameter has an interval entry.
        for (name, _) in m["params"].as_object().unwrap() {
            assert_eq!(m["ci95"][name].as_array().map(Vec::len), Some(2), "{m}");
        }
    }
    // Model 1 recovers the truth: ±0.5 % noise, the 95 % interval is a fraction of a percent;
    // 2 % is far outside any plausible interval and far inside any sensible fit.
    assert_eq!(v[0]["accepted"], true, "{}", v[0]);
    assert!((param(&v, 1, "mu") / MU - 1.0).abs() < 0.02, "{}", v[0]);
    assert!((param(&v, 1, "eta") / ETA - 1.0).abs() < 0.02, "{}", v[0]);
    let ci = v[0]["ci95"]["mu"].as_array().unwrap();
    assert!(ci[0].as_f64().unwrap() < param(&v, 1, "mu") && param(&v, 1, "mu") < ci[1].as_f64().unwrap());
    // τ_r = η/μ in Iter and hours (1.5 min per Iter); μ in Pa with L = 10 µm (×100).
    let tau = v[0]["tau_r"]["value"].as_f64().unwrap();
    assert!((tau - param(&v, 1, "eta") / param(&v, 1, "mu")).abs() < 1e-9 * tau);
    assert!((v[0]["tau_r_hours"]["value"].as_f64().unwrap() - tau * 1.5 / 60.0).abs() < 1e-9 * tau);
    let pa = &v[0]["converted"]["mu"][0];
    assert_eq!(pa["unit"], "Pa");
    assert!((pa["value"].as_f64().unwrap() - 100.0 * param(&v, 1, "mu")).abs() < 1e-9);
    // Models 2, 4, 5: flagged, with a reason, unbounded intervals written as null.
    for m in [2, 4, 5] {
        let o = &v[m - 1];
        assert_eq!(o["accepted"], false, "{o}");
        assert!(o["reason"].as_str().unwrap().contains("unidentifiable"), "{o}");
        let any_null = o["ci95"]
            .as_object()
            .unwrap()
            .values()
            .any(|c| c[0].is_null() && c[1].is_null());
        assert!(any_null, "{o}");
    }
    let svg = std::fs::read_to_string(a.join("fit.svg")).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("1 maxwell") && svg.contains("5 dashpot_spring_constant_force")
    );
    let problems = tessera_report::chart::inspect::inspect(&svg);
    assert!(problems.is_empty(), "fit.svg:\n{}", problems.join("\n"));
}

#[test]
fn refuses_a_non_empty_out_dir_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = maxwell_csv(tmp.path(), "trace.csv", 0.0, 0.0, 1.0);
    let out = tmp.path().join("out");
    assert!(fit(&csv, &out, &[]).ok());
    let o = fit(&csv, &out, &[]);
    assert_eq!(o.code, Some(2), "{}", o);
    assert!(o.stderr.clone().contains("--force"), "{}", o);
    let o = fit(&csv, &out, &["--force"]);
    assert!(o.ok(), "{}", o);
}

#[test]
fn energy_scale_and_first_row_shift_map_units() {
    let tmp = tempfile::tempdir().unwrap();
    let plain = maxwell_csv(tmp.path(), "plain.csv", 0.0, 0.0, 1.0);
    // The same trace, starting at x = 1000 with an energy offset, in units of 10 pN·nm.
    let shifted = maxwell_csv(tmp.path(), "shifted.csv", 1000.0, -5000.0, 10.0);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    assert!(fit(&plain, &a, &[]).ok());
    let o = fit(
        &shifted,
        &b,
        &["--zero-at-first-row", "--energy-unit-pn-nm", "10"],
    );
    assert!(o.ok(), "{}", o);
    let (va, vb) = (fit_json(&a), fit_json(&b));
    for (m, name) in [(1, "mu"), (1, "eta"), (3, "mu1"), (3, "eta")] {
        let (x, y) = (param(&va, m, name), param(&vb, m, name));
        assert!((x / y - 1.0).abs() < 1e-6, "model {m} {name}: {x} vs {y}");
    }
    // Without the scale, energies are 10× smaller: μ and η scale by 1/10 (E is
    // homogeneous of degree 1 in (μ, η) at fixed τ = η/μ), τ_r does not change.
    let c = tmp.path().join("c");
    assert!(fit(&shifted, &c, &["--zero-at-first-row"]).ok());
    let vc = fit_json(&c);
    assert!((param(&vc, 1, "mu") * 10.0 / param(&va, 1, "mu") - 1.0).abs() < 1e-6);
    let (ta, tc) = (
        va[0]["tau_r"]["value"].as_f64().unwrap(),
        vc[0]["tau_r"]["value"].as_f64().unwrap(),
    );
    assert!((ta / tc - 1.0).abs() < 1e-6);
}

fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn bad(csv: &Path, extra: &[&str]) -> String {
    let out = csv.with_extension("out");
    let o = fit(csv, &out, extra);
    assert_eq!(o.code, Some(2), "{}", o);
    assert!(!out.join("fit.json").exists(), "wrote output for bad input");
    o.stderr.clone()
}

#[test]
fn unknown_columns_are_listed() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = maxwell_csv(tmp.path(), "trace.csv", 0.0, 0.0, 1.0);
    let o = fit_cols(&csv, Path::new("/nonexistent/x"), ("tme", "enrgy"), "2", &[]);
    assert_eq!(o.code, Some(2), "{}", o);
    let err = o.stderr.clone();
    for want in [
        "unknown column `tme`",
        "unknown column `enrgy`",
        "the columns are: time, energy, cells",
    ] {
        assert!(err.contains(want), "missing `{want}`:\n{err}");
    }
}

#[test]
fn bad_values_are_reported_together_with_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let body = "time,energy\n0,0\n1,abc\n2,1\n3,NaN\n\n4,inf\n4,2\n5,3\n6,4\n7\n8,5\n";
    let csv = write(tmp.path(), "bad.csv", body);
    let err = bad(&csv, &["--energy-unit-pn-nm", "-1"]);
    let f = csv.display().to_string();
    for want in [
        format!("{f}:3: `abc` in column `energy` is not a number"),
        format!("{f}:5: y is NaN"),
        format!("{f}:7: y is inf"),
        format!("{f}:8: time (x) must increase strictly"),
        format!("{f}:11: 1 field(s), but the header has 2"),
        "--energy-unit-pn-nm = -1".to_string(),
    ] {
        assert!(err.contains(&want), "missing `{want}`:\n{err}");
    }
}

#[test]
fn too_few_points_constant_data_bad_rate_and_missing_file_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let few = write(tmp.path(), "few.csv", "time,energy\n0,0\n1,1\n2,4\n");
    assert!(bad(&few, &[]).contains("3 data point(s); a fit needs at least 6"));
    let flat = write(
        tmp.path(),
        "flat.csv",
        "time,energy\n0,7\n1,7\n2,7\n3,7\n4,7\n5,7\n6,7\n",
    );
    assert!(bad(&flat, &[]).contains("every y is 7"));
    let csv = maxwell_csv(tmp.path(), "trace.csv", 0.0, 0.0, 1.0);
    let r = fit_cols(&csv, &tmp.path().join("o"), ("time", "energy"), "0", &[]);
    assert_eq!(r.code, Some(2), "{}", r);
    assert!(r.stderr.contains("strain rate 0"), "{r}");
    let missing = tmp.path().join("missing.csv");
    let err = bad(&missing, &[]);
    assert!(
        err.contains("cannot read") && err.contains("missing.csv"),
        "{err}"
    );
}

/// One of our own energy traces (a short relaxation run, which no
/// compression model describes) goes through without a crash or NaN.
#[test]
fn fits_a_tessera_timeseries() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let (r, scenario) = (run.display().to_string(), "tests/data/tiny.ron");
    let o = tessera(&["run", scenario, "--out", r.as_str()]);
    assert!(o.ok(), "{}", o);
    let csv = run.join("timeseries.csv");
    let out = tmp.path().join("fit");
    let o = fit_cols(
        &csv,
        &out,
        ("acceptances", "energy"),
        "1",
        &["--zero-at-first-row"],
    );
    assert!(o.ok(), "{}", o);
    let raw = std::fs::read_to_string(out.join("fit.json")).unwrap();
    assert!(!raw.contains("NaN"), "{raw}");
    let v: serde_json::Value = serde_json::from_str(&raw).unwrap();
    // A relaxing (decreasing) energy is not a compression response: nothing is accepted, all say why.
    for m in v.as_array().unwrap() {
        assert_eq!(m["accepted"], false, "{m}");
        assert!(m["reason"].as_str().is_some_and(|r| !r.is_empty()), "{m}");
    }
}
