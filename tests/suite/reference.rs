//! The book's scenario reference (`book/src/reference.md`) is generated here
//! from the plugin registry and `tessera_scenario::fields::FIELDS`, and the
//! field table is checked against the scenario structs.
//!
//! `TESSERA_UPDATE_BOOK=1 cargo test --test suite reference::` rewrites the page.

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;
use tessera_core::engine::{CollectiveCount, PickOrder};
use tessera_core::fate::{FateClock, FateConfig, FateDraw};
use tessera_core::geometry::TessellationKind;
use tessera_core::registry::{ParamKind, ParamSpec, DIMENSIONLESS};
use tessera_scenario::catalog;
use tessera_scenario::fields::{FieldDoc, FIELDS};
use tessera_scenario::{
    parse_str, ConvergenceSpec, Initial, MeansSpec, MonteCarlo, OutputOptions, ParamMap, PhantomFill,
    PluginRef, ReferenceArea, Relaxation, Scenario, Scheme, Stop, TypeAssignment, TypeSpec,
};

// ---------------------------------------------------------------------------
// Key paths of a serialised scenario
// ---------------------------------------------------------------------------

/// Fields holding a plugin reference (their keys are documented once, as `<plugin>.key`).
const PLUGIN_SLOTS: &[&str] = &["boundary", "energy[]", "fate", "observers[]"];

/// Every key path of `v` (see the path syntax in `tessera_scenario::fields`):
/// map keys of `cell_types` become `<name>`, array elements `[]`, a unit enum
/// variant (a capitalised string) `path.Variant`; plugin parameters are left
/// out (the registry documents them).
fn key_paths(v: &Value, path: &str, out: &mut BTreeSet<String>) {
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                if PLUGIN_SLOTS.contains(&path) {
                    out.insert(format!("<plugin>.{k}"));
                    continue;
                }
                let p = if path == "cell_types" {
                    join("<name>")
                } else {
                    join(k)
                };
                out.insert(p.clone());
                key_paths(child, &p, out);
            }
        }
        Value::Array(items) => {
            for item in items {
                key_paths(item, &format!("{path}[]"), out);
            }
        }
        Value::String(s) if s.starts_with(|c: char| c.is_ascii_uppercase()) => {
            out.insert(join(s));
        }
        _ => {}
    }
}

fn paths_of(s: &Scenario) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    key_paths(
        &serde_json::to_value(s).expect("a scenario serialises"),
        "",
        &mut out,
    );
    out
}

// ---------------------------------------------------------------------------
// Scenarios that set every field
// ---------------------------------------------------------------------------

/// A scenario with every optional field set. Struct literals, so that a new
/// field does not compile until it is set here (and then documented).
fn maximal(initial: Initial, scheme: Scheme, means: MeansSpec, readings: Readings) -> Scenario {
    let (clock, draw, reference_area) = readings;
    let mut params = ParamMap::default();
    params.set_number("width", 300.0);
    let library = PluginRef {
        path: Some("libx.so".into()),
        name: "model".into(),
        params: ParamMap::default(),
        config: Some(ron::value::RawValue::from_boxed_ron("(a: 1)".into()).expect("valid RON")),
        sha256: Some("0".repeat(64)),
    };
    Scenario {
        name: "n".into(),
        description: "d".into(),
        seed: 1,
        boundary: PluginRef {
            path: None,
            name: "box_walls".into(),
            params,
            config: None,
            sha256: None,
        },
        cell_types: [(
            "t".to_string(),
            TypeSpec {
                stiffness: 1.0,
                adhesion: 1.0,
                pressure: 1.0,
                phantom: true,
            },
        )]
        .into_iter()
        .collect(),
        initial,
        energy: vec![PluginRef::builtin("adhesion"), library],
        fate: PluginRef::builtin("area"),
        fate_cycle: FateConfig {
            cycle: 1,
            transition: 1,
            dying_pressure: -1.0,
            dividing_stiffness_factor: 1.0,
            dividing_adhesion_factor: 1.0,
            protect_cycles: 1,
            daughter_position: 0.1,
            population_min: 0.1,
            population_max: 3.0,
            clock,
            draw,
        },
        reference_means: means,
        reference_area,
        // Not the default `None`, which is left out when serialised;
        // `maximal_scenarios` gives one scenario `Proposals`.
        relaxation: Relaxation::Acceptances(1),
        observers: vec![PluginRef::builtin("population")],
        monte_carlo: MonteCarlo {
            temperature: 1.0,
            scheme,
            mean_step: 1.0,
            minutes_per_acceptance: 1.0,
            // Not the defaults, which are left out when serialised.
            pick: PickOrder::Sweep,
            tessellation: TessellationKind::Kinetic,
            collective_count: CollectiveCount::Stochastic,
        },
        stop: Stop {
            max_iterations: 1,
            max_acceptances: Some(1),
            convergence: Some(ConvergenceSpec {
                window: 1,
                rel_change: 0.1,
            }),
        },
        output: OutputOptions {
            sample_every: 1,
            pictures: false,
            checkpoint_every: 1,
            checkpoint_after_seconds: 0.0,
            colour: Some("sides".into()),
            frames: Some(1),
        },
    }
}

