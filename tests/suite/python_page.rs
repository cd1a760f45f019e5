//! The book's "Analyse a run in Python" page runs: its script
//! (`book/src/scripts/analyse_run.py`) is run against a fresh short run with
//! frames, in a virtual environment this test makes and fills with pip
//! (pandas, matplotlib, meshio; kept in the target directory between runs),
//! and the numbers it computes from the files alone are checked against
//! Tessera's own. Without python3, venv or network for pip it fails and says
//! which.

use std::path::{Path, PathBuf};
use std::process::Command;

const PACKAGES: [&str; 3] = ["pandas", "matplotlib", "meshio"];

/// A Python with the page's packages, installed on first use.
fn python() -> PathBuf {
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-page-venv");
    let py = venv.join("bin/python");
    let has_all = |py: &Path| {
        Command::new(py)
            .args(["-c", "import pandas, matplotlib, meshio"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if has_all(&py) {
        return py;
    }
    let o = Command::new("python3").args(["-m", "venv"]).arg(&venv).output();
    match o {
        Err(e) => {
            panic!("python3 is needed for the book's Python page: {e} (install python3 and python3-venv)")
        }
        Ok(o) => assert!(
            o.status.success(),
            "python3 -m venv failed (install python3-venv): {}",
            String::from_utf8_lossy(&o.stderr)
        ),
    }
    let o = Command::new(&py)
        .args(["-m", "pip", "install", "--quiet"])
        .args(PACKAGES)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "pip install {} failed (network?): {}",
        PACKAGES.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(has_all(&py), "the packages do not import after pip install");
    py
}

#[test]
fn the_python_page_script_gives_our_numbers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let py = python();
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["run", "tests/data/turnover.ron", "--frames", "100", "--out"])
        .arg(&run)
        .current_dir(root)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = tmp.path().join("analysis.png");
    let o = Command::new(&py)
        .arg(root.join("book/src/scripts/analyse_run.py"))
        .arg(&run)
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "analyse_run.py: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("summary.json")).unwrap()).unwrap();
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"));
    let close = |a: f64, b: f64, what: &str| {
        // Sums and means in another order than ours: rounding only, 1e-9 relative.
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{what}: Python {a}, Tessera {b}"
        );
    };

    let n = f(&summary, "n_cells");
    assert_eq!(f(&got, "frames"), 31.0);
    assert_eq!(f(&got, "final_cells"), n);
    assert_eq!(f(&got, "vtu_cells"), n);
    let shape = &summary["observers"]["shape_statistics"];
    close(
        f(&got, "final_mean_shape"),
        f(shape, "all.shape.mean"),
        "mean shape index at the end",
    );
    close(
        f(&got, "state_total_energy"),
        f(&summary, "final_energy"),
        "total energy",
    );
    close(
        f(&got, "vtu_area_sum"),
        f(&got, "state_area_sum"),
        "frame areas (meshio) against the state's",
    );
    let pop = &summary["observers"]["population"];
    assert!(f(pop, "divisions") > 0.0 && f(pop, "deaths") > 0.0, "{pop}");
    assert_eq!(
        f(&got, "divisions"),
        f(pop, "divisions"),
        "divisions from the lineage in cells.csv"
    );
    assert_eq!(
        f(&got, "deaths"),
        f(pop, "deaths"),
        "deaths from the lineage in cells.csv"
    );
    // The MSD is ours to define here (no observer computes this one); it must be a number.
    assert!(
        f(&got, "msd_at_10h") > 0.0 && f(&got, "alive_at_10h") >= 10.0,
        "{got}"
    );
    assert_eq!(
        f(&got, "msd_cells"),
        f(&summary["observers"]["population"], "n_start")
    );
    let picture = std::fs::read(&png).unwrap();
    assert_eq!(&picture[..8], b"\x89PNG\r\n\x1a\n", "the page's plot is written");
}
