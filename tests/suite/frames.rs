//! Frames (`tessera run --frames N`, `output.frames`): the VTU files, the
//! `.pvd`, the per-cell table, and their resumption after kill -9.
//!
//! The VTU files are read back by an independent reader: Python's own
//! `xml.etree` (standard library, nothing to install), through
//! `tests/data/read_vtu.py`, which recomputes every cell's area from the
//! points and the connectivity with the shoelace formula. Its numbers are
//! compared with `final.state.json` — written by other code (serde, from the
//! engine) — so a frame that says something else than the state fails.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tessera_core::state::{FateKind, TissueState};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tessera() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tessera"));
    c.current_dir(root());
    c
}

fn run_ok(args: &[&str], out: &Path) {
    let o = tessera().args(args).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn python() -> Command {
    // The CI image has python3 (the book's Python page needs it too); without
    // it this test fails and says so.
    let probe = Command::new("python3").arg("--version").output();
    assert!(
        probe.is_ok_and(|o| o.status.success()),
        "python3 is needed to read the frames with an independent reader; install it (apt-get install python3)"
    );
    Command::new("python3")
}

/// Every file under `dir`, recursively, by relative path.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn frames_hold_the_state_and_an_independent_reader_agrees() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    run_ok(&["run", "tests/data/turnover.ron", "--frames", "100"], &out);
    let state: TissueState =
        serde_json::from_slice(&std::fs::read(out.join("final.state.json")).unwrap()).unwrap();
    assert_eq!(state.acceptances, 3000, "the scenario runs to 3000 acceptances");

    // One frame per 100 acceptances, 0 and the end included.
    let frames: Vec<String> = (0..=30)
        .map(|k| format!("frames/frame_{}.vtu", 100 * k))
        .collect();
    let mut on_disk: Vec<String> = std::fs::read_dir(out.join("frames"))
        .unwrap()
        .map(|e| format!("frames/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    on_disk.sort_by_key(|n| {
        n.trim_start_matches("frames/frame_")
            .trim_end_matches(".vtu")
            .parse::<u64>()
            .unwrap()
    });
    assert_eq!(on_disk, frames);

    // The .pvd lists them with their times: 1.5 min per acceptance (the default).
    let pvd = std::fs::read_to_string(out.join("tissue.pvd")).unwrap();
    for (k, f) in frames.iter().enumerate() {
        let line = format!(
            "timestep=\"{}\" group=\"\" part=\"0\" file=\"{f}\"",
            100.0 * k as f64 * 1.5 / 60.0
        );
        assert!(pvd.contains(&line), "{line} not in\n{pvd}");
    }
    assert_eq!(pvd.matches("<DataSet ").count(), frames.len());

    // The last frame, read by Python's xml.etree, against the state file.
    let o = python()
        .arg(root().join("tests/data/read_vtu.py"))
        .arg(out.join("frames/frame_3000.vtu"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "read_vtu.py: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let read: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(read["time"].as_f64(), Some(75.0));
    let cells = read["cells"].as_array().unwrap();
    assert_eq!(cells.len(), state.cells.len());
    let fate_code = |k: FateKind| k.code() as i64;
    let mut seen = [0usize; 4];
    for (c, s) in cells.iter().zip(&state.cells) {
        let num = |k: &str| c[k].as_f64().unwrap();
        assert_eq!(c["id"].as_i64(), Some(s.id as i64));
        assert_eq!(
            c["parent"].as_i64(),
            Some(s.parent.map_or(-1, i64::from)),
            "cell {}",
            s.id
        );
        assert_eq!(c["fate"].as_i64(), Some(fate_code(s.fate)), "cell {}", s.id);
        seen[s.fate.code() as usize] += 1;
        // The file's own values are the engine's, written shortest-round-trip,
        // so equal up to the JSON on the way here: serde_json's default float
        // parser (no `float_roundtrip`) may be off by an ulp, hence 1e-15.
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1e-300);
        for (k, v) in [("area", s.area), ("perimeter", s.perimeter), ("energy", s.energy)] {
            assert!(
                same(num(k), v),
                "cell {}: {k} {} in the frame, {v} in the state",
                s.id,
                num(k)
            );
        }
        assert!(
            same(num("shape_index"), s.perimeter / s.area.sqrt()),
            "cell {}",
            s.id
        );
        // The polygon's area by the shoelace formula over the points, in
        // another order of summation than the engine's: to rounding, 1e-9.
        let shoelace = num("shoelace_area");
        assert!(
            (shoelace - s.area).abs() <= 1e-9 * s.area,
            "cell {}: {shoelace} vs {}",
            s.id,
            s.area
        );
        let age = (state.acceptances - s.birth) as f64 * 1.5 / 60.0;
        assert!((num("age") - age).abs() <= 1e-9 * age.max(1.0), "cell {}", s.id);
    }
    assert!(
        seen.iter().all(|&n| n > 0),
        "every fate state appears in the last frame: {seen:?}"
    );

    // The per-cell table: a header and one row per cell per frame; its last
    // frame's rows are the state's cells.
    let table = std::fs::read_to_string(out.join("cells.csv")).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header,
        [
            "acceptance",
            "hours",
            "id",
            "parent",
            "type",
            "x",
            "y",
            "centroid_x",
            "centroid_y",
            "area",
            "perimeter",
            "shape",
            "energy",
            "fate"
        ]
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let last: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == "3000").collect();
    assert_eq!(last.len(), state.cells.len());
    for (r, s) in last.iter().zip(&state.cells) {
        assert_eq!(r[2].parse::<u32>().unwrap(), s.id);
        assert_eq!(r[4], s.cell_type);
        for (col, v) in [(5, s.x), (6, s.y), (9, s.area), (12, s.energy)] {
            let t: f64 = r[col].parse().unwrap();
            assert!(
                (t - v).abs() <= 1e-15 * v.abs().max(1e-300),
                "cell {}: {} {t} vs {v}",
                s.id,
                header[col]
            );
        }
        assert_eq!(r[13], s.fate.as_str());
    }
    let frames_in_table: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(frames_in_table.len(), 31);
}

