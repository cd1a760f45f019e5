//! The local executor: the task table on `jobs` worker threads.
//! Each task is a `tessera run` of its point's scenario with its seed into
//! its run directory, done in this process ([`tessera_runner::run`]). A run
//! directory that holds a finished run of the same resolved scenario is
//! reused; one that holds an interrupted run is resumed
//! ([`tessera_runner::resume`]); anything else is run (again). So running a
//! sweep again — or `--resume` — does what is missing and nothing else.
//!
//! Each task goes through [`crate::one_run::make`], which every campaign
//! shares: it leaves the done marker `tessera run` leaves, and a run
//! directory's state is read from it as the Slurm executor reads it
//! ([`is_finished`]), so a run directory is the same whichever executor
//! wrote it.

use super::plan::{point_file, Plan, Task};
use super::SweepError;
pub use crate::one_run::{is_finished, RunStatus};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;
use tessera_scenario::Overrides;

/// Options of the local executor.
#[derive(Clone, Debug, Default)]
pub struct LocalOptions {
    /// Runs at a time (≥ 1).
    pub jobs: usize,
    /// Stops every run with a checkpoint when requested (SIGTERM, in the
    /// CLI); the runs not yet started are not started. `--resume` finishes them.
    pub interrupt: tessera_runner::Interrupt,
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

/// Run every task of `plan` that is not finished, `opts.jobs` at a time,
/// in the sweep directory `dir`; `on_done` sees each task as it ends (in
/// any order). The outcomes come back in task order.
pub fn run_local(
    plan: &Plan,
    dir: &Path,
    opts: &LocalOptions,
    on_done: impl Fn(&Task, &TaskOutcome) + Sync,
) -> Result<Vec<TaskOutcome>, SweepError> {
    // Plain threads taking the next task from a counter, not a rayon pool: a
    // campaign point runs its reproduction on a pool of its own, and a rayon
    // worker that waits on another pool steals from its own meanwhile, so a
    // rayon pool of `jobs` workers would start every point at once.
    let workers = opts.jobs.max(1).min(plan.tasks.len().max(1));
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<TaskOutcome>>> = Mutex::new(vec![None; plan.tasks.len()]);
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(task) = plan.tasks.get(i) else { break };
                let started = Instant::now();
                let status = run_task(plan, dir, task, opts);
                let outcome = TaskOutcome {
                    index: task.index,
                    status,
                    seconds: started.elapsed().as_secs_f64(),
                };
                on_done(task, &outcome);
                if let Ok(mut v) = slots.lock() {
                    v[i] = Some(outcome);
                }
            });
        }
    });
    let outcomes = slots
        .into_inner()
        .map_err(|_| SweepError::Directory("a sweep worker panicked".into()))?
        .into_iter()
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| SweepError::Directory("a sweep worker stopped before its task ended".into()))?;
    Ok(outcomes)
}

fn run_task(plan: &Plan, dir: &Path, task: &Task, opts: &LocalOptions) -> RunStatus {
    let rd = dir.join(&task.run_dir);
    let Some(text) = plan
        .points
        .iter()
        .position(|p| p.id == task.point)
        .and_then(|i| plan.scenarios.get(i))
    else {
        return RunStatus::Failed(format!("the plan has no point {}", task.point));
    };
    if plan.campaign {
        return super::campaign::run_point(text, &rd, &opts.interrupt);
    }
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
    let make = crate::one_run::MakeOptions {
        reuse: true,
        interrupt: opts.interrupt.clone(),
        relaxations: None,
    };
    crate::one_run::make(loaded, &rd, &make)
}
