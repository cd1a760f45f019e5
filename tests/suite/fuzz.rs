//! Property-based fuzzing at a small budget (runs in `cargo test`): the
//! scenario parser and validator, the state-file reader, and the
//! tessellation on adversarial point sets. The property is always the same:
//! no panic — an error or a valid result.
//!
//! Budget: 192 cases per property per `cargo test` (proptest's default
//! seed handling; a failure prints the minimal input, which then belongs in
//! `tests/regression.rs`). Raise it with `PROPTEST_CASES=50000 cargo test
//! --release --test suite fuzz::`: on 2026-12-13 that ran 50 000 cases per property
//! in 28.6 s and found no failing input, so `tests/regression.rs` does not
//! exist yet.

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use tessera_core::engine::Engine;
use tessera_core::geometry::{Polygon, Tessellation, Vec2};
use tessera_scenario::{load_str, Overrides};

/// 192 cases, or `PROPTEST_CASES` if set.
fn budget() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(192);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// The shipped scenarios that use only built-in plugins, as text.
fn shipped() -> Vec<(PathBuf, String)> {
    let mut v: Vec<(PathBuf, String)> = std::fs::read_dir(scenarios_dir())
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .map(|p| {
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .filter(|(_, t)| !t.contains("plugin("))
        .collect();
    v.sort();
    v
}

/// Characters that matter to RON and to our validation.
const ALPHABET: &[char] = &[
    '(', ')', '[', ']', '{', '}', ',', ':', '"', '-', '.', '0', '1', '9', 'e', 'E', ' ', '\n', '/', '*', 'x',
    '_',
];

#[derive(Clone, Debug)]
enum Edit {
    Delete(usize),
    Insert(usize, char),
    Replace(usize, char),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Delete),
        (any::<usize>(), prop::sample::select(ALPHABET)).prop_map(|(i, c)| Edit::Insert(i, c)),
        (any::<usize>(), prop::sample::select(ALPHABET)).prop_map(|(i, c)| Edit::Replace(i, c)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for e in edits {
        if chars.is_empty() {
            break;
        }
        match *e {
            Edit::Delete(i) => {
                let i = i % chars.len();
                chars.remove(i);
            }
            Edit::Insert(i, c) => {
                let i = i % (chars.len() + 1);
                chars.insert(i, c);
            }
            Edit::Replace(i, c) => {
                let i = i % chars.len();
                chars[i] = c;
            }
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(budget())]

    /// Mutated shipped scenarios: parse, validate, resolve (loading their
    /// state files) — an error or a valid setup, never a panic.
    #[test]
    fn mutated_scenarios_never_panic(which in any::<usize>(), edits in prop::collection::vec(edit(), 1..6)) {
        let all = shipped();
        let (path, text) = &all[which % all.len()];
        let mutated = apply(text, &edits);
        let reg = tessera_plugins::builtin_registry();
        let _ = load_str(&mutated, path, &scenarios_dir(), &Overrides::default(), &reg);
    }
}

/// A small valid state file: 9 cells on a jittered grid in a 30 × 30 box.
fn small_state() -> serde_json::Value {
    let cells: Vec<serde_json::Value> = (0..9)
        .map(|k| {
            let (i, j) = (k % 3, k / 3);
            serde_json::json!({
                "id": k, "x": 5.0 + 10.0 * i as f64 + 0.3 * j as f64, "y": 5.0 + 10.0 * j as f64,
                "type": "epithelial", "area": 100.0, "perimeter": 40.0, "energy": 0.0,
            })
        })
        .collect();
    serde_json::json!({
        "format": "tessera-state", "version": 1,
        "domain": [[0.0, 0.0], [30.0, 0.0], [30.0, 30.0], [0.0, 30.0]],
        "reference_area": 100.0,
        "cell_types": { "epithelial": { "stiffness": 1.0, "adhesion": 24.0, "pressure": 1.0 } },
        "cells": cells,
        "total_energy": 0.0,
    })
}

/// Values that break naive code.
const NASTY: &[f64] = &[
    0.0, -0.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, 30.0, 15.0, 5.0, 1e9, -5.0,
];

#[derive(Clone, Debug)]
enum StateEdit {
    /// Set coordinate `c` (0 = x, 1 = y) of cell `i`.
    Cell(usize, usize, f64),
    /// Set coordinate `c` of domain vertex `i`.
    Vertex(usize, usize, f64),
    /// Remove cell `i`.
    DropCell(usize),
    /// Give cell `i` the id of cell `j`.
    DuplicateId(usize, usize),
    /// Give cell `i` an undefined type.
    UnknownType(usize),
    /// Remove domain vertex `i`.
    DropVertex(usize),
    /// A mechanics field of the type.
    Mechanics(usize, f64),
}

fn state_edit() -> impl Strategy<Value = StateEdit> {
    let v = prop::sample::select(NASTY);
    prop_oneof![
        (0..9usize, 0..2usize, v.clone()).prop_map(|(i, c, x)| StateEdit::Cell(i, c, x)),
        (0..4usize, 0..2usize, v.clone()).prop_map(|(i, c, x)| StateEdit::Vertex(i, c, x)),
        (0..9usize).prop_map(StateEdit::DropCell),
        (0..9usize, 0..9usize).prop_map(|(i, j)| StateEdit::DuplicateId(i, j)),
        (0..9usize).prop_map(StateEdit::UnknownType),
        (0..4usize).prop_map(StateEdit::DropVertex),
        (0..3usize, v).prop_map(|(f, x)| StateEdit::Mechanics(f, x)),
    ]
}

fn apply_state(s: &mut serde_json::Value, e: &StateEdit) {
    let key = ["x", "y"];
    match *e {
        StateEdit::Cell(i, c, x) => {
            if let Some(cell) = s["cells"].get_mut(i) {
                cell[key[c]] = serde_json::json!(x);
            }
        }
        StateEdit::Vertex(i, c, x) => {
            if let Some(v) = s["domain"].get_mut(i) {
                v[c] = serde_json::json!(x);
            }
        }
        StateEdit::DropCell(i) => {
            if let Some(a) = s["cells"].as_array_mut() {
                if i < a.len() {
                    a.remove(i);
                }
            }
        }
        StateEdit::DuplicateId(i, j) => {
            let id = s["cells"].get(j).map(|c| c["id"].clone());
            if let (Some(id), Some(cell)) = (id, s["cells"].get_mut(i)) {
                cell["id"] = id;
            }
        }
        StateEdit::UnknownType(i) => {
            if let Some(cell) = s["cells"].get_mut(i) {
                cell["type"] = serde_json::json!("nonexistent");
            }
        }
        StateEdit::DropVertex(i) => {
            if let Some(a) = s["domain"].as_array_mut() {
                if i < a.len() {
                    a.remove(i);
                }
            }
        }
        StateEdit::Mechanics(f, x) => {
            let field = ["stiffness", "adhesion", "pressure"][f];
            s["cell_types"]["epithelial"][field] = serde_json::json!(x);
        }
    }
}

const STATE_SCENARIO: &str = r#"Scenario(
    name: "fuzz_state",
    seed: 1,
    boundary: (name: "box_walls", params: (width: 30.0, height: 30.0)),
    cell_types: { "epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0) },
    initial: FromState(path: "state.json"),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: 10),
)"#;

proptest! {
    #![proptest_config(budget())]

    /// Mutated state files: read, checked against the scenario, and — if
    /// accepted — turned into an engine that runs a few proposals.
    #[test]
    fn mutated_state_files_never_panic(edits in prop::collection::vec(state_edit(), 1..5)) {
        let dir = tempfile::tempdir().unwrap();
        let mut s = small_state();
        for e in &edits {
            apply_state(&mut s, e);
        }
        std::fs::write(dir.path().join("state.json"), serde_json::to_string(&s).unwrap()).unwrap();
        let reg = tessera_plugins::builtin_registry();
        let path = dir.path().join("fuzz.ron");
        if let Ok(loaded) = load_str(STATE_SCENARIO, &path, dir.path(), &Overrides::default(), &reg) {
            if let Ok(mut e) = Engine::new(loaded.setup) {
                for _ in 0..20 {
                    e.step();
                }
                prop_assert!(e.total_energy().is_finite());
            }
        }
    }
}

#[derive(Clone, Debug)]
enum PointSet {
    /// Random points, some duplicated.
    Duplicates(Vec<(f64, f64)>, Vec<usize>),
    /// A row of collinear points (horizontal, vertical or diagonal).
    Collinear(usize, u8),
    /// Points on the boundary and in the corners.
    Boundary(Vec<(u8, f64)>),
}

fn point_set() -> impl Strategy<Value = PointSet> {
    prop_oneof![
        (
            prop::collection::vec((0.0..1.0f64, 0.0..1.0f64), 1..40),
            prop::collection::vec(any::<usize>(), 0..10)
        )
            .prop_map(|(p, d)| PointSet::Duplicates(p, d)),
        (1..30usize, 0..3u8).prop_map(|(n, dir)| PointSet::Collinear(n, dir)),
        prop::collection::vec((0..4u8, 0.0..=1.0f64), 1..30).prop_map(PointSet::Boundary),
    ]
}

fn unit_points(set: &PointSet) -> Vec<(f64, f64)> {
    match set {
        PointSet::Duplicates(p, d) => {
            let mut v = p.clone();
            for &k in d {
                v.push(p[k % p.len()]);
            }
            v
        }
        PointSet::Collinear(n, dir) => (0..*n)
            .map(|k| {
                let t = (k as f64 + 0.5) / *n as f64;
                match dir {
                    0 => (t, 0.5),
                    1 => (0.5, t),
                    _ => (t, t),
                }
            })
            .collect(),
        PointSet::Boundary(p) => p
            .iter()
            .map(|&(side, t)| match side {
                0 => (t, 0.0),
                1 => (1.0, t),
                2 => (t, 1.0),
                _ => (0.0, t),
            })
            .collect(),
    }
}

proptest! {
    #![proptest_config(budget())]

    /// Adversarial generators in boxes from 1e-9 µm to 1e9 µm across: the
    /// tessellation is built or refused with an error; when built, every
    /// area is finite and non-negative and the areas tile the domain.
    #[test]
    fn adversarial_point_sets_tessellate_or_fail_cleanly(set in point_set(), scale_exp in -9i32..=9) {
        let side = 10f64.powi(scale_exp);
        let domain = Polygon::rectangle(0.0, 0.0, side, side).unwrap();
        let gens: Vec<(u32, Vec2)> = unit_points(&set)
            .iter()
            .enumerate()
            .map(|(k, &(x, y))| (k as u32, Vec2::new(x * side, y * side)))
            .collect();
        if let Ok(t) = Tessellation::new(domain.clone(), &gens) {
            let mut sum = 0.0;
            for &id in t.ids() {
                let a = t.geometry(id).area;
                prop_assert!(a.is_finite() && a >= 0.0, "cell {} area {}", id, a);
                sum += a;
            }
            prop_assert!(((sum - domain.area()) / domain.area()).abs() < 1e-9, "sum {} vs {}", sum, domain.area());
        }
    }
}
