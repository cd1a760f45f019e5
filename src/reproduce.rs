//! `tessera reproduce` (`tessera_campaign::reproduce`): one progress bar
//! over every run, the running stages as its message.

use crate::progress::{RunsProgress, RUNS};
use crate::sweep::Executor;
use crate::{fail, fail_all};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use tessera_campaign::reproduce::{Plan, ReproduceError};
use tessera_report::lock::DirLock;

#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Directory holding the shipped scenarios.
    #[arg(long, default_value = "scenarios")]
    scenarios: PathBuf,
    /// Output directory [default: runs/reproduce, or runs/reproduce-quick with --quick].
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Shorter runs and one replicate: every stage in about a minute or two.
    #[arg(long)]
    quick: bool,
    /// A few hundred acceptances per run, two rules: a smoke test (seconds).
    #[arg(long, hide = true, conflicts_with = "quick")]
    tiny: bool,
    /// A calibration screen point: --quick's lengths, but homeostasis at
    /// full length, compressions of 3 × 10⁴ Iter and the fate cycle not
    /// shortened (book, "Calibration").
    #[arg(long, conflicts_with_all = ["quick", "tiny"])]
    screen: bool,
    /// Set PATH=VALUE in every scenario of the set that has it
    /// (`monte_carlo.temperature=30`, `reference_area=Fixed`,
    /// `fate.params.p=0.02`, `fate[perimeter].params.p0=mean_circle`); repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// Replicates (seeds 1, 2, …) per scenario [default: 3, with --quick 1]; the sweep's too if given [default 1].
    #[arg(long)]
    replicates: Option<u64>,
    /// Parallel runs [default: all cores].
    #[arg(long)]
    jobs: Option<usize>,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    force: bool,
    /// With --force: read finished run directories again instead of re-running them.
    #[arg(long, requires = "force")]
    reuse: bool,
    /// Finish a reproduction that was interrupted (SIGTERM, Ctrl-C) in --out: give it the
    /// flags it had; finished runs are read again, interrupted ones resume from their
    /// checkpoints (--force --reuse).
    #[arg(long, conflicts_with_all = ["force", "reuse"])]
    resume: bool,
    /// Where the runs go: this machine, or a Slurm job array (one run per
    /// task; the fits and the report are then made here from the runs the
    /// cluster finished).
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    executor: Executor,
    #[command(flatten)]
    slurm: crate::sweep_slurm::SlurmArgs,
}

