//! The Slurm executor: many runs as one Slurm job array, one run per task.
//!
//! It knows nothing of how the runs were planned. It takes a task table —
//! for each task an index, a run directory and the command line that starts
//! the run — and [`SlurmOptions`], and:
//!
//! - writes the batch script `sweep.sbatch` and the task table `tasks.tsv`
//!   into the campaign directory ([`write`]; `--dry-run` stops there): a job
//!   array with a `%K` throttle, `--cpus-per-task`, a time limit (given, or
//!   twice a per-run estimate plus a minute), `--requeue`, one log per task;
//! - submits it with `sbatch` ([`submit`]), or only the tasks that have not
//!   finished ([`unfinished`], for `--resume`);
//! - follows the array with `squeue` until none of its tasks is queued or
//!   running ([`follow`]); `squeue` failing (the controller cannot be
//!   reached: it prints an error, exits 1 and lists nothing) is an error, not
//!   "done";
//! - collects each task's done marker ([`collect`];
//!   `tessera_report::done`): a task without one was killed outright,
//!   cancelled, or never ran.
//!
//! Each task's script runs `tessera resume DIR` when its directory holds an
//! unfinished run (a requeued or resubmitted task continues from its
//! checkpoint) and the task's command otherwise, and does nothing for a
//! directory whose marker says finished. SIGTERM (Slurm sends it at the time
//! limit, on preemption and on `scancel`, before SIGKILL) reaches `tessera`
//! (the task's shell `exec`s it), which writes a checkpoint and exits with 75; with `--requeue` a preempted
//! task is requeued by Slurm and resumes from that checkpoint; a timed-out or
//! cancelled one is finished by a resubmission of the unfinished tasks.
//!
//! The files: `script.rs` writes the two files, `queue.rs` talks to
//! `sbatch` and `squeue` and reads the markers, `resolved.rs` makes the task
//! table of a campaign whose runs were planned in this process (`reproduce`,
//! `rheology`: each run's resolved scenario, run by `tessera run`).

mod queue;
mod resolved;
mod script;

pub use queue::{
    collect, earlier_job, follow, queued, record_job, submit, unfinished, Submitted, TaskState, JOB_FILE,
};
pub use resolved::{campaign_tasks, reusable, PlannedRun, TASK_SCENARIOS};
pub use script::{time_limit, time_limit_reason, write, SBATCH, TASKS};

use std::path::PathBuf;
use std::time::Duration;

/// One task: one run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Task {
    /// The array index (unique within the table).
    pub index: u32,
    /// The run directory (absolute, or relative to the campaign directory).
    pub dir: PathBuf,
    /// The command line that starts the run (program first), for example
    /// `tessera run DIR/scenario.ron --out DIR --force`.
    pub command: Vec<String>,
}

/// An estimate of one run's wall time and how it was derived (the batch
/// script says so beside the time limit it gives).
#[derive(Clone, Debug, PartialEq)]
pub struct RunEstimate {
    /// The estimated wall time of one run (the longest).
    pub time: Duration,
    /// How it was derived, in one line.
    pub how: String,
}

/// How to submit.
#[derive(Clone, Debug, PartialEq)]
pub struct SlurmOptions {
    /// The job's name (`--job-name`).
    pub job_name: String,
    /// The `tessera` program the tasks run `resume` with (absolute path).
    pub tessera: PathBuf,
    /// `--partition`, if not the cluster's default.
    pub partition: Option<String>,
    /// `--account`, if needed.
    pub account: Option<String>,
    /// `--cpus-per-task` (also each run's thread count, through
    /// `SLURM_CPUS_PER_TASK`).
    pub cpus_per_task: u32,
    /// At most this many tasks at once (the array's `%K`); `None`: no limit.
    pub throttle: Option<u32>,
    /// The time limit of each task (`--time`), if given.
    pub time: Option<Duration>,
    /// An estimate of one run's wall time, for the time limit when
    /// [`SlurmOptions::time`] is not given ([`time_limit`]).
    pub estimate: Option<RunEstimate>,
    /// Further `#SBATCH` options, written as given (e.g. `--qos=short`).
    pub extra: Vec<String>,
    /// How often `squeue` is asked (s).
    pub poll: Duration,
}

impl SlurmOptions {
    /// Options with the defaults: one CPU per task, no throttle, the limit
    /// from the estimate (an hour without one), `squeue` every 10 s.
    pub fn new(job_name: &str, tessera: PathBuf) -> SlurmOptions {
        SlurmOptions {
            job_name: job_name.to_string(),
            tessera,
            partition: None,
            account: None,
            cpus_per_task: 1,
            throttle: None,
            time: None,
            estimate: None,
            extra: Vec::new(),
            poll: Duration::from_secs(10),
        }
    }
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum SlurmError {
    /// The task table or the options cannot be written as a batch script.
    #[error("{0}")]
    BadInput(String),
    /// A Slurm command is not on PATH.
    #[error("`{0}` is not on PATH: is this a Slurm login node? (or use --executor local)")]
    NotFound(String),
    /// A Slurm command failed (exit status and its stderr).
    #[error("`{command}` failed ({status}): {stderr}")]
    Command {
        /// The command line.
        command: String,
        /// Its exit status.
        status: String,
        /// What it printed on stderr.
        stderr: String,
    },
    /// A file could not be read or written.
    #[error(transparent)]
    Output(#[from] tessera_report::OutputError),
}

impl SlurmError {
    /// Whether the failure is the user's input (exit code 2).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, SlurmError::BadInput(_) | SlurmError::NotFound(_))
    }
}