/// The readings' choices of one maximal scenario.
type Readings = (FateClock, FateDraw, ReferenceArea);

/// Scenarios that, together, use every enum alternative.
fn maximal_scenarios() -> Vec<Scenario> {
    let from_state = |types| Initial::FromState {
        path: "s.json".into(),
        types: Some(types),
        phantoms: Some(PhantomFill {
            cell_type: "t".into(),
        }),
    };
    let (a, b, fraction) = ("t".to_string(), "u".to_string(), 0.5);
    let all = vec![
        maximal(
            Initial::Random {
                count: 1,
                cell_type: "t".into(),
            },
            Scheme::Collective { fraction: 0.5 },
            MeansSpec::Values {
                area: 1.0,
                perimeter: 1.0,
                shape: 1.0,
            },
            (
                FateClock::Acceptances,
                FateDraw::Sequential,
                ReferenceArea::TracksDomain,
            ),
        ),
        maximal(
            from_state(TypeAssignment::Mixed {
                first: a.clone(),
                second: b.clone(),
                fraction,
            }),
            Scheme::Single,
            MeansSpec::FromInitial,
            (FateClock::Proposals, FateDraw::Exclusive, ReferenceArea::Fixed),
        ),
        maximal(
            from_state(TypeAssignment::Segregated {
                first: a,
                second: b,
                fraction,
            }),
            Scheme::Single,
            MeansSpec::FromState {
                path: "relaxed.state.json".into(),
            },
            (
                FateClock::Acceptances,
                FateDraw::Sequential,
                ReferenceArea::TracksDomain,
            ),
        ),
    ];
    let mut all = all;
    all[1].relaxation = Relaxation::Proposals(1);
    // Exhaustive matches: a new alternative does not compile until it is added above.
    for s in &all {
        match s.relaxation {
            Relaxation::None | Relaxation::Acceptances(_) | Relaxation::Proposals(_) => {}
        }
        match &s.initial {
            Initial::Random { .. } => {}
            Initial::FromState { types, .. } => match types {
                Some(TypeAssignment::Mixed { .. } | TypeAssignment::Segregated { .. }) | None => {}
            },
        }
        match s.monte_carlo.scheme {
            Scheme::Collective { .. } | Scheme::Single => {}
        }
        match s.reference_means {
            MeansSpec::FromInitial | MeansSpec::FromState { .. } | MeansSpec::Values { .. } => {}
        }
        match (s.fate_cycle.clock, s.fate_cycle.draw, s.reference_area) {
            (
                FateClock::Acceptances | FateClock::Proposals,
                FateDraw::Sequential | FateDraw::Exclusive,
                _,
            ) => {}
        }
        match s.reference_area {
            ReferenceArea::TracksDomain | ReferenceArea::Fixed => {}
        }
    }
    all
}

#[test]
fn every_scenario_field_is_documented_and_every_entry_is_a_field() {
    let mut seen = BTreeSet::new();
    for s in maximal_scenarios() {
        seen.extend(paths_of(&s));
    }
    let documented: BTreeSet<String> = FIELDS.iter().map(|d| d.path.to_string()).collect();
    // A key that is not documented must be a section whose fields are (e.g. `monte_carlo`).
    let missing: Vec<&String> = seen
        .iter()
        .filter(|p| !documented.contains(*p) && !documented.iter().any(|d| d.starts_with(&format!("{p}."))))
        .collect();
    assert!(
        missing.is_empty(),
        "scenario fields missing from fields::FIELDS: {missing:?}"
    );
    let stale: Vec<&String> = documented.iter().filter(|d| !seen.contains(*d)).collect();
    assert!(
        stale.is_empty(),
        "fields::FIELDS entries that are no field: {stale:?}"
    );
    assert_eq!(documented.len(), FIELDS.len(), "a path is documented twice");
}

// ---------------------------------------------------------------------------
// Defaults
// ---------------------------------------------------------------------------

