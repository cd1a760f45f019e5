//! Reading a scenario: RON parsing with `file:line:column` errors, the
//! command-line overrides, and the `load*` functions that parse, edit and
//! resolve in one call (the problems of resolution get their positions here).

use crate::error::ScenarioError;
use crate::locate::Locator;
use crate::model::Scenario;
use crate::resolve::Loaded;
use std::path::Path;
use tessera_core::registry::Registry;

fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Parse scenario text. `path` is used in messages (and nothing else).
pub fn parse_str(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    parse_ron(text, path)
}

/// Parse RON text into `T` (a scenario, a sweep file) with `file:line:column`
/// errors that say what was expected; `Some` is implicit. `path` is used in
/// messages (and nothing else).
pub fn parse_ron<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T, ScenarioError> {
    ron_options()
        .from_str::<T>(text)
        .map_err(|e| ScenarioError::Syntax {
            path: path.to_path_buf(),
            line: e.span.start.line.max(1),
            col: e.span.start.col.max(1),
            message: describe_ron_error(&e.code),
        })
}

fn describe_ron_error(e: &ron::Error) -> String {
    let msg = e.to_string();
    match e {
        ron::Error::Eof => "unexpected end of file (is a closing `)`, `]` or `}` missing?)".to_string(),
        ron::Error::ExpectedComma => "expected a comma `,` between fields or items".to_string(),
        ron::Error::TrailingCharacters => {
            "unexpected text after the end of the file (an extra `)`?)".to_string()
        }
        _ => msg,
    }
}

/// Values replaced on the command line before resolution.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Replaces `seed`.
    pub seed: Option<u64>,
    /// Replaces `stop.max_iterations`.
    pub max_iterations: Option<u64>,
    /// Replaces `output.frames`.
    pub frames: Option<u64>,
}

impl Scenario {
    /// Apply command-line overrides.
    pub fn apply(&mut self, o: &Overrides) {
        if let Some(s) = o.seed {
            self.seed = s;
        }
        if let Some(n) = o.max_iterations {
            self.stop.max_iterations = n;
        }
        if let Some(n) = o.frames {
            self.output.frames = Some(n);
        }
    }
}

