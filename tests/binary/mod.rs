//! Running the `tessera` binary from integration tests (each test file that
//! needs it declares `mod binary;`).

use std::process::{Command, Output};

/// `tessera ARGS` run from the workspace root, its output captured.
pub fn tessera(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("tessera runs")
}

/// The exit status, stdout and stderr of `o`, for an assertion's message.
pub fn text(o: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}