/// `tessera reproduce`: one progress bar over every run, the running stages as its message.
pub fn run(a: &ReproduceArgs) -> ExitCode {
    use tessera_campaign::reproduce::{self, Config, Mode};
    let mode = if a.tiny {
        Mode::Tiny
    } else if a.screen {
        Mode::Screen
    } else if a.quick {
        Mode::Quick
    } else {
        Mode::Full
    };
    let out = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(if mode == Mode::Full {
            "runs/reproduce"
        } else {
            "runs/reproduce-quick"
        })
    });
    let mut cfg = Config::new(&a.scenarios, &out, mode);
    if let Some(r) = a.replicates {
        cfg.replicates = r;
        cfg.sweep_replicates = r;
    }
    let (edits, bad): (Vec<_>, Vec<_>) = a
        .set
        .iter()
        .map(|s| reproduce::Edit::parse(s))
        .partition(Result::is_ok);
    if !bad.is_empty() {
        let problems: Vec<String> = bad.into_iter().filter_map(Result::err).collect();
        return fail_all(&problems);
    }
    cfg.edits = edits.into_iter().filter_map(Result::ok).collect();
    cfg.jobs = a.jobs;
    cfg.force = a.force || a.resume;
    cfg.reuse = a.reuse || a.resume;
    cfg.interrupt = crate::signals::interrupt();
    // One reproduction per directory at a time: the lock is held until the
    // report is written (on Slurm, from before the array is submitted).
    let taken = if a.executor == Executor::Slurm {
        on_slurm(&mut cfg, &a.slurm)
    } else {
        take_local(&cfg, &a.slurm)
    };
    let (lock, plan) = match taken {
        Ok(taken) => taken,
        Err(code) => return code,
    };
    let out = cfg.out.clone();
    eprintln!("reproducing the paper ({mode:?}) into {}", out.display());
    let progress = RunsProgress::new(RUNS);
    let result = progress.around(|| {
        reproduce::reproduce_planned(&cfg, &plan, &lock, |p| {
            progress.set_message(p.running());
            progress.set(p.done, p.total);
        })
    });
    match result {
        Ok(o) => {
            let failed: Vec<_> = o.report.runs.iter().filter(|r| r.error.is_some()).collect();
            for r in &failed {
                eprintln!("warning: {}: {}", r.dir, r.error.as_deref().unwrap_or(""));
            }
            println!(
                "{} runs ({} failed) in {:.0} s; written: {}/{}",
                o.report.runs.len(),
                failed.len(),
                o.wall_time.as_secs_f64(),
                out.display(),
                o.files.join(", ")
            );
            if let Some(r) = o.relaxations.filter(|r| r.computed + r.shared > 0) {
                eprintln!(
                    "relaxation stages: {} computed, {} taken from another run's",
                    r.computed, r.shared
                );
            }
            if failed.len() == o.report.runs.len() {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(reproduce::ReproduceError::Config(problems)) => fail_all(&problems),
        Err(e @ reproduce::ReproduceError::Interrupted { .. }) => {
            eprintln!(
                "interrupted: {e}; {} finishes it",
                crate::signals::resume_command()
            );
            ExitCode::from(crate::INTERRUPTED)
        }
        Err(e) => fail(&e, e.is_bad_input()),
    }
}

/// Every problem of `cfg` first (nothing created), then the output
/// directory checked, created and locked for this process; the plan is the
/// one the run goes by.
fn take_local(
    cfg: &tessera_campaign::reproduce::Config,
    slurm: &crate::sweep_slurm::SlurmArgs,
) -> Result<(DirLock, Plan), ExitCode> {
    let mut problems = crate::sweep_slurm::local_problems(slurm);
    let plan = match Plan::new(cfg) {
        Ok(plan) => Some(plan),
        Err(ReproduceError::Config(p)) => {
            problems.extend(p);
            None
        }
        Err(e) => return Err(fail(&e, e.is_bad_input())),
    };
    let Some(plan) = plan.filter(|_| problems.is_empty()) else {
        return Err(fail_all(&problems));
    };
    if let Err(e) = tessera_report::check_out_dir(&cfg.out, cfg.force) {
        return Err(fail(&e, e.is_bad_input()));
    }
    Ok((lock_out(&cfg.out)?, plan))
}

/// Create `out` and take its lock ([`DirLock`]): a second reproduction
/// into the same directory is refused (exit 2) while this one runs.
fn lock_out(out: &std::path::Path) -> Result<DirLock, ExitCode> {
    tessera_report::out_dir::create_dir(out)
        .and_then(|()| DirLock::acquire(out))
        .map_err(|e| fail(&e, e.is_bad_input()))
}

/// `--executor slurm`: every problem first (nothing created), then the runs
/// as a job array ([`crate::sweep_slurm::run_campaign`]); when they have all
/// finished, `cfg` reuses them (its report is made here, running nothing).
fn on_slurm(
    cfg: &mut tessera_campaign::reproduce::Config,
    a: &crate::sweep_slurm::SlurmArgs,
) -> Result<(DirLock, Plan), ExitCode> {
    let problems = crate::sweep_slurm::check(a);
    if !problems.is_empty() {
        return Err(fail_all(&problems));
    }
    // The tasks run elsewhere: the run directories are named absolutely.
    cfg.out = crate::sweep_slurm::absolute(&cfg.out)?;
    let planned = Plan::new(cfg).and_then(|plan| plan.runs(cfg).map(|runs| (plan, runs)));
    let (plan, runs) = match planned {
        Ok(p) => p,
        Err(ReproduceError::Config(problems)) => return Err(fail_all(&problems)),
        Err(e) => return Err(fail(&e, e.is_bad_input())),
    };
    if let Err(e) = tessera_report::check_out_dir(&cfg.out, cfg.force) {
        return Err(fail(&e, e.is_bad_input()));
    }
    let lock = lock_out(&cfg.out)?;
    eprintln!(
        "reproducing the paper ({:?}) on Slurm: {} runs into {}",
        cfg.mode,
        runs.len(),
        cfg.out.display()
    );
    crate::sweep_slurm::run_campaign("reproduce", &cfg.out, &runs, a, &crate::signals::resume_command())?;
    cfg.force = true;
    cfg.reuse = true;
    Ok((lock, plan))
}
