//! `tessera sweep`: a declarative sweep file ([`file`]) planned into points
//! and runs ([`plan`]: every problem found before anything runs, a stable id
//! per point), a sweep directory that holds the plan, each point's resolved
//! scenario and its run directories ([`dir`]), the local executor
//! ([`local`]: `--jobs` worker threads that run what is missing and reuse
//! what is finished), a per-run time estimate for a batch system's time
//! limit ([`estimate`]: a pilot of the longest point) and the results
//! ([`results`]: the rows, read from the run directories; [`output`]: the
//! files and charts, with [`influence`] and [`tradeoffs`]), which depend only
//! on the run directories — not on the executor, the number of workers or
//! the order runs finish in.
//!
//! The sweep directory:
//!
//! ```text
//! <dir>/plan.json             the plan: parameters, collected values, points, the task table
//! <dir>/points/<id>.ron       each point's resolved scenario (absolute paths; the first seed)
//! <dir>/runs/<id>-s<seed>/    one run directory per point and seed (`tessera run`'s layout)
//! <dir>/results.csv, results.json
//! <dir>/influence.csv         each parameter's influence on each value (two or more parameters)
//! <dir>/claims.csv, tradeoffs.csv  a campaign sweep's claims by point, and pairs that trade off
//! <dir>/charts/<value>.svg    one chart per collected value
//! ```

pub mod campaign;
pub mod design;
pub mod dir;
pub mod estimate;
pub mod file;
pub mod influence;
pub mod local;
pub mod output;
pub mod plan;
pub mod results;
pub mod sobol;
pub mod tradeoffs;

pub use dir::{check_dir, lock, read_plan, write_plan};
pub use estimate::{estimable, estimate, estimate_run, Estimate};
pub use file::{Campaign, CampaignMode, Design, Item, SweepFile, Values, Vary};
pub use local::{run_local, LocalOptions, RunStatus, TaskOutcome};
pub use output::write_results;
pub use plan::{plan, Plan, Point, Task};
pub use results::Results;

use std::fmt;
use std::path::PathBuf;
use tessera_report::OutputError;
use tessera_scenario::{Problem, ScenarioError};

/// A problem in a sweep file or in a scenario it uses.
#[derive(Clone, Debug, PartialEq)]
pub struct Located {
    /// The file the problem is in (the sweep file, or its base scenario).
    pub file: PathBuf,
    /// The problem, with its field path and position in that file.
    pub problem: Problem,
}

impl fmt::Display for Located {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.file.display(), self.problem)
    }
}

/// Why a sweep cannot be planned, run or collected.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file cannot be read, or is malformed RON or has the wrong
    /// shape (`file:line:column` and what was expected).
    #[error(transparent)]
    File(#[from] ScenarioError),
    /// The sweep or its scenarios have problems; all of them are listed.
    #[error("{}", format_invalid(problems))]
    Invalid {
        /// Every problem found.
        problems: Vec<Located>,
    },
    /// The sweep directory is refused (it holds another sweep or other files).
    #[error("{0}")]
    Directory(String),
    /// File IO failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

fn format_invalid(problems: &[Located]) -> String {
    tessera_scenario::problem_list("invalid sweep", problems.iter().map(Located::to_string))
}

impl SweepError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            SweepError::Output(e) => e.is_bad_input(),
            _ => true,
        }
    }
}
