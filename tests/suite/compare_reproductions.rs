//! `scripts/compare_reproductions.py`, the comparison of two reproductions
//! the book's Performance page uses (Welch's t over replicates), on a tiny
//! reproduction with two replicates: against itself every value is
//! identical; against a copy with planted values it reports the Welch t, the
//! relative difference, the verdicts and the claims that the test computes
//! from the planted numbers itself.

use serde_json::{json, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// python3 (the script needs nothing else: the standard library only);
/// installed with apt-get when missing, or the test fails saying why.
fn python3() -> Command {
    let present = || {
        Command::new("python3")
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !present() {
        let installed = Command::new("apt-get")
            .args(["install", "-y", "-qq", "python3"])
            .output();
        assert!(
            present(),
            "python3 is needed to run scripts/compare_reproductions.py and `apt-get install python3` did not \
             give it: {installed:?}"
        );
    }
    Command::new("python3")
}

/// The script's output comparing the reproductions in `old` and `new`.
fn compare(old: &Path, new: &Path) -> String {
    let o = python3()
        .arg(root().join("scripts/compare_reproductions.py"))
        .args([old, new])
        .output()
        .unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{:?}\n{out}\n{err}", o.status);
    out.into_owned()
}

/// Every (stage, variant, value) of the successful runs, the numbers the script reads.
fn values(report: &Value) -> BTreeSet<(String, String, String)> {
    let mut set = BTreeSet::new();
    for run in report["runs"].as_array().unwrap() {
        if !run["error"].is_null() {
            continue;
        }
        for (k, v) in run["values"].as_object().unwrap() {
            if v.is_number() {
                set.insert((
                    run["stage"].as_str().unwrap().to_string(),
                    run["variant"].as_str().unwrap().to_string(),
                    k.clone(),
                ));
            }
        }
    }
    set
}

/// Welch's t of two samples, written out: |mean a − mean b| / √(s²a/na + s²b/nb)
/// with the unbiased variances.
fn welch_t(a: &[f64], b: &[f64]) -> f64 {
    let mv = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        (m, v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0), n)
    };
    let ((ma, va, na), (mb, vb, nb)) = (mv(a), mv(b));
    (ma - mb).abs() / (va / na + vb / nb).sqrt()
}

/// Set value `key` of the run of `variant` with `seed` to `x`.
fn plant(report: &mut Value, variant: &str, seed: u64, key: &str, x: f64) {
    let run = report["runs"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|r| r["variant"] == variant && r["seed"] == seed)
        .unwrap_or_else(|| panic!("no run of {variant} with seed {seed}"));
    assert!(run["values"][key].is_number(), "{variant} has no value {key}");
    run["values"][key] = json!(x);
}

