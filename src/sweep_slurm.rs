//! `tessera sweep --executor slurm`: a sweep's task table through
//! `tessera_campaign::slurm` (a job array, followed with `squeue`, collected
//! through the run directories' done markers), then the same results as the
//! local executor writes.

use crate::fail;
use crate::progress::LineClock;
use clap::Args;
use std::path::Path;
use std::process::ExitCode;
use std::time::Duration;
use tessera_campaign::slurm::{self, SlurmOptions, TaskState};
use tessera_campaign::sweep::{self, local::is_finished, Plan};

/// The Slurm executor's flags (used only with `--executor slurm`).
#[derive(Args, Debug)]
pub struct SlurmArgs {
    /// Slurm: the partition [default: the cluster's].
    #[arg(long)]
    partition: Option<String>,
    /// Slurm: the account to charge [default: yours].
    #[arg(long)]
    account: Option<String>,
    /// Slurm: the time limit of each run, in minutes [default: twice an
    /// estimate plus a minute; the estimate is the longest run's proposal
    /// budget × the cost per proposal a short pilot run measures here]. A run
    /// that reaches it checkpoints; `--resume` continues it.
    #[arg(long, value_name = "MINUTES")]
    time: Option<u64>,
    /// Slurm: at most this many runs at once (the array's %K).
    #[arg(long, value_name = "K")]
    throttle: Option<u32>,
    /// Slurm: CPUs per run (`--cpus-per-task`).
    #[arg(long, default_value_t = 1)]
    cpus_per_task: u32,
    /// Slurm: write sweep.sbatch and tasks.tsv into the sweep directory and
    /// submit nothing.
    #[arg(long)]
    dry_run: bool,
    /// Slurm: seconds between two `squeue` calls.
    #[arg(long, default_value_t = 10.0)]
    poll: f64,
}

/// Every problem with the flags, before anything is written; and that
/// `sbatch` is on PATH unless it is a dry run.
pub fn check(a: &SlurmArgs) -> Vec<String> {
    let mut problems = Vec::new();
    if a.cpus_per_task == 0 {
        problems.push("--cpus-per-task must be ≥ 1".to_string());
    }
    if a.throttle == Some(0) {
        problems.push("--throttle must be ≥ 1".to_string());
    }
    if a.time == Some(0) {
        problems.push("--time must be ≥ 1 minute".to_string());
    }
    if !(a.poll.is_finite() && a.poll > 0.0) {
        problems.push("--poll must be a positive number of seconds".to_string());
    }
    let on_path = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("sbatch").is_file()));
    if !a.dry_run && !on_path {
        problems.push(
            "--executor slurm: `sbatch` is not on PATH (is this a Slurm login node? \
             --dry-run writes the script without submitting it)"
                .to_string(),
        );
    }
    problems
}

/// Write the script, submit what has not finished, follow it, collect.
/// Returns the indices of the tasks that did not finish, or the exit code
/// of a failure that stops the sweep (its runs go on on the cluster).
pub fn run(plan: &Plan, dir: &Path, a: &SlurmArgs) -> Result<Vec<usize>, ExitCode> {
    let dir = std::fs::canonicalize(dir).map_err(|e| fail(&format!("{}: {e}", dir.display()), false))?;
    let tessera = std::env::current_exe().map_err(|e| fail(&format!("where is tessera? {e}"), false))?;
    let tasks: Vec<slurm::Task> = plan
        .tasks
        .iter()
        .map(|t| slurm::Task {
            index: t.index as u32,
            dir: t.run_dir.clone(),
            // The directory is the sweep's own: a run that never got as far
            // as being resumable starts again in it.
            command: std::iter::once(tessera.display().to_string())
                .chain(t.args.iter().cloned())
                .chain(["--force".to_string()])
                .collect(),
        })
        .collect();
    let mut options = SlurmOptions::new(&plan.name, tessera.clone());
    options.partition = a.partition.clone();
    options.account = a.account.clone();
    options.time = a.time.map(|m| Duration::from_secs(m * 60));
    if options.time.is_none() {
        let e = sweep::estimate(plan, &dir).map_err(|e| fail(&e, e.is_bad_input()))?;
        options.estimate = Some(slurm::RunEstimate {
            time: e.per_run,
            how: e.how(),
        });
    }
    println!(
        "time:      {} per run: {}",
        slurm::time_limit(&options),
        slurm::time_limit_reason(&options)
    );
    options.throttle = a.throttle;
    options.cpus_per_task = a.cpus_per_task;
    options.poll = Duration::from_secs_f64(a.poll);
    let bad = |e: slurm::SlurmError| fail(&e, e.is_bad_input());
    let script = slurm::write(&dir, &tasks, &options).map_err(bad)?;
    if a.dry_run {
        println!("script:    {}", script.display());
        println!("tasks:     {}", dir.join(slurm::TASKS).display());
        println!("submit:    (cd {} && sbatch {})", dir.display(), slurm::SBATCH);
        return Err(ExitCode::SUCCESS);
    }
    let todo: Vec<u32> = plan
        .tasks
        .iter()
        .filter(|t| !is_finished(&dir.join(&t.run_dir)))
        .map(|t| t.index as u32)
        .collect();
    if !todo.is_empty() {
        let job = slurm::submit(&dir, &tasks, &options, Some(&todo)).map_err(bad)?;
        eprintln!(
            "submitted job {}: {} of {} runs ({} finished earlier); logs in {}/slurm/",
            job.job_id,
            todo.len(),
            tasks.len(),
            tasks.len() - todo.len(),
            dir.display()
        );
        let clock = LineClock::new();
        let mut last = usize::MAX;
        let followed = slurm::follow(&job, &dir, &options, |left| {
            if left != last || clock.due() {
                eprintln!(
                    "{} job {}: {left} task(s) queued or running",
                    clock.stamp(),
                    job.job_id
                );
                last = left;
            }
            true
        });
        if let Err(e) = followed {
            eprintln!(
                "error: {e}\nthe runs go on on the cluster and keep what they write; \
                 `tessera sweep --resume {} --executor slurm` collects them and runs what is missing",
                dir.display()
            );
            return Err(ExitCode::from(1));
        }
    }
    let states = slurm::collect(&dir, &tasks).map_err(bad)?;
    Ok(plan
        .tasks
        .iter()
        .zip(states)
        .filter(|(t, (_, s))| {
            // A run finished by the local executor has no marker; what
            // counts is the sweep's own test.
            *s != TaskState::Finished && !is_finished(&dir.join(&t.run_dir))
        })
        .map(|(t, (_, s))| {
            let why = match s {
                TaskState::Interrupted => {
                    "interrupted (time limit, preemption or scancel) after a checkpoint".to_string()
                }
                TaskState::Failed(code) if code == tessera_runner::ending::EXIT_DISK_FULL => {
                    "the disk filled (exit code 74); it keeps its last checkpoint".to_string()
                }
                TaskState::Failed(code) => format!("failed with exit code {code}"),
                TaskState::Missing => "killed, cancelled or never ran (no done marker)".to_string(),
                TaskState::Finished => "finished".to_string(),
            };
            eprintln!("error: {}: {why}", dir.join(&t.run_dir).display());
            t.index
        })
        .collect())
}
