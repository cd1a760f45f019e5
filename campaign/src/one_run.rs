//! One run directory of a campaign, made or finished in this process: the
//! in-process executor that every campaign shares (a sweep's local executor,
//! `reproduce`, the rheology campaigns). A finished run of the same resolved
//! scenario from the same start state is reused when the caller asks (the
//! reuse rule, [`tessera_runner::provenance`]: the state file's bytes are
//! compared too, since the resolved scenario names it by path only); an
//! interrupted one is resumed from its checkpoint when it is the run of the
//! same resolved scenario from the same start state (the same rule: a
//! checkpoint finishes the scenario it was written under); anything else is
//! run (again) into the directory, which is the campaign's own. Every run
//! leaves the done marker `tessera run` leaves ([`tessera_runner::ending`]),
//! and a directory's state is read from it as the Slurm executor reads it
//! ([`is_finished`]), so a run directory is the same whoever made it. An
//! [`Interrupt`] (SIGTERM, in the CLI) stops the run with a checkpoint; the
//! next call resumes it.

use std::path::Path;
use tessera_report::files;
use tessera_runner::{Interrupt, RelaxationStore, RunError, RunOutcome};
use tessera_scenario::Loaded;

/// What became of one run directory.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// It already held the finished run.
    Reused,
    /// It ran from the start.
    Ran,
    /// It continued an interrupted run from its checkpoint.
    Resumed,
    /// An [`Interrupt`] stopped it after a checkpoint: the next call resumes it.
    Interrupted,
    /// It failed; why.
    Failed(String),
}

/// The report file of a reproduction; a campaign sweep's point directory
/// is finished when it holds one.
pub const REPORT_JSON: &str = "report.json";

/// Whether the run directory `dir` holds a finished run — or a campaign
/// sweep point's finished reproduction, with its [`REPORT_JSON`]: its done marker
/// says `finished` (as the Slurm executor reads it), its summary is written
/// and nothing is left to resume. A directory without a marker (written by
/// a library caller or by a build before markers) counts as finished on the
/// last two alone; one whose marker says anything else (interrupted,
/// failed, a full disk) does not.
pub fn is_finished(dir: &Path) -> bool {
    let marker_ok = match tessera_report::done::read(dir) {
        Ok(Some(d)) => d.is_finished(),
        Ok(None) => true,
        Err(_) => false,
    };
    (marker_ok && dir.join(files::SUMMARY).is_file() && !tessera_runner::is_resumable(dir))
        || dir.join(REPORT_JSON).is_file()
}

/// How [`make`] makes a run directory; the default reuses nothing, is never
/// interrupted and computes its own relaxation stage.
#[derive(Clone, Debug, Default)]
pub struct MakeOptions<'a> {
    /// Keep a finished run of the same resolved scenario from the same start
    /// state (the reuse rule, [`tessera_runner::provenance`]) instead of
    /// running it again.
    pub reuse: bool,
    /// Stops the run with a checkpoint ([`RunStatus::Interrupted`]; the next
    /// call resumes it).
    pub interrupt: Interrupt,
    /// The campaign's store of shared relaxation stages (the run
    /// directory's files are the same).
    pub relaxations: Option<&'a RelaxationStore>,
}

/// Make the run of `loaded` in `dir` with `options` (see the module docs).
pub fn make(loaded: Loaded, dir: &Path, options: &MakeOptions) -> RunStatus {
    let MakeOptions {
        reuse,
        interrupt,
        relaxations,
    } = options;
    if interrupt.is_requested() {
        return RunStatus::Interrupted;
    }
    if is_finished(dir) {
        if *reuse {
            match tessera_runner::provenance::holds_run_of(dir, &loaded) {
                Ok(()) => return RunStatus::Reused,
                Err(why) => tracing::warn!(dir = %dir.display(), "{why}: running it again"),
            }
        }
    } else if tessera_runner::is_resumable(dir) {
        match stale_checkpoint(dir, &loaded) {
            None => {
                if let Some(status) = resumed(dir, interrupt, *relaxations) {
                    return status;
                }
            }
            Some(why) => tracing::warn!(dir = %dir.display(), "{why}: not resuming it; running it again"),
        }
    }
    let options = tessera_runner::RunOptions {
        force: true,
        interrupt: interrupt.clone(),
        relaxations: *relaxations,
    };
    marked(dir, RunStatus::Ran, || {
        tessera_runner::run_with(loaded, dir, &options, |_| true)
    })
    .unwrap_or_else(|e| RunStatus::Failed(e.to_string()))
}

/// Why the interrupted run in `dir` must not be resumed as the run of
/// `loaded`, if it must not: a checkpoint finishes the scenario it was
/// written under, so one of another resolved scenario (an edit changed
/// since the run started) or from another start state would finish the old
/// run (the reuse rule, [`tessera_runner::provenance::holds_run_of`]).
/// `None` too when `dir` holds nothing to resume. The local path runs such a
/// directory again; the Slurm path removes its `resume.json` before it
/// submits ([`crate::slurm::campaign_tasks`]).
pub fn stale_checkpoint(dir: &Path, loaded: &Loaded) -> Option<tessera_runner::provenance::Mismatch> {
    if is_finished(dir) || !tessera_runner::is_resumable(dir) {
        return None;
    }
    tessera_runner::provenance::holds_run_of(dir, loaded).err()
}

/// Resume the interrupted run in `dir`; `None` when it cannot be resumed
/// (it is then run again).
fn resumed(dir: &Path, interrupt: &Interrupt, relaxations: Option<&RelaxationStore>) -> Option<RunStatus> {
    let options = tessera_runner::ResumeOptions {
        interrupt: interrupt.clone(),
        relaxations,
        ..Default::default()
    };
    match marked(dir, RunStatus::Resumed, || {
        tessera_runner::resume_with(dir, &options, |_| true)
    }) {
        Ok(status) => Some(status),
        Err(e) if e.is_disk_full() => Some(RunStatus::Failed(e.to_string())),
        Err(e) => {
            tracing::warn!(dir = %dir.display(), "cannot resume ({e}): running it again");
            None
        }
    }
}

/// Run `f` (a run or a resume of `dir`), leave its done marker in `dir` and
/// say what became of it (`ok`: what a success is called); an error that
/// is neither an interruption nor a panic comes back as it is. A panic is a
/// failed run, not the end of the campaign.
fn marked(
    dir: &Path,
    ok: RunStatus,
    f: impl FnOnce() -> Result<RunOutcome, RunError>,
) -> Result<RunStatus, RunError> {
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).ok();
    let ending = tessera_runner::ending::ending(result.as_ref());
    if let Err(e) = tessera_runner::ending::mark(dir, ending) {
        tracing::warn!(dir = %dir.display(), "cannot write the done marker: {e}");
    }
    match result {
        None => Ok(RunStatus::Failed("the run panicked (a bug)".to_string())),
        Some(Ok(o)) => Ok(match o.summary.failure {
            Some(f) => RunStatus::Failed(f),
            None => ok,
        }),
        Some(Err(RunError::Interrupted { .. })) => Ok(RunStatus::Interrupted),
        Some(Err(e)) => Err(e),
    }
}
