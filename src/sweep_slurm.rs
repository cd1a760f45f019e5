//! `--executor slurm` of `tessera sweep`, `tessera reproduce` and `tessera
//! rheology`: a task table through `tessera_campaign::slurm` (a job array,
//! followed with `squeue`, collected through the run directories' done
//! markers), then the same results as the local executor writes — a sweep's
//! results, or a campaign's fits and report, made here from the runs the
//! cluster finished ([`run_campaign`]).

use crate::fail;
use crate::progress::LineClock;
use clap::Args;
use std::path::{Path, PathBuf};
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

impl SlurmArgs {
    /// Whether `--time` gave the tasks' limit (else it is estimated).
    pub fn time_given(&self) -> bool {
        self.time.is_some()
    }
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

/// The Slurm flags given without `--executor slurm`, one problem each: the
/// local executor would ignore them, and a `--dry-run` that runs everything
/// is the opposite of what was asked.
pub fn local_problems(a: &SlurmArgs) -> Vec<String> {
    let given = [
        ("--partition", a.partition.is_some()),
        ("--account", a.account.is_some()),
        ("--time", a.time.is_some()),
        ("--throttle", a.throttle.is_some()),
        ("--cpus-per-task", a.cpus_per_task != 1),
        ("--dry-run", a.dry_run),
        ("--poll", a.poll != 10.0),
    ];
    given
        .iter()
        .filter(|(_, g)| *g)
        .map(|(flag, _)| {
            format!(
                "{flag} is a flag of the Slurm executor: add `--executor slurm`, or leave it out to run here"
            )
        })
        .collect()
}

/// Every problem with the Slurm flags: [`check`] when the runs go to Slurm
/// (`on_slurm`), [`local_problems`] when they run on this machine.
pub fn check_for(on_slurm: bool, a: &SlurmArgs) -> Vec<String> {
    if on_slurm {
        check(a)
    } else {
        local_problems(a)
    }
}

/// The options the flags give (the time estimate is the caller's).
fn options(name: &str, tessera: std::path::PathBuf, a: &SlurmArgs) -> SlurmOptions {
    let mut options = SlurmOptions::new(name, tessera);
    options.partition = a.partition.clone();
    options.account = a.account.clone();
    options.time = a.time.map(|m| Duration::from_secs(m * 60));
    options.throttle = a.throttle;
    options.cpus_per_task = a.cpus_per_task;
    options.poll = Duration::from_secs_f64(a.poll);
    options
}

/// The campaign directory, absolute (the tasks run elsewhere), and this
/// program (the tasks run it).
fn locations(dir: &Path) -> Result<(PathBuf, PathBuf), ExitCode> {
    let dir = std::fs::canonicalize(dir).map_err(|e| fail(&format!("{}: {e}", dir.display()), false))?;
    let tessera = std::env::current_exe().map_err(|e| fail(&format!("where is tessera? {e}"), false))?;
    Ok((dir, tessera))
}

/// Write the script, submit what has not finished, follow it, collect.
/// Returns the indices of the tasks that did not finish, or the exit code
/// of a failure that stops the sweep (its runs go on on the cluster).
pub fn run(plan: &Plan, dir: &Path, a: &SlurmArgs) -> Result<Vec<usize>, ExitCode> {
    let (dir, tessera) = locations(dir)?;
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
    let mut options = options(&plan.name, tessera, a);
    if options.time.is_none() {
        let e = sweep::estimate(plan, &dir).map_err(|e| fail(&e, e.is_bad_input()))?;
        options.estimate = Some(slurm::RunEstimate {
            time: e.per_run,
            how: e.how(),
        });
    }
    let resume = format!("`tessera sweep --resume {} --executor slurm`", dir.display());
    let finished = |i: usize| is_finished(&dir.join(&plan.tasks[i].run_dir));
    let unfinished = execute(&dir, &tasks, &options, a, &resume, finished)?;
    Ok(unfinished.into_iter().map(|i| i as usize).collect())
}

/// A campaign planned in this process (`reproduce`, `rheology`) through
/// Slurm: each run's resolved scenario as a task (`tessera run`,
/// [`slurm::campaign_tasks`]), submitted, followed and collected as a
/// sweep's. `Ok` when every run has finished (the caller then makes its
/// fits and report with reuse, running nothing); else the exit code: 0
/// after a dry run, 1 when runs did not finish (`resume`, the command that
/// finishes them, is said) or Slurm failed.
pub fn run_campaign(
    name: &str,
    dir: &Path,
    runs: &[slurm::PlannedRun],
    a: &SlurmArgs,
    resume: &str,
) -> Result<(), ExitCode> {
    let (dir, tessera) = locations(dir)?;
    let bad = |e: slurm::SlurmError| fail(&e, e.is_bad_input());
    let tasks = slurm::campaign_tasks(&dir, runs, &tessera).map_err(bad)?;
    let mut options = options(name, tessera, a);
    if options.time.is_none() {
        // The pilot runs the costliest run's resolved scenario.
        let i = (0..runs.len())
            .max_by(|&x, &y| runs[x].cost.total_cmp(&runs[y].cost))
            .unwrap_or(0);
        let what = format!("its costliest run, {}", rel(&dir, &runs[i].dir));
        let file = dir.join(slurm::TASK_SCENARIOS).join(format!("{i}.ron"));
        let (time, how) = sweep::estimate_run(&file, &what, &dir).map_err(|e| fail(&e, e.is_bad_input()))?;
        options.estimate = Some(slurm::RunEstimate { time, how });
    }
    let unfinished = execute(&dir, &tasks, &options, a, resume, |i| slurm::reusable(&runs[i]))?;
    if unfinished.is_empty() {
        eprintln!(
            "all {} runs finished on the cluster; the fits and the report are made here",
            runs.len()
        );
        Ok(())
    } else {
        eprintln!(
            "{} of {} runs did not finish; {resume} submits them again",
            unfinished.len(),
            runs.len()
        );
        Err(ExitCode::from(1))
    }
}

/// `path` made absolute against the working directory (not resolved: it
/// may not exist yet).
pub fn absolute(path: &Path) -> Result<PathBuf, ExitCode> {
    std::path::absolute(path).map_err(|e| fail(&format!("{}: {e}", path.display()), false))
}

/// `dir` relative to `base` where it is inside it.
fn rel(base: &Path, dir: &Path) -> String {
    dir.strip_prefix(base).unwrap_or(dir).display().to_string()
}

/// The executor's common path: write the script and the table (a dry run
/// stops there: `Err(0)`), follow an earlier submission that is still in
/// the queue (a `--resume` while it runs must not submit its tasks twice),
/// submit the tasks that have not `finished` (by index in `tasks`), follow
/// them, and report each task that did not finish; the indices of those.
fn execute(
    dir: &Path,
    tasks: &[slurm::Task],
    options: &SlurmOptions,
    a: &SlurmArgs,
    resume: &str,
    finished: impl Fn(usize) -> bool,
) -> Result<Vec<u32>, ExitCode> {
    println!(
        "time:      {} per run: {}",
        slurm::time_limit(options),
        slurm::time_limit_reason(options)
    );
    let bad = |e: slurm::SlurmError| fail(&e, e.is_bad_input());
    let script = slurm::write(dir, tasks, options).map_err(bad)?;
    if a.dry_run {
        println!("script:    {}", script.display());
        println!("tasks:     {}", dir.join(slurm::TASKS).display());
        println!("submit:    (cd {} && sbatch {})", dir.display(), slurm::SBATCH);
        return Err(ExitCode::SUCCESS);
    }
    if let Some(earlier) = slurm::earlier_job(dir) {
        let left = slurm::queued(&earlier, dir).map_err(|e| lost_controller(&e, resume))?;
        if left > 0 {
            eprintln!(
                "job {} (submitted earlier) still has {left} task(s) queued or running: following it",
                earlier.job_id
            );
            follow(&earlier, dir, options, resume)?;
        }
    }
    let todo: Vec<u32> = (0..tasks.len())
        .filter(|&i| !finished(i))
        .map(|i| tasks[i].index)
        .collect();
    if !todo.is_empty() {
        let job = slurm::submit(dir, tasks, options, Some(&todo)).map_err(bad)?;
        slurm::record_job(dir, &job).map_err(bad)?;
        eprintln!(
            "submitted job {}: {} of {} runs ({} finished earlier); logs in {}/slurm/",
            job.job_id,
            todo.len(),
            tasks.len(),
            tasks.len() - todo.len(),
            dir.display()
        );
        follow(&job, dir, options, resume)?;
    }
    let states = slurm::collect(dir, tasks).map_err(bad)?;
    Ok(states
        .into_iter()
        .enumerate()
        // A run finished by the local executor may have no marker, and a
        // finished run of another scenario is not this one: what counts is
        // the campaign's own test.
        .filter(|&(i, _)| !finished(i))
        .map(|(i, (index, s))| {
            let why = match s {
                TaskState::Interrupted => {
                    "interrupted (time limit, preemption or scancel) after a checkpoint".to_string()
                }
                TaskState::Failed(code) if code == tessera_runner::ending::EXIT_DISK_FULL => {
                    "the disk filled (exit code 74); it keeps its last checkpoint".to_string()
                }
                TaskState::Failed(code) => format!("failed with exit code {code}"),
                TaskState::Missing => "killed, cancelled or never ran (no done marker)".to_string(),
                TaskState::Finished => "finished, but not the run this campaign plans".to_string(),
            };
            eprintln!("error: {}: {why}", slurm_dir(dir, &tasks[i]).display());
            index
        })
        .collect())
}

/// A task's run directory, absolute.
fn slurm_dir(dir: &Path, t: &slurm::Task) -> PathBuf {
    if t.dir.is_absolute() {
        t.dir.clone()
    } else {
        dir.join(&t.dir)
    }
}

/// Follow `job` until none of its tasks is queued or running, a line when
/// the count changes and about every 30 s.
fn follow(job: &slurm::Submitted, dir: &Path, options: &SlurmOptions, resume: &str) -> Result<(), ExitCode> {
    let clock = LineClock::new();
    let mut last = usize::MAX;
    slurm::follow(job, dir, options, |left| {
        if left != last || clock.due() {
            eprintln!(
                "{} job {}: {left} task(s) queued or running",
                clock.stamp(),
                job.job_id
            );
            last = left;
        }
        true
    })
    .map_err(|e| lost_controller(&e, resume))
}

/// `squeue` failed while the array was followed (the controller cannot be
/// reached): an error, exit 1; the runs go on and `resume` collects them.
fn lost_controller(e: &slurm::SlurmError, resume: &str) -> ExitCode {
    eprintln!(
        "error: {e}\nthe runs go on on the cluster and keep what they write; \
         {resume} follows them, collects them and runs what is missing"
    );
    ExitCode::from(1)
}
