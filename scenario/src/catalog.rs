//! Human-readable listing of every registered plugin and every scenario field.

use std::fmt::Write as _;
use tessera_core::registry::{ParamSpec, PluginKind, Registry};

/// The valid range of a parameter as text: `[a, b]`, `≥ a`, `≤ b` or `any`.
pub fn range(p: &ParamSpec) -> String {
    match (p.min, p.max) {
        (Some(a), Some(b)) => format!("[{a}, {b}]"),
        (Some(a), None) => format!("≥ {a}"),
        (None, Some(b)) => format!("≤ {b}"),
        (None, None) => "any".to_string(),
    }
}

/// Every plugin by kind with its parameters (default, unit, range, description),
/// then every scenario field outside plugins ([`crate::fields::FIELDS`]).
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
        "\nscenario fields (outside plugin parameters; `<name>` is a cell-type name, `<plugin>` any plugin reference):"
    );
    o.push_str(&crate::fields::fields_text());
    o
}
