//! `tessera sweep` (`tessera_campaign::sweep`): plan a sweep file, run what
//! is missing on the local executor, write the results.

use crate::fail;
use crate::progress::{RunsProgress, RUNS};
use clap::{Args, ValueEnum};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use tessera_campaign::sweep::{self, LocalOptions, Plan, RunStatus};

/// Where the runs go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Executor {
    /// On this machine, `--jobs` runs at a time.
    Local,
    /// As a Slurm job array, one run per task (`sbatch`, `squeue`).
    Slurm,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// The sweep file (RON); not with --resume.
    #[arg(required_unless_present = "resume", conflicts_with = "resume")]
    sweep: Option<PathBuf>,
    /// Sweep directory [default: runs/<sweep name>].
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Finish the sweep in this directory: run what is missing (failed,
    /// cancelled, never ran) and nothing else, then write its results.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    resume: Option<PathBuf>,
    /// With --resume: write the results of what is finished (results.csv,
    /// influence, claims, charts) and run nothing; unfinished runs are
    /// `not_run` or `incomplete` rows.
    #[arg(long)]
    collect: bool,
    /// Runs at a time [default: the number of cores].
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Where the runs go.
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    executor: Executor,
    /// Write into a directory that holds an earlier sweep (the runs both
    /// sweeps have are reused, the results are replaced) or other files.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    slurm: crate::sweep_slurm::SlurmArgs,
}

/// Plan (or read the plan of) a sweep, run it, write its results.
pub fn run(args: &SweepArgs) -> ExitCode {
    let (plan, dir, _lock) = match prepare(args) {
        Ok(p) => p,
        Err(code) => return code,
    };
    if args.collect {
        let unfinished = sweep::results::collect(&plan, &dir).unfinished();
        if let Err(code) = results(&plan, &dir) {
            return code;
        }
        println!(
            "collected: {} of {} runs finished; nothing ran",
            plan.tasks.len() - unfinished,
            plan.tasks.len()
        );
        return ExitCode::SUCCESS;
    }
    if args.executor == Executor::Slurm {
        return run_slurm(&plan, &dir, &args.slurm);
    }
    let jobs = args.jobs.unwrap_or_else(rayon::current_num_threads).max(1);
    let total = plan.tasks.len();
    eprintln!(
        "sweep {}: {} points × {} seeds = {total} runs, {jobs} at a time, in {}",
        plan.name,
        plan.points.len(),
        total / plan.points.len().max(1),
        dir.display()
    );
    let progress = RunsProgress::new(RUNS);
    progress.update(0, total);
    let lines = !std::io::stderr().is_terminal();
    let done = AtomicUsize::new(0);
    let options = LocalOptions {
        jobs,
        interrupt: crate::signals::interrupt(),
    };
    // A line per finished run, and one about every 30 s between them.
    let outcomes = progress.around(|| {
        sweep::run_local(&plan, &dir, &options, |task, o| {
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress.update(n, total);
            if lines {
                let what = match &o.status {
                    RunStatus::Reused => "reused (finished earlier)".to_string(),
                    RunStatus::Ran => format!("ran in {:.1} s", o.seconds),
                    RunStatus::Resumed => format!("resumed and finished in {:.1} s", o.seconds),
                    RunStatus::Interrupted => "interrupted (checkpoint written)".to_string(),
                    RunStatus::Failed(e) => format!("FAILED after {:.1} s: {e}", o.seconds),
                };
                eprintln!("[{n}/{total}] {}: {what}", task.run_dir.display());
            }
        })
    });
    let outcomes = match outcomes {
        Ok(o) => o,
        Err(e) => return fail(&e, e.is_bad_input()),
    };
    let count = |f: fn(&RunStatus) -> bool| outcomes.iter().filter(|o| f(&o.status)).count();
    let failed: Vec<_> = outcomes
        .iter()
        .filter_map(|o| match &o.status {
            RunStatus::Failed(e) => Some((o.index, e)),
            _ => None,
        })
        .collect();
    let interrupted = count(|s| *s == RunStatus::Interrupted);
    println!(
        "runs:      {total} ({} ran, {} resumed, {} reused, {} failed{})",
        count(|s| *s == RunStatus::Ran),
        count(|s| *s == RunStatus::Resumed),
        count(|s| *s == RunStatus::Reused),
        failed.len(),
        if interrupted > 0 {
            format!(", {interrupted} interrupted")
        } else {
            String::new()
        }
    );
    if let Err(code) = results(&plan, &dir) {
        return code;
    }
    for (i, e) in &failed {
        eprintln!("error: {}: {e}", plan.tasks[*i].run_dir.display());
    }
    if interrupted > 0 {
        eprintln!(
            "interrupted: {interrupted} runs stopped (with checkpoints) or did not start; \
             `tessera sweep --resume {}` finishes them",
            dir.display()
        );
        return ExitCode::from(crate::INTERRUPTED);
    }
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "{} runs failed; `tessera sweep --resume {}` runs them again",
            failed.len(),
            dir.display()
        );
        ExitCode::from(1)
    }
}

