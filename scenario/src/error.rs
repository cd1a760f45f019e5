//! What can be wrong with a scenario: one [`Problem`] per field, all of
//! them in one [`ScenarioError`].

use crate::locate::Position;
use std::fmt;
use std::path::{Path, PathBuf};

/// One problem found while validating a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Field path, e.g. `cell_types.epithelial.stiffness` or `energy[1].name`.
    pub field: String,
    /// Where in the scenario file, when it could be found.
    pub position: Option<Position>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(p) = self.position {
            write!(f, "{}:{}: ", p.line, p.col)?;
        }
        write!(f, "{}: {}", self.field, self.message)
    }
}

/// Why a scenario could not be loaded. Every variant is bad input.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file (a scenario, or a file that names one) could not be read.
    #[error("{}: cannot read the file: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The RON is malformed or has the wrong shape.
    #[error("{}:{line}:{col}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        col: usize,
        /// What was expected.
        message: String,
    },
    /// The scenario parsed but some values are invalid; all problems are listed.
    #[error("{}", format_invalid(path, problems))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem found.
        problems: Vec<Problem>,
    },
}

fn format_invalid(path: &Path, problems: &[Problem]) -> String {
    problem_list(
        &format!("{}: invalid scenario", path.display()),
        problems.iter().map(|p| format!("{}:{p}", path.display())),
    )
}

/// `HEADING, n problem(s):` and one indented line per problem: how every
/// list of problems (a scenario's, a sweep's) is shown.
pub fn problem_list(heading: &str, problems: impl ExactSizeIterator<Item = String>) -> String {
    let n = problems.len();
    let mut s = format!("{heading}, {n} problem{}:", if n == 1 { "" } else { "s" });
    for p in problems {
        s.push_str("\n  ");
        s.push_str(&p);
    }
    s
}

impl ScenarioError {
    /// The problems of an [`ScenarioError::Invalid`] error (empty otherwise).
    pub fn problems(&self) -> &[Problem] {
        match self {
            ScenarioError::Invalid { problems, .. } => problems,
            _ => &[],
        }
    }
}
