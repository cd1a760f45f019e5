//! `scripts/regenerate_states.sh`: every shipped state made again by the
//! scenario that writes it, each stage from the states the stage before it
//! made (issue 22's start states for a candidate parameter set).

use crate::binary::text;
use std::path::Path;
use std::process::Command;

const STATES: [(&str, &str); 12] = [
    ("initial_optimization", "relaxed"),
    ("equilibration", "equilibrated"),
    ("homeostasis_equilibrated_area", "homeostatic_area"),
    ("homeostasis_equilibrated_none", "homeostatic_none"),
    ("homeostasis_equilibrated_perimeter", "homeostatic_perimeter"),
    ("homeostasis_equilibrated_random", "homeostatic_random"),
    ("homeostasis_equilibrated_shape", "homeostatic_shape"),
    ("half_stiffness_area", "homeostatic_area_half"),
    ("half_stiffness_none", "homeostatic_none_half"),
    ("half_stiffness_perimeter", "homeostatic_perimeter_half"),
    ("half_stiffness_random", "homeostatic_random_half"),
    ("half_stiffness_shape", "homeostatic_shape_half"),
];

/// FNV-1a, 64 bits: what a run's `start_state.json` records of its start.
fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn script(args: &[&str]) -> std::process::Output {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bin = Path::new(env!("CARGO_BIN_EXE_tessera")).parent().unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    Command::new("bash")
        .arg(root.join("scripts/regenerate_states.sh"))
        .args(args)
        .env("PATH", path)
        .output()
        .unwrap()
}

#[test]
fn every_shipped_state_is_made_again_from_the_states_made_before_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shipped = root.join("scenarios/states");
    let mut listed: Vec<String> = std::fs::read_dir(&shipped)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    let mut made: Vec<String> = STATES.iter().map(|(_, s)| format!("{s}.state.json")).collect();
    made.sort();
    assert_eq!(
        listed, made,
        "the script must make every shipped state, and only those"
    );

    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("regen");
    let o = script(&[
        out.to_str().unwrap(),
        "--jobs",
        "2",
        "--set",
        "stop.max_iterations=60",
        // A candidate's set holds edits for some rules only; they are skipped elsewhere.
        "--set",
        "fate.params.p=0.001",
        "--set",
        "fate[perimeter].params.p0=mean_circle",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let states = out.join("scenarios/states");
    for (scenario, state) in STATES {
        let new = std::fs::read(states.join(format!("{state}.state.json"))).unwrap();
        let old = std::fs::read(shipped.join(format!("{state}.state.json"))).unwrap();
        // 60 iterations from another start cannot give the 5e5-acceptance state.
        assert!(new != old, "{state}: not made again");
        let run = out.join("runs").join(scenario);
        assert!(
            new == std::fs::read(run.join("final.state.json")).unwrap(),
            "{state}: not {scenario}'s end"
        );
        let resolved = std::fs::read_to_string(run.join("scenario.resolved.ron")).unwrap();
        assert!(
            resolved.contains("max_iterations: 60") && resolved.contains("seed: 1,"),
            "{resolved}"
        );
        if scenario.ends_with("_area") {
            assert!(resolved.contains("p: 0.001"), "{resolved}");
        }
    }
    // Each stage started from the state the stage before it wrote.
    for (scenario, from) in [
        ("equilibration", "relaxed"),
        ("homeostasis_equilibrated_shape", "equilibrated"),
        ("half_stiffness_area", "homeostatic_area"),
    ] {
        let start: serde_json::Value = serde_json::from_slice(
            &std::fs::read(out.join("runs").join(scenario).join("start_state.json")).unwrap(),
        )
        .unwrap();
        let bytes = std::fs::read(states.join(format!("{from}.state.json"))).unwrap();
        assert_eq!(
            start["fnv1a"],
            fnv1a(&bytes),
            "{scenario} did not start from the new {from} state"
        );
        assert_eq!(start["bytes"], bytes.len());
    }
    // An existing directory is refused, and a bad edit stops the first stage.
    let again = script(&[out.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(2), "{}", text(&again));
    let bad = script(&[
        tmp.path().join("bad").to_str().unwrap(),
        "--set",
        "monte_carlo.temprature=2",
    ]);
    assert_eq!(bad.status.code(), Some(1), "{}", text(&bad));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("initial_optimization failed"));
}
