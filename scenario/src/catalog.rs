//! Human-readable listing of every registered plugin and every scenario field.

use std::fmt::Write as _;
use tessera_core::registry::{unit_suffix, ParamKind, PluginKind, Registry};

/// Every plugin by kind with its parameters — a number with its default,
/// unit and range, a choice with its default and one line per option —
/// then every scenario field outside plugins ([`crate::fields::FIELDS`]).
/// Dimensionless numbers show no unit.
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
            match p.kind {
                ParamKind::Number { default, .. } => {
                    let _ = writeln!(
                        o,
                        "      {:<12} default {default}{}, range {}: {}",
                        p.name,
                        unit_suffix(p.unit),
                        p.range_text(),
                        p.description
                    );
                }
                ParamKind::Choice { default, options } => {
                    let _ = writeln!(
                        o,
                        "      {:<12} default {default}, choice: {}",
                        p.name, p.description
                    );
                    for c in options {
                        let _ = writeln!(o, "        {:<12} {}", c.name, c.description);
                    }
                }
            }
        }
    }
    let _ = writeln!(
        o,
        "\nscenario fields (outside plugin parameters; `<name>` is a cell-type name, `<plugin>` any plugin reference):"
    );
    o.push_str(&crate::fields::fields_text());
    o
}
