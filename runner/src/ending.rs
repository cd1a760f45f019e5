//! How a run ended, in the two forms others read: the exit code of the
//! process (`tessera run`, `tessera resume`) and the done marker it leaves
//! in the run directory (`tessera_report::done`). The CLI and the
//! in-process executors (a sweep's local executor) both go through
//! [`ending`], so that a run directory's marker does not depend on who ran
//! it.

use crate::{RunError, RunOutcome};
use std::path::Path;
use tessera_report::done::{Done, DoneStatus};
use tessera_report::OutputError;

/// The run finished (also when the population left the fate cycle's band).
pub const EXIT_OK: u8 = 0;
/// Any other failure (a plugin failed at run time, an IO error).
pub const EXIT_FAILED: u8 = 1;
/// Bad input: the scenario, the arguments, a refused output directory.
pub const EXIT_BAD_INPUT: u8 = 2;
/// The disk (or the quota) filled while the run wrote its directory
/// (EX_IOERR). The directory keeps its last checkpoint: free some space and
/// `tessera resume` continues it.
pub const EXIT_DISK_FULL: u8 = 74;
/// SIGTERM or SIGINT stopped the run after a checkpoint (EX_TEMPFAIL):
/// `tessera resume` continues it.
pub const EXIT_INTERRUPTED: u8 = 75;
/// The run panicked (a bug), as Rust's own default.
pub const EXIT_PANICKED: u8 = 101;

/// How one run ended: its exit code, and its done marker's status — `None`
/// when the directory was never the run's (refused: not empty, in use, or
/// not a run directory; or the run did not get as far as creating it), so
/// that no marker is written there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ending {
    /// The exit code of the process that ran it.
    pub exit_code: u8,
    /// The done marker's status.
    pub status: Option<DoneStatus>,
}

impl Ending {
    /// The marker to write, if any.
    pub fn marker(&self) -> Option<Done> {
        self.status.map(|status| Done {
            exit_code: self.exit_code,
            status,
        })
    }
}

/// The ending of a run from its result; `None` when it panicked.
pub fn ending(result: Option<&Result<RunOutcome, RunError>>) -> Ending {
    let (exit_code, status) = match result {
        None => (EXIT_PANICKED, Some(DoneStatus::Panicked)),
        Some(Ok(o)) if o.summary.failure.is_some() => (EXIT_FAILED, Some(DoneStatus::PluginFailed)),
        Some(Ok(_)) => (EXIT_OK, Some(DoneStatus::Finished)),
        Some(Err(RunError::Interrupted { .. })) => (EXIT_INTERRUPTED, Some(DoneStatus::Interrupted)),
        Some(Err(e)) if e.is_disk_full() => (EXIT_DISK_FULL, Some(DoneStatus::Failed)),
        // The run had the directory (a file that could not be written): it
        // failed there.
        Some(Err(RunError::Output(OutputError::Io { .. }))) => (EXIT_FAILED, Some(DoneStatus::Failed)),
        Some(Err(e)) if e.is_bad_input() => (EXIT_BAD_INPUT, None),
        Some(Err(_)) => (EXIT_FAILED, None),
    };
    Ending { exit_code, status }
}

/// Write the done marker of `ending` into `dir` when it has one and `dir`
/// is a directory.
pub fn mark(dir: &Path, ending: Ending) -> Result<(), OutputError> {
    match ending.marker() {
        Some(done) if dir.is_dir() => tessera_report::done::write(dir, done),
        _ => Ok(()),
    }
}

/// Let a closed standard output end the process as it ends `yes | head`:
/// quietly, killed by SIGPIPE (the shell's status 141), instead of a panic
/// "failed printing to stdout: Broken pipe" at the next `println!`.
///
/// Rust starts every program with SIGPIPE ignored, so a write to a pipe
/// whose reader has gone returns an error, which `print!` turns into a
/// panic. This puts back the default action. Call it first thing in `main`
/// of a program that prints its results (the CLI, the examples); a program
/// that writes into a pipe it must survive losing should not.
pub fn closed_stdout_ends_process() {
    #[cfg(unix)]
    // SAFETY: `signal` with `SIG_DFL` installs no handler of ours; it only
    // resets the disposition Rust's runtime set before `main`.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Whether `e` is a full disk or an exceeded quota.
pub(crate) fn is_storage_full(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded
    )
}
