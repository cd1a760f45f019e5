//! The local executor: the task table on a rayon pool of `jobs` workers.
//! Each task is a `tessera run` of its point's scenario with its seed into
//! its run directory, done in this process ([`tessera_runner::run`]). A run
//! directory that holds a finished run of the same resolved scenario is
//! reused; one that holds an interrupted run is resumed
//! ([`tessera_runner::resume`]); anything else is run (again). So running a
//! sweep again — or `--resume` — does what is missing and nothing else.

use super::plan::{point_file, Plan, Task};
use super::SweepError;
use std::path::Path;
use std::time::Instant;
use tessera_report::files;
use tessera_scenario::Overrides;

/// Options of the local executor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LocalOptions {
    /// Runs at a time (≥ 1).
    pub jobs: usize,
}

/// What became of one task.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Its run directory already held the finished run.
    Reused,
    /// It ran from the start.
    Ran,
    /// It continued an interrupted run from its checkpoint.
    Resumed,
    /// It failed; why.
    Failed(String),
}

/// One finished task, as the progress callback sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskOutcome {
    /// The task's index in the table.
    pub index: usize,
    /// What became of it.
    pub status: RunStatus,
    /// Wall time of this call (s).
    pub seconds: f64,
}

/// Whether the run directory `dir` holds a finished run (its summary is
/// written and nothing is left to resume).
pub fn is_finished(dir: &Path) -> bool {
    dir.join(files::SUMMARY).is_file() && !tessera_runner::is_resumable(dir)
}

/// Run every task of `plan` that is not finished, `opts.jobs` at a time,
/// in the sweep directory `dir`; `on_done` sees each task as it ends (in
/// any order). The outcomes come back in task order.
pub fn run_local(
    plan: &Plan,
    dir: &Path,
    opts: &LocalOptions,
    on_done: impl Fn(&Task, &TaskOutcome) + Sync,
) -> Result<Vec<TaskOutcome>, SweepError> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| SweepError::Directory(format!("cannot start {} workers: {e}", opts.jobs)))?;
    let outcomes = pool.install(|| {
        plan.tasks
            .par_iter()
            .with_max_len(1)
            .map(|task| {
                let started = Instant::now();
                let status = run_task(plan, dir, task);
                let outcome = TaskOutcome {
                    index: task.index,
                    status,
                    seconds: started.elapsed().as_secs_f64(),
                };
                on_done(task, &outcome);
                outcome
            })
            .collect::<Vec<_>>()
    });
    Ok(outcomes)
}

fn run_task(plan: &Plan, dir: &Path, task: &Task) -> RunStatus {
    let rd = dir.join(&task.run_dir);
    let Some(text) = plan
        .points
        .iter()
        .position(|p| p.id == task.point)
        .and_then(|i| plan.scenarios.get(i))
    else {
        return RunStatus::Failed(format!("the plan has no point {}", task.point));
    };
    let scenario_path = dir.join(point_file(&task.point));
    let base_dir = scenario_path.parent().unwrap_or(dir);
    let overrides = Overrides {
        seed: Some(task.seed),
        ..Overrides::default()
    };
    let registry = tessera_plugins::builtin_registry();
    let loaded = match tessera_scenario::load_str(text, &scenario_path, base_dir, &overrides, &registry) {
        Ok(l) => l,
        Err(e) => return RunStatus::Failed(e.to_string()),
    };
    if is_finished(&rd) {
        let same =
            std::fs::read_to_string(rd.join(files::RESOLVED)).is_ok_and(|t| t == loaded.resolved_ron());
        if same {
            return RunStatus::Reused;
        }
        tracing::warn!(dir = %rd.display(), "the run directory holds another scenario's run: running it again");
    } else if tessera_runner::is_resumable(&rd) {
        return match tessera_runner::resume(&rd, |_| true) {
            Ok(_) => RunStatus::Resumed,
            Err(e) => {
                tracing::warn!(dir = %rd.display(), "cannot resume ({e}): running it again");
                match tessera_runner::run(loaded, &rd, true, |_| true) {
                    Ok(_) => RunStatus::Ran,
                    Err(e) => RunStatus::Failed(e.to_string()),
                }
            }
        };
    }
    match tessera_runner::run(loaded, &rd, true, |_| true) {
        Ok(o) if o.summary.failure.is_some() => RunStatus::Failed(o.summary.failure.unwrap_or_default()),
        Ok(_) => RunStatus::Ran,
        Err(e) => RunStatus::Failed(e.to_string()),
    }
}