#[test]
fn kill_9_and_resume_give_the_same_frames_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    // turnover.ron, longer, with checkpoints from the start.
    let text = std::fs::read_to_string(root().join("tests/data/turnover.ron"))
        .unwrap()
        .replace("max_acceptances: Some(3000)", "max_acceptances: Some(20000)")
        .replace(
            "output: (sample_every: 100)",
            "output: (sample_every: 100, frames: Some(50), checkpoint_every: 1000, checkpoint_after_seconds: 0.0)",
        );
    assert!(text.contains("frames: Some(50)"));
    let scenario = tmp.path().join("long.ron");
    std::fs::write(&scenario, text).unwrap();
    let a = tmp.path().join("a");
    let t0 = Instant::now();
    run_ok(&["run", scenario.to_str().unwrap()], &a);
    let whole = t0.elapsed();

    let b = tmp.path().join("b");
    let mut child: std::process::Child = tessera()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&b)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill once a checkpoint exists, some way into the run, so that frames
    // and rows after the checkpoint are thrown away and made again.
    let deadline = Instant::now() + whole * 4 + Duration::from_secs(30);
    while !b.join("checkpoint.bin").exists() {
        assert!(Instant::now() < deadline, "no checkpoint appeared");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run finished before a checkpoint: lengthen it"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(whole / 5);
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run finished before the kill: lengthen it");
    assert!(!b.join("tissue.pvd").exists(), "killed before the end");
    let o = tessera().arg("resume").arg(&b).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let (ta, tb) = (tree(&a), tree(&b));
    let names = |t: &[(String, Vec<u8>)]| t.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&ta), names(&tb));
    assert!(ta.iter().filter(|(n, _)| n.starts_with("frames/")).count() > 100);
    for ((n, x), (_, y)) in ta.iter().zip(&tb) {
        assert!(x == y, "{n} differs after kill -9 and resume");
    }
}

#[test]
fn frames_zero_is_refused_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let out: PathBuf = tmp.path().join("run");
    let o = tessera()
        .args(["run", "tests/data/turnover.ron", "--frames", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--frames") && err.contains('0'), "{err}");
    assert!(!out.exists(), "nothing written");

    // The same in a scenario: the field's name and what is expected.
    let text = std::fs::read_to_string(root().join("tests/data/turnover.ron"))
        .unwrap()
        .replace(
            "output: (sample_every: 100)",
            "output: (sample_every: 100, frames: Some(0))",
        );
    let scenario = tmp.path().join("zero.ron");
    std::fs::write(&scenario, text).unwrap();
    let o = tessera()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("output.frames") && err.contains("≥ 1"), "{err}");
}