#[test]
fn compare_reproductions_reports_identical_values_and_a_planted_welch_t() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["reproduce", "--tiny", "--replicates", "2", "--jobs", "2", "--out"])
        .arg(&a)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", crate::binary::text(&o));
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("report.json")).unwrap()).unwrap();
    let all = values(&report).len();
    // The script matches verdicts by (stage, claim) and claims by id.
    let distinct = |list: &str, fields: &[&str]| {
        let keys: BTreeSet<Vec<String>> = report[list]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| fields.iter().map(|f| c[*f].to_string()).collect())
            .collect();
        keys.len()
    };
    let (verdicts, claims) = (
        distinct("comparisons", &["stage", "claim"]),
        distinct("claims", &["id"]),
    );
    assert!(
        all > 100 && verdicts > 0 && claims > 0,
        "{all} values, {verdicts} verdicts, {claims} claims"
    );

    // The same reproduction twice: nothing to test, everything identical.
    let same = compare(&a, &a);
    for line in [
        format!("values tested: 0; identical in every replicate: {all}"),
        format!("verdicts that differ: 0 of {verdicts}"),
        format!("claims that differ: 0 of {claims}"),
    ] {
        assert!(same.contains(&line), "{line:?} not in:\n{same}");
    }

    // A hand-made pair: two values of homeostasis_area's two replicates
    // planted (one |t| below 2.78, one above), the seed-2 run of the sweep's
    // area run dropped on both sides and its seed-1 value changed by a known
    // fraction, one verdict and one claim changed.
    let (mut old, mut new) = (report.clone(), report.clone());
    let keys: Vec<String> = report["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["variant"] == "homeostasis_area")
        .unwrap()["values"]
        .as_object()
        .unwrap()
        .iter()
        .filter(|(_, v)| v.is_number())
        .map(|(k, _)| k.clone())
        .collect();
    let (k1, k2) = (&keys[0], &keys[1]);
    let planted: BTreeMap<&str, ([f64; 2], [f64; 2])> = [
        (k1.as_str(), ([1.0, 2.0], [3.0, 5.0])),
        (k2.as_str(), ([1.0, 1.5], [10.0, 10.5])),
    ]
    .into();
    for (key, (o, n)) in &planted {
        for seed in [1, 2] {
            plant(&mut old, "homeostasis_area", seed, key, o[seed as usize - 1]);
            plant(&mut new, "homeostasis_area", seed, key, n[seed as usize - 1]);
        }
    }
    let (t1, t2) = (
        welch_t(&planted[k1.as_str()].0, &planted[k1.as_str()].1),
        welch_t(&planted[k2.as_str()].0, &planted[k2.as_str()].1),
    );
    assert!(
        t1 < 2.78 && t2 > 2.78,
        "t = {t1}, {t2}: the planted values miss their purpose"
    );
    let sweep = "compression_area_rate2";
    for r in [&mut old, &mut new] {
        r["runs"]
            .as_array_mut()
            .unwrap()
            .retain(|run| !(run["variant"] == sweep && run["seed"] == 2));
    }
    let k3 = "final_strain";
    plant(&mut old, sweep, 1, k3, 4.0);
    plant(&mut new, sweep, 1, k3, 5.0);
    let first = |r: &Value, list: &str, field: &str| r[list][0][field].as_str().unwrap().to_string();
    let (verdict, outcome) = (
        first(&old, "comparisons", "verdict"),
        first(&old, "claims", "outcome"),
    );
    new["comparisons"][0]["verdict"] = json!(format!("{verdict}-changed"));
    new["claims"][0]["outcome"] = json!(format!("{outcome}-changed"));
    let (po, pn) = (tmp.path().join("old"), tmp.path().join("new"));
    for (dir, r) in [(&po, &old), (&pn, &new)] {
        std::fs::create_dir(dir).unwrap();
        std::fs::write(dir.join("report.json"), r.to_string()).unwrap();
    }
    let out = compare(&po, &pn);
    let stage = |v: &Value, variant: &str| {
        v["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["variant"] == variant)
            .unwrap()["stage"]
            .as_str()
            .unwrap()
            .to_string()
    };
    let expected = [
        // Two tested values; every other value identical, the single-replicate one not.
        format!("values tested: 2; identical in every replicate: {}", all - 3),
        "|t| > 2.78: 1 of 2 (50.0 %".to_string(),
        format!(
            "largest |t| in {}: {t2:.2} (homeostasis_area {k2}: 1.25 vs 10.25)",
            stage(&old, "homeostasis_area")
        ),
        // |4 − 5| / max(|4|, |5|).
        format!("single-replicate values: 1, median relative difference 0.2, largest 0.2 ({sweep} {k3})"),
        format!("verdicts that differ: 1 of {verdicts}"),
        format!(
            "  {}: {}: {verdict} -> {verdict}-changed",
            first(&old, "comparisons", "stage"),
            first(&old, "comparisons", "claim")
        ),
        format!("claims that differ: 1 of {claims}"),
        format!(
            "  {}: {outcome} -> {outcome}-changed",
            first(&old, "claims", "id")
        ),
    ];
    for line in expected {
        assert!(out.contains(&line), "{line:?} not in:\n{out}");
    }
}