/// The text of the file at `path` ([`ScenarioError::Read`] if it cannot be read).
pub fn read_text(path: &Path) -> Result<String, ScenarioError> {
    std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Read, parse and resolve a scenario file with the built-in plugins.
pub fn load(path: &Path) -> Result<Loaded, ScenarioError> {
    load_with(path, &Overrides::default(), &tessera_plugins::builtin_registry())
}

/// Read, parse, apply `overrides` and resolve against `registry`.
pub fn load_with(path: &Path, overrides: &Overrides, registry: &Registry) -> Result<Loaded, ScenarioError> {
    let text = read_text(path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    load_str(&text, path, base, overrides, registry)
}

/// Parse and resolve scenario text; `path` names it in messages, `base_dir`
/// anchors relative paths (`FromState`).
pub fn load_str(
    text: &str,
    path: &Path,
    base_dir: &Path,
    overrides: &Overrides,
    registry: &Registry,
) -> Result<Loaded, ScenarioError> {
    load_str_edited(text, path, base_dir, registry, |s| s.apply(overrides))
}

/// Like [`load_str`], with an arbitrary `edit` of the parsed scenario before
/// resolution (campaigns that vary a parameter); problems keep their line:col.
pub fn load_str_edited(
    text: &str,
    path: &Path,
    base_dir: &Path,
    registry: &Registry,
    edit: impl FnOnce(&mut Scenario),
) -> Result<Loaded, ScenarioError> {
    let mut scenario = parse_str(text, path)?;
    edit(&mut scenario);
    let locator = Locator::new(text);
    scenario.resolve(base_dir, registry).map_err(|mut problems| {
        for p in &mut problems {
            if p.position.is_none() {
                p.position = locator.find(&p.field);
            }
        }
        // In file order; unlocated problems last (the sort is stable).
        problems.sort_by_key(|p| p.position.map_or((usize::MAX, usize::MAX), |q| (q.line, q.col)));
        ScenarioError::Invalid {
            path: path.to_path_buf(),
            problems,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = r#"Scenario(
        name: "t", seed: 3,
        boundary: (name: "box_walls", params: (width: 50, height: 40.0)),
        cell_types: { "a": (stiffness: 1.0, adhesion: 1.0, pressure: 1.0) },
        initial: Random(count: 10, cell_type: "a"),
        energy: [(name: "perimeter_elasticity")],
        monte_carlo: (temperature: 1.0),
        stop: (max_iterations: 10, convergence: (window: 5, rel_change: 0.1)),
    )"#;

    #[test]
    fn params_accept_struct_and_map_syntax() {
        let s = parse_str(MIN, Path::new("t.ron")).unwrap();
        assert_eq!(s.boundary.params.number("width"), Some(50.0));
        let text = MIN.replace("(width: 50, height: 40.0)", r#"{"width": 50.0}"#);
        let s = parse_str(&text, Path::new("t.ron")).unwrap();
        assert_eq!(s.boundary.params.0.len(), 1);
        assert_eq!(s.stop.convergence.unwrap().window, 5);
    }

    #[test]
    fn choices_are_names_bare_or_quoted_and_a_number_is_refused_with_its_position() {
        use tessera_core::registry::ParamValue;
        let reg = tessera_plugins::builtin_registry();
        let with = |fate: &str| {
            MIN.replace(
                "energy: [(name: \"perimeter_elasticity\")],",
                &format!("energy: [(name: \"perimeter_elasticity\")],\n        fate: {fate},"),
            )
        };
        let load = |text: &str| {
            load_str(
                text,
                Path::new("t.ron"),
                Path::new("."),
                &Overrides::default(),
                &reg,
            )
        };
        for fate in [
            r#"(name: "area", params: (death_form: exponential))"#,
            r#"(name: "area", params: (death_form: "exponential"))"#,
            r#"(name: "area", params: {"death_form": exponential})"#,
        ] {
            let l = load(&with(fate)).unwrap_or_else(|e| panic!("{fate}: {e}"));
            assert_eq!(
                l.resolved.fate.params.0["death_form"],
                ParamValue::from("exponential")
            );
            let text = l.resolved_ron();
            assert!(text.contains("death_form: exponential"), "spelt by name: {text}");
            assert_eq!(parse_str(&text, Path::new("r.ron")).unwrap(), l.resolved);
        }
        let e = load(&with(r#"(name: "area", params: (p: 0.01, death_form: 2.0))"#)).unwrap_err();
        let p = &e.problems()[0];
        assert_eq!(p.field, "fate.params.death_form");
        assert_eq!(p.position.map(|q| (q.line, q.col)), Some((7, 48)), "{e}");
        let text = e.to_string();
        assert!(
            text.contains("t.ron:7:48: fate.params.death_form: ")
                && text.contains(
                    "`area.death_form` is a choice: write one of `exponential`, `logistic`; got the number 2"
                ),
            "{text}"
        );
        let e = parse_str(
            &with(r#"(name: "area", params: (death_form: [1]))"#),
            Path::new("t.ron"),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("expected a number or a name, got `[1]`"),
            "{e}"
        );
    }

    #[test]
    fn resolved_round_trips() {
        let reg = tessera_plugins::builtin_registry();
        let l = load_str(
            MIN,
            Path::new("t.ron"),
            Path::new("."),
            &Overrides::default(),
            &reg,
        )
        .unwrap();
        let text = l.resolved_ron();
        assert!(text.contains("height: 40.0"), "{text}");
        let back = parse_str(&text, Path::new("r.ron")).unwrap();
        assert_eq!(back, l.resolved);
        assert_eq!(l.setup.cells.len(), 10);
    }
}
