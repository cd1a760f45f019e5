//! The task table of runs planned in this process: a campaign (`reproduce`,
//! `rheology`) plans its runs as it does for the local executor, each one a
//! resolved scenario ([`tessera_scenario::Loaded`]: the edits, the seed and
//! the reductions applied) and its run directory ([`PlannedRun`]). Each
//! resolved scenario is written to `tasks/<index>.ron` in the campaign
//! directory, and its task is `tessera run tasks/<index>.ron --out DIR
//! --force`: the run the local executor would make, byte for byte (a
//! resolved scenario resolves to itself, and a run's bytes do not depend on
//! the thread count). Once the array has ended, the campaign runs its local
//! path with reuse: every run a task finished is [`reusable`], so only the
//! fits and the report are made on the submitting machine.

use super::{SlurmError, Task};
use crate::one_run::is_finished;
use std::path::{Path, PathBuf};
use tessera_report::files;
use tessera_report::out_dir::{create_dir, io_err, write_atomic};
use tessera_scenario::Loaded;

/// Where the tasks' resolved scenarios go in the campaign directory.
pub const TASK_SCENARIOS: &str = "tasks";

/// One run of a campaign, planned in this process.
#[derive(Debug)]
pub struct PlannedRun {
    /// The run directory (absolute).
    pub dir: PathBuf,
    /// The resolved scenario the local executor would run in it.
    pub loaded: Loaded,
    /// Its relative cost (only chooses which run the time estimate's pilot runs).
    pub cost: f64,
}

/// Whether `run`'s directory holds its finished run (so that the campaign's
/// local path reuses it instead of running it): finished, of the same
/// resolved scenario from the same start state
/// ([`tessera_runner::provenance::holds_run_of`], the rule the local path
/// applies).
pub fn reusable(run: &PlannedRun) -> bool {
    is_finished(&run.dir) && tessera_runner::provenance::holds_run_of(&run.dir, &run.loaded).is_ok()
}

/// Write each run's resolved scenario to `<campaign>/tasks/<index>.ron` and
/// return the task table (index = position in `runs`) whose commands run
/// them with `tessera` (absolute path). A run directory holding the
/// checkpoint of another scenario's run (or one from another start state)
/// loses its `resume.json`, so that its task runs the planned scenario
/// instead of resuming the old one, as the local path does
/// ([`crate::one_run::make`]).
pub fn campaign_tasks(campaign: &Path, runs: &[PlannedRun], tessera: &Path) -> Result<Vec<Task>, SlurmError> {
    for run in runs {
        forget_stale_checkpoint(run)?;
    }
    let dir = campaign.join(TASK_SCENARIOS);
    create_dir(&dir)?;
    let mut tasks = Vec::with_capacity(runs.len());
    for (i, run) in runs.iter().enumerate() {
        let file = dir.join(format!("{i}.ron"));
        write_atomic(&file, run.loaded.resolved_ron().as_bytes())?;
        tasks.push(Task {
            index: i as u32,
            dir: run.dir.clone(),
            command: vec![
                tessera.display().to_string(),
                "run".to_string(),
                file.display().to_string(),
                "--out".to_string(),
                run.dir.display().to_string(),
                // The directory is the campaign's own: a run that never got
                // as far as being resumable starts again in it.
                "--force".to_string(),
            ],
        });
    }
    Ok(tasks)
}

/// Remove `run`'s `resume.json` when its checkpoint is stale
/// ([`crate::one_run::stale_checkpoint`]); whether it did.
fn forget_stale_checkpoint(run: &PlannedRun) -> Result<bool, SlurmError> {
    let Some(why) = crate::one_run::stale_checkpoint(&run.dir, &run.loaded) else {
        return Ok(false);
    };
    tracing::warn!(dir = %run.dir.display(), "{why}: its task runs it again instead of resuming it");
    let resume = run.dir.join(files::RESUME);
    std::fs::remove_file(&resume).map_err(io_err(&resume))?;
    Ok(true)
}
