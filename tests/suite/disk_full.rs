//! A disk that fills during a run: `tessera run` on a small tmpfs that the
//! test mounts itself (it needs root, as CI has; a machine where `mount`
//! fails FAILS this test with the reason, it never skips). The run stops
//! with a clear error and the exit code of a full disk (74), its directory
//! stays resumable and holds no file that passes as complete when it is not,
//! and once there is room `tessera resume` finishes it byte-identical to an
//! uninterrupted run.

use crate::binary;
use crate::run_dirs;
use binary::{tessera, text};
use run_dirs::files_of;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A tmpfs of `size` mounted at `dir`, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Tmpfs {
        std::fs::create_dir_all(dir).unwrap();
        let o = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .output()
            .expect("`mount` runs");
        assert!(
            o.status.success(),
            "cannot mount a {size} tmpfs at {} (this test needs root): {}",
            dir.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        Tmpfs(dir.to_path_buf())
    }
    fn resize(&self, size: &str) {
        let o = Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.0)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "remount: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// 36 cells, a row every iteration (about 70 kB of time series per 1000
/// iterations) and a checkpoint (40 kB) every 100 acceptances from the
/// start: the 20 000-iteration run writes about 1.9 MB, far more than the
/// 512 kB tmpfs holds.
const SCENARIO: &str = r#"Scenario(
    name: "disk_full", seed: 5,
    boundary: (name: "box_walls", params: (width: 60.0, height: 60.0)),
    cell_types: { "epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0) },
    initial: Random(count: 36, cell_type: "epithelial"),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    fate: (name: "area", params: (p: 0.3)),
    fate_cycle: (cycle: 150, transition: 15),
    observers: [(name: "population")],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: 20000),
    output: (sample_every: 1, checkpoint_every: 100, checkpoint_after_seconds: 0.0),
)"#;

#[test]
fn a_full_disk_stops_the_run_clearly_and_resume_finishes_it_identically() {
    let root = std::env::temp_dir().join(format!("tessera-disk-full-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let scenario = root.join("disk_full.ron");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let s = scenario.display().to_string();

    // The reference, on a disk with room.
    let reference = root.join("reference");
    let o = tessera(&["run", &s, "--out", &reference.display().to_string()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let full_size: u64 = files_of(&reference).iter().map(|(_, b)| b.len() as u64).sum();
    assert!(
        full_size > 1024 * 1024,
        "the run must not fit on the tmpfs: {full_size} bytes"
    );

    let fs = Tmpfs::mount(&root.join("small"), "512k");
    let dir = root.join("small/run");
    let d = dir.display().to_string();
    let o = tessera(&["run", &s, "--out", &d]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(74), "the exit code of a full disk\n{t}");
    assert!(t.contains("error: the disk is full:"), "{t}");
    assert!(t.contains("No space left on device"), "{t}");
    assert!(t.contains(&format!("`tessera resume {d}` continues it")), "{t}");

    // Resumable, and nothing passes as complete: no summary; every file the
    // finished run also has is either the same bytes or the time series,
    // which is appended and cut back on resume; no temporaries left.
    assert!(dir.join("resume.json").is_file(), "{t}");
    assert!(
        dir.join("checkpoint.bin").is_file(),
        "a checkpoint was written before the disk filled"
    );
    assert!(!dir.join("summary.json").exists());
    let done: Vec<(String, Vec<u8>)> = files_of(&reference);
    for (name, bytes) in files_of(&dir) {
        assert!(!name.ends_with(".tmp"), "a temporary file is left: {name}");
        match name.as_str() {
            "resume.json" | "checkpoint.bin" | ".tessera.lock" => {}
            // A marker, if there was room for it, says the run failed.
            "done.json" => {
                let m = String::from_utf8_lossy(&bytes).into_owned();
                assert!(m.contains("\"exit_code\": 74") && m.contains("\"failed\""), "{m}");
            }
            "timeseries.csv" => {
                let (_, whole) = done.iter().find(|(n, _)| n == "timeseries.csv").unwrap();
                assert!(whole.starts_with(&bytes[..bytes.len().min(whole.len())]));
                assert!(bytes.len() < whole.len(), "the time series is not complete");
            }
            other => {
                let same = done.iter().any(|(n, b)| n == other && *b == bytes);
                assert!(
                    same,
                    "{other} is in the stopped run's directory but not as the finished run has it"
                );
            }
        }
    }

    // The sweep's test of a finished run says no.
    assert!(!tessera_campaign::sweep::local::is_finished(&dir));

    // Room again: resume finishes it, byte for byte the uninterrupted run.
    fs.resize("64m");
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["resume", &d])
        .env("TESSERA_PROGRESS_SECONDS", "0.01")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // `resume` without a terminal prints plain progress lines too (about
    // every 30 s by default, every 0.01 s here).
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("acceptances/s") && err.contains("ETA"), "{err}");
    let (a, b) = (files_of(&reference), files_of(&dir));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b));
    for ((n, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{n} differs from the uninterrupted run");
    }
    drop(fs);
    let _ = std::fs::remove_dir_all(&root);
}
