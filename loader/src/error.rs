//! [`DylibError`]: why a plugin model could not be loaded, each variant
//! with what to do about it.

use std::path::PathBuf;

/// Why a plugin model could not be loaded. Every variant is bad input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DylibError {
    /// No file at the path.
    #[error("{}: no such plugin library; {hint}", path.display())]
    Missing {
        /// The path, made absolute.
        path: PathBuf,
        /// How to build it or where to look.
        hint: String,
    },
    /// The file is not a loadable shared library.
    #[error("{}: not a shared library: {message}", path.display())]
    NotALibrary {
        /// The file.
        path: PathBuf,
        /// The dynamic loader's own reason.
        message: String,
    },
    /// A shared library without Tessera's root module.
    #[error("{}: not a Tessera plugin (it exports no abi_stable root module; was it built with `#[export_root_module]`?)", .0.display())]
    NotAPlugin(PathBuf),
    /// Built against another interface.
    #[error("{}: built against an incompatible plugin interface: {message}", path.display())]
    Incompatible {
        /// The file.
        path: PathBuf,
        /// What differs (a line or two) and what to do.
        message: String,
    },
    /// The library has no model of that kind and name.
    #[error("{}: no {kind} `{name}` in this plugin; it has: {available}", path.display())]
    UnknownModel {
        /// The file.
        path: PathBuf,
        /// "fate rule", "energy term" or "observer".
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The names it has, comma-separated (or "none").
        available: String,
    },
    /// The plugin refused its configuration (or panicked reading it).
    #[error("{}: {kind} `{name}` rejected its config: {message}", path.display())]
    Config {
        /// The file.
        path: PathBuf,
        /// Model kind.
        kind: &'static str,
        /// Model name.
        name: String,
        /// The plugin's message.
        message: String,
    },
    /// The plugin's config check (interface 2) found problems, each with its field.
    #[error("{}: {kind} `{name}` rejected its config: {}", path.display(), join(problems))]
    ConfigProblems {
        /// The file.
        path: PathBuf,
        /// Model kind.
        kind: &'static str,
        /// Model name.
        name: String,
        /// `(field inside config, message)`; the field is empty for the whole config.
        problems: Vec<(String, String)>,
    },
}

fn describe(field: &str, message: &str) -> String {
    if field.is_empty() {
        message.to_string()
    } else {
        format!("`{field}` {message}")
    }
}

fn join(problems: &[(String, String)]) -> String {
    problems
        .iter()
        .map(|(f, m)| describe(f, m))
        .collect::<Vec<_>>()
        .join("; ")
}

impl DylibError {
    /// The scenario field (under the plugin reference) the error is about.
    pub fn field(&self) -> &'static str {
        match self {
            DylibError::UnknownModel { .. } => "name",
            DylibError::Config { .. } | DylibError::ConfigProblems { .. } => "config",
            _ => "path",
        }
    }

    /// Every problem as `(field under the plugin reference, message)`: one
    /// per bad config field for [`DylibError::ConfigProblems`]
    /// (`config.lifespan`), else one.
    pub fn problems(&self) -> Vec<(String, String)> {
        match self {
            DylibError::ConfigProblems {
                path,
                kind,
                name,
                problems,
            } => problems
                .iter()
                .map(|(f, m)| {
                    let field = if f.is_empty() {
                        "config".to_string()
                    } else {
                        format!("config.{f}")
                    };
                    let message = format!(
                        "{}: {kind} `{name}` rejected its config: {}",
                        path.display(),
                        describe(f, m)
                    );
                    (field, message)
                })
                .collect(),
            e => vec![(e.field().to_string(), e.to_string())],
        }
    }
}
