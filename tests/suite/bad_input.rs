//! Malformed and invalid scenarios: every error is reported, nothing panics.

use std::path::Path;
use tessera_scenario::{load_str, Overrides, ScenarioError};

const BASE: &str = include_str!("../data/tiny.ron");

fn load(text: &str, dir: &Path) -> Result<tessera_scenario::Loaded, ScenarioError> {
    load_str(
        text,
        Path::new("bad.ron"),
        dir,
        &Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
}

/// `BASE` with each `(from, to)` replaced (each `from` must occur).
fn edit(pairs: &[(&str, &str)]) -> String {
    let mut t = BASE.to_string();
    for (from, to) in pairs {
        assert!(t.contains(from), "`{from}` not in the base scenario");
        t = t.replacen(from, to, 1);
    }
    t
}

const STATE_OK: &str = r#"{"format": "tessera-state", "version": 1,
 "domain": [[0,0],[80,0],[80,80],[0,80]], "reference_area": 100,
 "cell_types": {"epithelial": {"stiffness": 1, "adhesion": 1, "pressure": 1}},
 "cells": [{"id": 0, "x": 10, "y": 10, "type": "epithelial"}, {"id": 1, "x": 50, "y": 60, "type": "epithelial"}],
 "total_energy": 0}"#;

fn write_states(dir: &Path) {
    std::fs::write(dir.join("ok.state.json"), STATE_OK).unwrap();
    std::fs::write(
        dir.join("broken.state.json"),
        "{\"format\": \"tessera-state\",\n \"version\": }",
    )
    .unwrap();
    std::fs::write(
        dir.join("bowtie.state.json"),
        STATE_OK.replace(
            "[[0,0],[80,0],[80,80],[0,80]]",
            "[[0,0],[100,0],[0,50],[100,100],[0,100]]",
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("alien.state.json"),
        STATE_OK.replace("\"type\": \"epithelial\"}]", "\"type\": \"mesenchymal\"}]"),
    )
    .unwrap();
    std::fs::write(
        dir.join("outside.state.json"),
        STATE_OK.replace("\"x\": 50", "\"x\": 500"),
    )
    .unwrap();
}

fn from_state(file: &str) -> String {
    edit(&[(
        "Random(count: 60, cell_type: \"epithelial\")",
        &format!("FromState(path: \"{file}\")"),
    )])
}

#[test]
fn the_base_scenario_loads() {
    let tmp = tempfile::tempdir().unwrap();
    let l = load(BASE, tmp.path()).unwrap();
    assert_eq!(l.setup.cells.len(), 60);
    write_states(tmp.path());
    let l = load(&from_state("ok.state.json"), tmp.path()).unwrap();
    assert_eq!(l.setup.cells.len(), 2);
}

#[test]
fn each_bad_scenario_reports_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    write_states(tmp.path());
    let many = edit(&[
        ("stiffness: 1.0", "stiffness: -1.0"),
        ("temperature: 1.0", "temperature: 0.0"),
        ("fraction: 0.05", "fraction: 1.5"),
        ("sample_every: 250", "sample_every: 0"),
        ("max_iterations: 2000", "max_iterations: 0"),
        ("count: 60", "count: 0"),
    ]);
    // (case, scenario text, phrases that must all appear in the error)
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "missing comma",
            edit(&[("seed: 7,", "seed: 7")]),
            vec!["bad.ron:5:", "comma"],
        ),
        (
            "truncated",
            BASE.trim_end().trim_end_matches(')').to_string(),
            vec!["bad.ron:12:", "end of file"],
        ),
        (
            "trailing paren",
            format!("{BASE})"),
            vec!["bad.ron:", "after the end"],
        ),
        (
            "not a number",
            edit(&[("seed: 7", "seed: \"seven\"")]),
            vec!["bad.ron:4:", "integer"],
        ),
        (
            "unclosed string",
            edit(&[("\"tiny\"", "\"tiny")]),
            vec!["bad.ron:"],
        ),
        (
            "unknown top-level field",
            edit(&[("seed: 7,", "seed: 7, colour: 3,")]),
            vec!["bad.ron:4:", "colour", "name", "seed", "boundary", "monte_carlo"],
        ),
        (
            "unknown nested field",
            edit(&[("temperature: 1.0", "temprature: 1.0")]),
            vec!["bad.ron:10:", "temprature", "temperature", "mean_step"],
        ),
        (
            "unknown mechanics field",
            edit(&[("pressure: 10.0", "presure: 10.0")]),
            vec!["bad.ron:", "presure", "pressure", "adhesion"],
        ),
        (
            "missing field",
            edit(&[("seed: 7,", "")]),
            vec!["bad.ron:", "missing field", "seed"],
        ),
        (
            "unknown initial variant",
            edit(&[("Random(count: 60, cell_type: \"epithelial\")", "Grid(n: 3)")]),
            vec!["bad.ron:7:", "Grid", "Random", "FromState"],
        ),
        (
            "unknown pick order",
            edit(&[(
                "scheme: Collective(fraction: 0.05))",
                "scheme: Collective(fraction: 0.05), pick: random)",
            )]),
            vec!["bad.ron:10:", "random", "uniform", "sweep"],
        ),
        (
            "unknown tessellation",
            edit(&[(
                "scheme: Collective(fraction: 0.05))",
                "scheme: Collective(fraction: 0.05), tessellation: cgal)",
            )]),
            vec!["bad.ron:10:", "cgal", "spade", "kinetic"],
        ),
        (
            "unknown energy plugin",
            edit(&[("(name: \"adhesion\")", "(name: \"adhesionx\")")]),
            vec![
                "bad.ron:8:",
                "energy[1].name",
                "adhesionx",
                "valid names: perimeter_elasticity, adhesion, pressure",
            ],
        ),
        (
            "unknown boundary",
            edit(&[("\"box_walls\"", "\"circle\"")]),
            vec!["bad.ron:5:", "boundary.name", "circle", "valid names: box_walls"],
        ),
        (
            "unknown observer",
            edit(&[("\"shape_statistics\"", "\"tracking\"")]),
            vec!["observers[0].name", "tracking", "shape_statistics"],
        ),
        (
            "unknown fate",
            edit(&[("observers:", "fate: (name: \"apoptosis\"), observers:")]),
            vec!["fate.name", "apoptosis", "valid names: none"],
        ),
        (
            "unknown plugin parameter",
            edit(&[("height: 80.0", "height: 80.0, depth: 3.0")]),
            vec!["bad.ron:5:", "depth", "valid parameters: width, height"],
        ),
        (
            "a number where a choice's name is expected",
            edit(&[(
                "observers:",
                "fate: (name: \"area\", params: (death_form: 2)), observers:",
            )]),
            vec![
                "bad.ron:9:35: fate.params.death_form",
                "is a choice: write one of `exponential`, `logistic`; got the number 2",
            ],
        ),
        (
            "an unknown name for a choice",
            edit(&[(
                "(name: \"shape_statistics\")",
                "(name: \"speed\", params: (position: center))",
            )]),
            vec![
                "observers[0].params.position",
                "write one of `generator`, `centroid`; got `center`",
            ],
        ),
        (
            "parameter for a plugin without parameters",
            edit(&[("(name: \"pressure\")", "(name: \"pressure\", params: (k: 1))")]),
            vec!["energy[2].params", "takes no parameters"],
        ),
        (
            "several invalid values together",
            many,
            vec![
                "6 problems",
                "cell_types.epithelial.stiffness",
                "monte_carlo.temperature",
                "monte_carlo.scheme.fraction",
                "output.sample_every",
                "stop.max_iterations",
                "initial.count",
            ],
        ),
        (
            "negative stiffness",
            edit(&[("stiffness: 1.0", "stiffness: -0.5")]),
            vec!["bad.ron:6:", "cell_types.epithelial.stiffness", "≥ 0", "-0.5"],
        ),
        (
            "negative adhesion and infinite pressure",
            edit(&[
                ("adhesion: 15.0", "adhesion: -1.0"),
                ("pressure: 10.0", "pressure: inf"),
            ]),
            vec![
                "2 problems",
                "cell_types.epithelial.adhesion",
                "cell_types.epithelial.pressure",
                "finite",
            ],
        ),
        (
            "fraction 0",
            edit(&[("fraction: 0.05", "fraction: 0.0")]),
            vec!["monte_carlo.scheme.fraction", "(0, 1]"],
        ),
        (
            "fraction 1.5",
            edit(&[("fraction: 0.05", "fraction: 1.5")]),
            vec!["monte_carlo.scheme.fraction", "1.5"],
        ),
        (
            "kT zero",
            edit(&[("temperature: 1.0", "temperature: 0.0")]),
            vec!["bad.ron:10:", "temperature", "> 0"],
        ),
        (
            "kT negative",
            edit(&[("temperature: 1.0", "temperature: -2.0")]),
            vec!["temperature", "-2"],
        ),
        (
            "kT NaN",
            edit(&[("temperature: 1.0", "temperature: NaN")]),
            vec!["temperature", "finite"],
        ),
        (
            "mean step",
            edit(&[("Collective(fraction: 0.05)", "Single, mean_step: 0.0")]),
            vec!["monte_carlo.mean_step"],
        ),
        (
            "zero cells",
            edit(&[("count: 60", "count: 0")]),
            vec!["bad.ron:7:", "initial.count", "≥ 1"],
        ),
        (
            "too many cells",
            edit(&[("count: 60", "count: 100000000")]),
            vec!["initial.count", "at most 10000000", "memory"],
        ),
        (
            "undefined cell type",
            edit(&[("cell_type: \"epithelial\"", "cell_type: \"mesenchymal\"")]),
            vec!["initial.cell_type", "mesenchymal", "defined types: epithelial"],
        ),
        (
            "no cell types",
            edit(&[(
                "{ \"epithelial\": (stiffness: 1.0, adhesion: 15.0, pressure: 10.0) }",
                "{}",
            )]),
            vec!["cell_types", "at least one", "initial.cell_type"],
        ),
        (
            "zero-size domain",
            edit(&[("width: 80.0", "width: 0.0")]),
            vec!["boundary.params.width", "minimum"],
        ),
        (
            "negative domain",
            edit(&[("width: 80.0", "width: -5"), ("height: 80.0", "height: 0")]),
            vec!["2 problems", "box_walls.width", "box_walls.height"],
        ),
        (
            "self-intersecting domain",
            from_state("bowtie.state.json"),
            vec!["initial.path", "bowtie.state.json", "not simple"],
        ),
        (
            "missing state file",
            from_state("nowhere/final.state.json"),
            vec![
                "initial.path",
                "nowhere/final.state.json",
                "cannot read state file",
            ],
        ),
        (
            "invalid state JSON",
            from_state("broken.state.json"),
            vec!["broken.state.json:2:", "invalid state file"],
        ),
        (
            "state with undefined type",
            from_state("alien.state.json"),
            vec!["alien.state.json", "mesenchymal", "not defined"],
        ),
        (
            "state cell outside",
            from_state("outside.state.json"),
            vec!["outside the boundary", "cell 1"],
        ),
        (
            "convergence window 0",
            edit(&[(
                "convergence: None",
                "convergence: Some((window: 0, rel_change: -1.0))",
            )]),
            vec!["stop.convergence.window", "stop.convergence.rel_change"],
        ),
        (
            "bad name",
            edit(&[("\"tiny\"", "\"../tiny\"")]),
            vec!["name", "output directory"],
        ),
    ];
    assert!(cases.len() >= 30, "the catalogue has at least 30 cases");
    let mut failures = Vec::new();
    let mut page = String::new();
    for (case, text, phrases) in &cases {
        match load(text, tmp.path()) {
            Ok(_) => failures.push(format!("{case}: loaded although it is invalid")),
            Err(e) => {
                let msg = e.to_string();
                for p in phrases {
                    if !msg.contains(p) {
                        failures.push(format!("{case}: `{p}` not in:\n{msg}"));
                    }
                }
                let shown = msg.replace(&tmp.path().display().to_string(), "<dir>");
                page.push_str(&troubleshooting_entry(case, text, &shown));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    check_generated_page(&page);
}

/// One entry of the book's troubleshooting page: the case, the lines that
/// differ from the base scenario, and the exact message.
fn troubleshooting_entry(case: &str, text: &str, msg: &str) -> String {
    let base: Vec<&str> = BASE.lines().collect();
    let changed: Vec<&str> = text.lines().filter(|l| !base.contains(l)).collect();
    let mut s = format!("## {case}\n\n");
    if !changed.is_empty() {
        s.push_str(&format!("```ron\n{}\n```\n\n", changed.join("\n")));
    }
    s.push_str(&format!("```text\nerror: {}\n```\n\n", msg.trim_end()));
    s
}

/// `book/src/troubleshooting.md` is generated from the table above; this
/// fails when it is out of date. `TESSERA_UPDATE_BOOK=1 cargo test --test
/// bad_input` rewrites it.
fn check_generated_page(entries: &str) {
    let page = format!(
        "# Troubleshooting: what each error means\n\n\
         Generated by `tests/suite/bad_input.rs` from its table of invalid scenarios and state files;\n\
         every message below is exactly what `tessera run` or `tessera validate` prints for it\n\
         (`bad.ron` is the scenario, `<dir>` its directory). The cases edit\n\
         `tests/data/tiny.ron`; each shows the lines that differ from it. Regenerate with\n\
         `TESSERA_UPDATE_BOOK=1 cargo test --test suite bad_input::`.\n\n{entries}"
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("book/src/troubleshooting.md");
    if std::env::var_os("TESSERA_UPDATE_BOOK").is_some() {
        std::fs::write(&path, &page).unwrap();
    }
    let current = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        current == page,
        "book/src/troubleshooting.md is out of date: run `TESSERA_UPDATE_BOOK=1 cargo test --test suite bad_input::`"
    );
}

#[test]
fn invalid_values_are_all_collected() {
    let text = edit(&[
        ("stiffness: 1.0", "stiffness: -1.0"),
        ("temperature: 1.0", "temperature: -1.0"),
        ("count: 60", "count: 0"),
    ]);
    let err = load(&text, Path::new(".")).unwrap_err();
    let problems = err.problems();
    assert_eq!(problems.len(), 3, "{err}");
    // Every problem is located in the file.
    let lines: Vec<usize> = problems
        .iter()
        .map(|p| p.position.expect("located").line)
        .collect();
    assert_eq!(lines, vec![6, 7, 10], "{err}");
}

/// A tiny deterministic generator for the garbling test (no dependency).
struct XorShift(u64);
impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn check_never_panics(name: &str, bytes: &[u8], dir: &Path, failures: &mut Vec<String>) {
    let text = String::from_utf8_lossy(bytes).into_owned();
    let result = std::panic::catch_unwind(|| load(&text, dir).map(|_| ()).map_err(|e| (e.to_string(), e)));
    match result {
        Err(_) => failures.push(format!("{name}: panicked on:\n{text}")),
        Ok(Ok(())) => {}
        Ok(Err((msg, e))) => {
            if let ScenarioError::Syntax { line, col, .. } = e {
                let want = format!("bad.ron:{line}:{col}: ");
                if !msg.starts_with(&want) || line == 0 || col == 0 {
                    failures.push(format!("{name}: syntax error without line:col: {msg}"));
                }
            }
            if msg.trim().is_empty() {
                failures.push(format!("{name}: empty error message"));
            }
        }
    }
}

#[test]
fn truncated_and_garbled_scenarios_never_panic() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut shipped: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|x| x.to_str()) == Some("ron"))
        .collect();
    shipped.sort();
    shipped.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny.ron"));
    assert!(shipped.len() >= 2);
    let mut failures = Vec::new();
    let mut variants = 0;
    for path in &shipped {
        // The text is what is fuzzed: `large_tissue.ron` is fuzzed with 10³
        // cells, or every variant that stays valid would place 10⁶ (0.7 s).
        let original = std::fs::read_to_string(path)
            .unwrap()
            .replace("count: 1000000,", "count: 1000,")
            .into_bytes();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        for cut in (0..original.len()).step_by(7) {
            check_never_panics(
                &format!("{name} cut at {cut}"),
                &original[..cut],
                tmp.path(),
                &mut failures,
            );
            variants += 1;
        }
        let mut rng = XorShift(0x9E37_79B9_7F4A_7C15 ^ original.len() as u64);
        let alphabet = b"()[]{},:\"0123456789.-eE_ azNS/\n";
        for v in 0..300 {
            let mut b = original.clone();
            for _ in 0..1 + rng.below(3) {
                let i = rng.below(b.len());
                match rng.below(3) {
                    0 => b[i] = alphabet[rng.below(alphabet.len())],
                    1 => {
                        b.remove(i);
                    }
                    _ => {
                        let c = b[i];
                        b.insert(i, c);
                    }
                }
            }
            check_never_panics(&format!("{name} variant {v}"), &b, tmp.path(), &mut failures);
            variants += 1;
        }
    }
    assert!(variants > 600);
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n---\n")
    );
}