/// `v` written the way `FieldDoc::default` writes RON.
fn as_ron(v: &Value) -> String {
    match v {
        Value::Null => "None".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => match n.as_u64() {
            Some(u) => u.to_string(),
            None => n.as_f64().map(|x| x.to_string()).unwrap_or_default(),
        },
        Value::String(s) if s.starts_with(|c: char| c.is_ascii_uppercase()) => s.clone(),
        Value::String(s) => format!("{s:?}"),
        Value::Array(items) => format!("[{}]", items.iter().map(as_ron).collect::<Vec<_>>().join(", ")),
        Value::Object(map) => {
            let fields = |m: &serde_json::Map<String, Value>| {
                m.iter()
                    .map(|(k, v)| format!("{k}: {}", as_ron(v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            match map.iter().next() {
                Some((variant, Value::Object(inner)))
                    if map.len() == 1 && variant.starts_with(|c: char| c.is_ascii_uppercase()) =>
                {
                    format!("{variant}({})", fields(inner))
                }
                _ => format!("({})", fields(map)),
            }
        }
    }
}

/// The value at a documented path in a serialised scenario (`<plugin>` is the boundary).
fn lookup<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    let path = path.replace("<plugin>", "boundary");
    let mut cur = v;
    for seg in path.split('.') {
        cur = match (seg, cur) {
            ("<name>", Value::Object(m)) => m.values().next()?,
            (_, Value::Object(m)) => m.get(seg)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// Only the required fields (no plugin parameters).
const MINIMAL_RANDOM: &str = r#"Scenario(
    name: "minimal",
    seed: 1,
    boundary: (name: "box_walls"),
    cell_types: { "epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0) },
    initial: Random(count: 100, cell_type: "epithelial"),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: 1000),
)"#;

#[test]
fn documented_defaults_are_what_the_parser_fills_in() {
    let from_state = MINIMAL_RANDOM.replace(
        r#"Random(count: 100, cell_type: "epithelial")"#,
        r#"FromState(path: "states/relaxed.state.json")"#,
    );
    let parsed: Vec<Value> = [MINIMAL_RANDOM, from_state.as_str()]
        .iter()
        .map(|t| serde_json::to_value(parse_str(t, Path::new("minimal.ron")).expect("parses")).unwrap())
        .collect();
    // Fields a serialiser leaves out when they hold their default.
    // Named choices at their default are left out too (`monte_carlo.pick`,
    // `monte_carlo.tessellation`, `monte_carlo.collective_count`).
    let omitted = ["None", "false", "\"\"", "()", "uniform", "spade", "rounded"];
    let mut wrong = Vec::new();
    for d in FIELDS.iter().filter(|d| d.default.is_some()) {
        let want = d.default.unwrap_or_default();
        let found: Vec<String> = parsed
            .iter()
            .filter_map(|v| lookup(v, d.path))
            .map(as_ron)
            .collect();
        let ok = if found.is_empty() {
            omitted.contains(&want)
        } else {
            found.iter().all(|f| f == want)
        };
        if !ok {
            wrong.push(format!("{}: documented {want}, parser gives {found:?}", d.path));
        }
    }
    assert!(
        wrong.is_empty(),
        "wrong defaults in fields::FIELDS:\n{}",
        wrong.join("\n")
    );
    // And the converse: a field the minimal scenario leaves out and the parser
    // keeps is documented with a default.
    // (Fields inside an enum alternative are required when it is chosen.)
    let in_variant = |p: &str| {
        p.split('.')
            .any(|seg| seg.starts_with(|c: char| c.is_ascii_uppercase()))
    };
    for path in paths_of(&parse_str(MINIMAL_RANDOM, Path::new("m.ron")).unwrap()) {
        if in_variant(&path) {
            continue;
        }
        let doc = FIELDS.iter().find(|d| d.path == path);
        let required_here = MINIMAL_RANDOM.contains(&format!("{}:", path.rsplit('.').next().unwrap_or("")));
        if let Some(d) = doc {
            assert!(
                d.default.is_some() || required_here,
                "{path} is filled in by the parser but documented as required"
            );
        }
    }
}

#[test]
fn plugins_command_lists_every_field() {
    let text = catalog::plugin_catalog(&tessera_plugins::builtin_registry());
    for d in FIELDS {
        assert!(
            text.contains(d.path),
            "`tessera plugins` does not list {}",
            d.path
        );
    }
    for (_, info) in tessera_plugins::builtin_registry().all() {
        assert!(
            text.contains(info.name),
            "`tessera plugins` does not list {}",
            info.name
        );
        // A choice lists its options one per line, each with its meaning.
        for p in info.params {
            for c in p.options() {
                let line = format!("        {:<12} {}\n", c.name, c.description);
                assert!(
                    text.contains(&line),
                    "`tessera plugins` does not list {}.{}'s option {}",
                    info.name,
                    p.name,
                    c.name
                );
            }
        }
    }
    // Dimensionless numbers show no unit: `default 0.01, range`, not `default 0.01 1`.
    assert!(
        text.contains("p            default 0.01, range [0, 1]:"),
        "{text}"
    );
    assert!(!text.contains(" 1, range"), "{text}");
}

// ---------------------------------------------------------------------------
// The page
// ---------------------------------------------------------------------------

/// A table cell: pipes escaped, so that `|E|` does not split the row.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// A unit as the tables show it: nothing for a dimensionless number.
fn unit_cell(unit: &str) -> &str {
    if unit == DIMENSIONLESS {
        ""
    } else {
        unit
    }
}

/// One row of a plugin's parameter table: a number with its default, unit
/// and range; a choice with its default, its options as the range and each
/// option's meaning.
fn param_row(p: &ParamSpec) -> String {
    match p.kind {
        ParamKind::Number { default, .. } => format!(
            "| `{}` | {} | {} | {} | {} |\n",
            p.name,
            default,
            unit_cell(p.unit),
            cell(&p.range_text()),
            cell(p.description)
        ),
        ParamKind::Choice { default, options } => {
            let names: Vec<String> = options.iter().map(|c| format!("`{}`", c.name)).collect();
            let meanings: Vec<String> = options
                .iter()
                .map(|c| format!("`{}`: {}", c.name, c.description))
                .collect();
            format!(
                "| `{}` | `{default}` | | {} | {}; {} |\n",
                p.name,
                cell(&names.join(" or ")),
                cell(p.description),
                cell(&meanings.join("; "))
            )
        }
    }
}

fn field_row(d: &FieldDoc) -> String {
    let default = match d.default {
        Some(v) => format!("`{v}`"),
        None => "required".to_string(),
    };
    format!(
        "| `{}` | {} | {} | {} |\n",
        d.path,
        cell(&default),
        unit_cell(d.unit),
        cell(d.description)
    )
}

fn page() -> String {
    let mut o = String::from(
        "# Scenario reference\n\n\
         Generated by `tests/suite/reference.rs` from the code, so that it cannot drift: the plugin\n\
         tables from the built-in plugin registry (what `tessera plugins` prints), the field\n\
         table from `scenario/src/fields.rs`, which the same test checks against the scenario\n\
         structs (every field is listed, every listed default is what the parser fills in).\n\
         Regenerate with `TESSERA_UPDATE_BOOK=1 cargo test --test suite reference::`.\n\n\
         Units: length µm, area µm², energy ε (see [Units and defaults](units.md)), time in\n\
         accepted configurations (acceptances) or proposals (iterations); a number\n\
         without a unit is dimensionless. A parameter that is a choice takes one of its\n\
         names, written bare: `death_form: logistic`.\n\n\
         ## Scenario fields\n\n\
         Paths: `a.b` is field `b` of section `a`; `<name>` is a cell-type name of the\n\
         scenario's choosing; a capitalised segment is an enum alternative, written\n\
         `Variant(field: ...)` in RON (its fields are required when it is chosen);\n\
         `<plugin>` is any plugin reference (`boundary`, each `energy` entry, `fate`,\n\
         each `observers` entry). `scenario.resolved.ron` in every run directory shows\n\
         every value a run used.\n\n\
         | field | default | unit | meaning |\n|---|---|---|---|\n",
    );
    for d in FIELDS {
        o.push_str(&field_row(d));
    }
    o.push_str(
        "\n## Plugins\n\n\
         Every built-in plugin, by kind, with its parameters. A scenario names a plugin\n\
         `(name: \"...\", params: (...))`; a parameter left out takes its default; a value\n\
         outside the range is reported by `tessera validate`. Plugins from a library\n\
         (`path: ...`) validate their own `config` ([Write your own rule](write-your-own-rule.md)).\n",
    );
    let registry = tessera_plugins::builtin_registry();
    let mut kind = None;
    for (k, info) in registry.all() {
        if kind != Some(k) {
            o.push_str(&format!("\n### {} plugins\n", k.as_str()));
            kind = Some(k);
        }
        o.push_str(&format!(
            "\n#### `{}`\n\n{}\n\n",
            info.name,
            cell(info.description)
        ));
        if info.params.is_empty() {
            o.push_str("No parameters.\n");
            continue;
        }
        o.push_str("| parameter | default | unit | range | meaning |\n|---|---|---|---|---|\n");
        for p in info.params {
            o.push_str(&param_row(p));
        }
    }
    o
}

#[test]
fn reference_page_is_current() {
    let page = page();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("book/src/reference.md");
    if std::env::var_os("TESSERA_UPDATE_BOOK").is_some() {
        std::fs::write(&path, &page).expect("write book/src/reference.md");
    }
    let current = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        current == page,
        "book/src/reference.md is out of date: run `TESSERA_UPDATE_BOOK=1 cargo test --test suite reference::`"
    );
}
