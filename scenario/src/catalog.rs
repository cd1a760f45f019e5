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

/// What a plugin library offers (`tessera plugins --library FILE`): its
/// file, hash and interface version, then each model with its config's
/// fields, defaults, units and meanings.
pub fn library_catalog(d: &tessera_loader::LibraryDescription) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}", d.file.path.display());
    let _ = writeln!(
        o,
        "  interface version {}, sha256 {}",
        d.interface_version, d.file.sha256
    );
    let mut current = "";
    for m in &d.models {
        if m.kind != current {
            let _ = writeln!(o, "\n{}s:", m.kind);
            current = m.kind;
        }
        let _ = writeln!(o, "  {:<22} {}", m.name, m.description);
        match &m.params {
            None => {
                let _ = writeln!(
                    o,
                    "      (parameters not described: the model reads its config itself{})",
                    if d.interface_version < 2 {
                        "; built against interface version 1"
                    } else {
                        ""
                    }
                );
            }
            Some(p) if p.is_empty() => {
                let _ = writeln!(o, "      (no parameters)");
            }
            Some(params) => {
                for p in params {
                    let unit = if p.unit.is_empty() || p.unit == "1" {
                        String::new()
                    } else {
                        format!(" {}", p.unit)
                    };
                    let doc = if p.doc.is_empty() {
                        String::new()
                    } else {
                        format!(": {}", p.doc)
                    };
                    let _ = writeln!(o, "      {:<16} default {}{unit}{doc}", p.name, p.default);
                }
            }
        }
    }
    let _ = writeln!(
        o,
        "\nin a scenario: plugin(path: \"{}\", name: \"<name>\", config: (<field>: <value>, …)); a field left out takes its default",
        d.file.path.display()
    );
    o
}
