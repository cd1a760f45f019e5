//! Running the `tessera` binary from the integration tests.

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

/// The line (1-based) of the `initial:` field of the scenario file `path`,
/// where a problem with the start state is reported.
#[allow(dead_code)]
pub fn initial_line(path: &std::path::Path) -> usize {
    1 + std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .position(|l| l.trim_start().starts_with("initial:"))
        .expect("the scenario has an `initial` field")
}

/// Writes `dir/twin.ron`: `scenarios/homeostasis_none.ron` starting from a
/// copy of the relaxed state whose cell 1 sits on cell 0's generator. It
/// parses and resolves, but no run of it can start. Returns its path.
// Not every test file that declares `mod binary;` uses it.
#[allow(dead_code)]
pub fn coincident_twin_scenario(dir: &std::path::Path) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut state: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root.join("states/relaxed.state.json")).unwrap()).unwrap();
    let (x, y) = (state["cells"][0]["x"].clone(), state["cells"][0]["y"].clone());
    state["cells"][1]["x"] = x;
    state["cells"][1]["y"] = y;
    std::fs::write(dir.join("twin.state.json"), state.to_string()).unwrap();
    let scenario = std::fs::read_to_string(root.join("homeostasis_none.ron"))
        .unwrap()
        .replace("states/relaxed.state.json", "twin.state.json");
    let p = dir.join("twin.ron");
    std::fs::write(&p, scenario).unwrap();
    p
}
