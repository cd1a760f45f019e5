//! A closed standard output (`tessera plugins | head -1`, an example into
//! `head`) ends the program quietly, as it ends `yes | head`: no panic
//! "failed printing to stdout: Broken pipe", and either success or death by
//! SIGPIPE (`tessera_runner::ending::closed_stdout_ends_process`).
//!
//! Each program writes into a pipe whose reading end is closed before it
//! starts, so its first write fails whatever the timing.

use std::os::unix::process::ExitStatusExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Run `cmd` with its stdout a pipe nobody reads; the failure, if any.
fn into_closed_pipe(mut cmd: Command) -> Result<(), String> {
    let (reader, writer) = std::io::pipe().map_err(|e| e.to_string())?;
    drop(reader);
    let out = cmd
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .map_err(|e| format!("{cmd:?}: {e}"))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    let quiet_end = out.status.success() || out.status.signal() == Some(SIGPIPE);
    if stderr.contains("panicked") || stderr.contains("Broken pipe") || !quiet_end {
        return Err(format!("{cmd:?}: {:?}\n{stderr}", out.status));
    }
    Ok(())
}

/// SIGPIPE's number (POSIX fixes it at 13 on every Unix Tessera runs on).
const SIGPIPE: i32 = 13;

/// The examples, built with the test's profile into its target directory.
fn examples() -> Result<PathBuf, String> {
    // The test executable is <target>/<profile>/deps/suite-<hash>.
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let profile = exe.ancestors().nth(2).ok_or("no profile directory")?;
    let target = profile.parent().ok_or("no target directory")?;
    let mut cmd = Command::new(env!("CARGO"));
    cmd.args(["build", "--quiet", "--examples", "--target-dir"])
        .arg(target)
        .current_dir(root());
    // Same profile as this test, so the workspace's libraries are not compiled again.
    if profile.file_name().is_some_and(|n| n == "release") {
        cmd.arg("--release");
    } else {
        cmd.args(["--profile", "test"]);
    }
    let o = cmd.output().map_err(|e| e.to_string())?;
    if !o.status.success() {
        return Err(format!(
            "building the examples: {}",
            String::from_utf8_lossy(&o.stderr)
        ));
    }
    Ok(profile.join("examples"))
}

#[test]
fn the_cli_ends_quietly_on_a_closed_stdout() {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tessera"));
    cmd.arg("plugins").current_dir(root());
    into_closed_pipe(cmd).unwrap();
}

#[test]
fn every_example_ends_quietly_on_a_closed_stdout() {
    let dir = examples().unwrap();
    let work = tempfile::tempdir().unwrap();
    // A run directory for replot, and one run record for equivalence's table.
    let run = work.path().join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["run", "tests/data/tiny.ron", "--out"])
        .arg(&run)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", crate::binary::text(&o));
    let records = work.path().join("records");
    std::fs::create_dir(&records).unwrap();
    std::fs::write(
        records.join("one.json"),
        r#"{"scenario":"s","tessellation":"spade","seed":1,"seconds":0.0,"proposals":1,"accepted":1,
            "columns":[],"rows":[],"summaries":{},"msd_lags":[],"msd":[]}"#,
    )
    .unwrap();
    let cases: [(&str, Vec<&std::ffi::OsStr>); 5] = [
        (
            "throughput",
            ["200", "1000", "kinetic"].map(AsRef::as_ref).to_vec(),
        ),
        // No parameter set: the table's header only.
        ("calibrate", vec![]),
        ("memory", ["100", "10"].map(AsRef::as_ref).to_vec()),
        ("replot", vec![run.as_os_str()]),
        ("equivalence", vec!["table".as_ref(), records.as_os_str()]),
    ];
    let failures: Vec<String> = cases
        .into_iter()
        .filter_map(|(name, args)| {
            let mut cmd = Command::new(dir.join(name));
            cmd.args(args).current_dir(root());
            into_closed_pipe(cmd).err()
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
