//! Human-readable listing of every registered plugin and the cell-type fields.

use std::fmt::Write as _;
use tessera_core::registry::{ParamSpec, PluginKind, Registry};

/// The cell-type fields of a scenario: name, unit, meaning.
pub const CELL_TYPE_FIELDS: &[(&str, &str, &str)] = &[
    ("stiffness", "ε/µm²", "cortex stiffness k in ½k(P − 2√(πA))²; ≥ 0"),
    (
        "adhesion",
        "ε/µm",
        "adhesion coefficient γ; an interface uses the lower of its two cells' values; ≥ 0",
    ),
    (
        "pressure",
        "ε",
        "internal pressure coefficient λ in −λ log(A/A0); finite",
    ),
    (
        "phantom",
        "bool",
        "optional (default false): a placeholder type that never dies or divides and is not counted in N_start",
    ),
];

fn range(p: &ParamSpec) -> String {
    match (p.min, p.max) {
        (Some(a), Some(b)) => format!("[{a}, {b}]"),
        (Some(a), None) => format!("≥ {a}"),
        (None, Some(b)) => format!("≤ {b}"),
        (None, None) => "any".to_string(),
    }
}

/// Every plugin by kind with its parameters (default, unit, range, description),
/// then the cell-type fields.
pub fn plugin_catalog(registry: &Registry) -> String {
    let mut o = String::new();
    let mut current: Option<PluginKind> = None;
    for (kind, info) in registry.all() {
        if current != Some(kind) {
            if current.is_some() {
                o.push('\n');
            }
            let _ = writeln!(o, "{} plugins:", kind.as_str());
            current = Some(kind);
        }
        let _ = writeln!(o, "  {:<22} {}", info.name, info.description);
        if info.params.is_empty() {
            let _ = writeln!(o, "      (no parameters)");
        }
        for p in info.params {
            let _ = writeln!(
                o,
                "      {:<12} default {} {}, range {}: {}",
                p.name,
                p.default,
                p.unit,
                range(p),
                p.description
            );
        }
    }
    let _ = writeln!(
        o,
        "\ncell type fields (cell_types: {{ \"name\": (stiffness: .., adhesion: .., pressure: ..) }}):"
    );
    for (name, unit, desc) in CELL_TYPE_FIELDS {
        let _ = writeln!(o, "  {name:<12} {unit:<7} {desc}");
    }
    o
}