/// Write `results.csv`, `results.json` and the charts, and say where.
fn results(plan: &Plan, dir: &Path) -> Result<(), ExitCode> {
    match sweep::write_results(plan, dir) {
        Ok((_, charts)) => {
            println!("results:   {}", dir.join(sweep::results::RESULTS_CSV).display());
            for c in charts {
                println!("chart:     {}", c.display());
            }
            Ok(())
        }
        Err(e) => Err(fail(&e, e.is_bad_input())),
    }
}

/// `--executor slurm`: submit, follow, collect, write the results.
fn run_slurm(plan: &Plan, dir: &Path, a: &crate::sweep_slurm::SlurmArgs) -> ExitCode {
    let unfinished = match crate::sweep_slurm::run(plan, dir, a) {
        Ok(u) => u,
        Err(code) => return code,
    };
    if let Err(code) = results(plan, dir) {
        return code;
    }
    if unfinished.is_empty() {
        println!("runs:      {} (all finished)", plan.tasks.len());
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "{} of {} runs did not finish; `tessera sweep --resume {} --executor slurm` submits them again",
            unfinished.len(),
            plan.tasks.len(),
            dir.display()
        );
        ExitCode::from(1)
    }
}

/// The plan, the sweep directory and its lock (held until the sweep ends).
fn prepare(args: &SweepArgs) -> Result<(Plan, PathBuf, tessera_report::lock::DirLock), ExitCode> {
    let mut problems = Vec::new();
    if args.jobs == Some(0) {
        problems.push("--jobs must be ≥ 1".to_string());
    }
    if args.collect && args.resume.is_none() {
        problems.push("--collect needs --resume DIR: the sweep directory whose results to write".to_string());
    }
    problems.extend(crate::sweep_slurm::check_for(
        args.executor == Executor::Slurm,
        &args.slurm,
    ));
    if !problems.is_empty() {
        // Before anything is planned or written: no directory is created.
        return Err(crate::fail_all(&problems));
    }
    let bad = |e: sweep::SweepError| fail(&e, e.is_bad_input());
    if let Some(dir) = &args.resume {
        // Not created: a missing directory is not a sweep to resume.
        let plan = sweep::read_plan(dir).map_err(bad)?;
        let lock = sweep::lock(dir).map_err(bad)?;
        return Ok((plan, dir.clone(), lock));
    }
    let path = args.sweep.as_deref().unwrap_or(Path::new(""));
    let plan = sweep::plan(path, &tessera_plugins::builtin_registry()).map_err(bad)?;
    if args.executor == Executor::Slurm && !args.slurm.time_given() {
        // Before the directory is created: the same command with --time
        // must then work without --force.
        sweep::estimable(&plan).map_err(bad)?;
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("runs").join(&plan.name));
    // Refused before the directory is created or locked (an earlier sweep
    // in it without --force), then checked again under the lock.
    sweep::check_dir(&dir, args.force).map_err(bad)?;
    let lock = sweep::lock(&dir).map_err(bad)?;
    sweep::write_plan(&plan, &dir, args.force).map_err(bad)?;
    Ok((plan, dir, lock))
}
