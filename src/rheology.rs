//! `tessera rheology table|sweep` (`tessera_campaign::rheology`).

use crate::progress::{RunsProgress, RUNS};
use crate::sweep::Executor;
use crate::{fail, fail_all};
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tessera_campaign::rheology::{self, RunFit, RunSpec};
use tessera_fit::FitOptions;
use tessera_report::check_out_dir;

#[derive(Subcommand, Debug)]
pub enum RheologyCommand {
    /// Table 3: the ten compression scenarios (5 rules × 2 stiffnesses) × replicates,
    /// Maxwell fits, mean ± sd beside the paper's values.
    Table(TableArgs),
    /// Figure 3 C–E: μ, η and τ_r against the strain rate (0.1–40 nm/Iter) for the five rules.
    Sweep(SweepArgs),
}

#[derive(Args, Debug)]
pub struct Common {
    /// Directory holding the compression_*.ron scenarios.
    #[arg(long, default_value = "scenarios")]
    scenarios: PathBuf,
    /// Replicates (seeds 1, 2, …) per scenario.
    #[arg(long)]
    replicates: Option<u64>,
    /// Parallel runs [default: all cores].
    #[arg(long)]
    jobs: Option<usize>,
    /// Short runs, one replicate: a smoke test of the whole pipeline.
    #[arg(long)]
    quick: bool,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    force: bool,
    /// With --force: fit the finished runs already in the output directory
    /// again instead of re-running them (runs without summary.json are run).
    #[arg(long, requires = "force")]
    reuse: bool,
    /// Finish a campaign that was interrupted (SIGTERM, Ctrl-C) in --out: give it the flags
    /// it had; finished runs are fitted again, interrupted ones resume from their
    /// checkpoints (--force --reuse).
    #[arg(long, conflicts_with_all = ["force", "reuse"])]
    resume: bool,
    /// Where the runs go: this machine, or a Slurm job array (one run per
    /// task; the fits and the tables are then made here from the runs the
    /// cluster finished).
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    executor: Executor,
    #[command(flatten)]
    slurm: crate::sweep_slurm::SlurmArgs,
}

impl Common {
    fn force(&self) -> bool {
        self.force || self.resume
    }
    fn reuse(&self) -> bool {
        self.reuse || self.resume || self.executor == Executor::Slurm
    }

    /// The output directory: absolute on Slurm (the tasks run elsewhere).
    fn out(&self, out: &Path) -> Result<PathBuf, ExitCode> {
        match self.executor {
            Executor::Local => Ok(out.to_path_buf()),
            Executor::Slurm => crate::sweep_slurm::absolute(out),
        }
    }
}

#[derive(Args, Debug)]
pub struct TableArgs {
    #[command(flatten)]
    common: Common,
    /// Output directory.
    #[arg(long, short, default_value = "runs/table3")]
    out: PathBuf,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    common: Common,
    /// Strain rates (nm/Iter), comma-separated [default: 0.1,0.2,0.5,1,2,5,10,20,40].
    #[arg(long, value_delimiter = ',')]
    rates: Vec<f64>,
    /// Output directory.
    #[arg(long, short, default_value = "runs/sweep")]
    out: PathBuf,
}

/// Run a rheology campaign.
pub fn run(cmd: RheologyCommand) -> ExitCode {
    match cmd {
        RheologyCommand::Table(a) => table(a),
        RheologyCommand::Sweep(a) => sweep(a),
    }
}

/// Every problem with a campaign's flags, rates and scenarios, found before
/// anything runs or is created, so that they are reported together.
fn problems(c: &Common, rates: &[f64], specs: &[RunSpec]) -> Vec<String> {
    let mut p = Vec::new();
    if c.replicates == Some(0) {
        p.push("--replicates must be at least 1".to_string());
    }
    if c.jobs == Some(0) {
        p.push("--jobs must be at least 1".to_string());
    }
    p.extend(crate::sweep_slurm::check_for(
        c.executor == Executor::Slurm,
        &c.slurm,
    ));
    for r in rates.iter().filter(|r| !is_rate(**r)) {
        p.push(format!(
            "--rates: {r} is not a strain rate (expected a finite number > 0, nm/Iter)"
        ));
    }
    if c.scenarios.is_dir() {
        p.extend(rheology::check_specs(specs).iter().map(|e| e.to_string()));
    } else {
        p.push(format!(
            "--scenarios: {} is not a directory",
            c.scenarios.display()
        ));
    }
    p
}

/// Whether `r` is a usable strain rate (nm/Iter).
fn is_rate(r: f64) -> bool {
    r.is_finite() && r > 0.0
}

/// Checks everything ([`problems`]), then the output directory, creates it
/// and sizes the thread pool; on Slurm, runs every spec as a task of the job
/// `name` (`Err(0)` after a dry run, `Err(1)` when runs did not finish).
fn prepare(name: &str, c: &Common, rates: &[f64], specs: &[RunSpec], out: &Path) -> Result<(), ExitCode> {
    let problems = problems(c, rates, specs);
    if !problems.is_empty() {
        return Err(fail_all(&problems));
    }
    if let Err(e) = check_out_dir(out, c.force()) {
        return Err(fail(&e, e.is_bad_input()));
    }
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("error: cannot create {}: {e}", out.display());
        return Err(ExitCode::from(1));
    }
    if let Some(j) = c.jobs {
        // Only fails if a global pool exists already, which it does not here.
        let _ = rayon::ThreadPoolBuilder::new().num_threads(j).build_global();
    }
    if c.executor == Executor::Slurm {
        // Every run as a task; once all have finished, the local path
        // (with reuse) only fits them.
        let runs = rheology::planned_runs(specs)
            .map_err(|errors| fail_all(&errors.iter().map(|e| e.to_string()).collect::<Vec<_>>()))?;
        eprintln!("{} compression runs on Slurm into {}", runs.len(), out.display());
        crate::sweep_slurm::run_campaign(name, out, &runs, &c.slurm, &crate::signals::resume_command())?;
    }
    Ok(())
}

/// Run everything with a progress bar; report failed runs on stderr. `Err`
/// with the exit code when SIGTERM or SIGINT stopped the runs (they keep
/// their checkpoints; `--resume` finishes them).
fn execute(specs: &[RunSpec], reuse: bool) -> Result<Vec<RunFit>, ExitCode> {
    let progress = RunsProgress::new(RUNS);
    let interrupt = crate::signals::interrupt();
    let results = progress.around(|| {
        rheology::run_all(specs, reuse, &interrupt, &FitOptions::default(), |done, _| {
            progress.set(done, specs.len())
        })
    });
    if interrupt.is_requested() {
        let done = results.iter().filter(|r| r.is_ok()).count();
        eprintln!(
            "interrupted with {done} of {} runs finished; the others keep their checkpoints; \
             {} finishes them",
            specs.len(),
            crate::signals::resume_command()
        );
        return Err(ExitCode::from(crate::INTERRUPTED));
    }
    let mut fits = Vec::new();
    for r in results {
        match r {
            Ok(f) => fits.push(f),
            Err(e) => eprintln!("warning: {e}"),
        }
    }
    Ok(fits)
}

fn table(a: TableArgs) -> ExitCode {
    let replicates = a.common.replicates.unwrap_or(if a.common.quick { 1 } else { 3 });
    let acceptances = a.common.quick.then_some(5000);
    let out = match a.common.out(&a.out) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let specs = rheology::table3_specs(&a.common.scenarios, &out, replicates, acceptances);
    if let Err(code) = prepare("rheology-table", &a.common, &[], &specs, &out) {
        return code;
    }
    let started = std::time::Instant::now();
    eprintln!(
        "{} compression runs ({} replicate(s) × 10 scenarios) into {}",
        specs.len(),
        replicates,
        out.display()
    );
    let fits = match execute(&specs, a.common.reuse()) {
        Ok(f) => f,
        Err(code) => return code,
    };
    if fits.is_empty() {
        eprintln!("error: every run failed");
        return ExitCode::from(1);
    }
    let md = match rheology::write_table3(
        &out,
        &fits,
        &a.common.scenarios,
        replicates,
        a.common.quick,
        started.elapsed().as_secs_f64(),
    ) {
        Ok(md) => md,
        Err(e) => return fail(&e, false),
    };
    print!("{md}");
    println!("\nwritten: {}/table3.md, table3.json", out.display());
    if fits.len() < specs.len() {
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

fn sweep(a: SweepArgs) -> ExitCode {
    let rates = if !a.rates.is_empty() {
        a.rates.clone()
    } else if a.common.quick {
        vec![0.5, 2.0, 10.0, 40.0]
    } else {
        rheology::SWEEP_RATES.to_vec()
    };
    let replicates = a.common.replicates.unwrap_or(1);
    let scale = if a.common.quick { 0.1 } else { 1.0 };
    // Only valid rates make specs (a bad one is reported by `prepare`).
    let valid: Vec<f64> = rates.iter().copied().filter(|&r| is_rate(r)).collect();
    let out = match a.common.out(&a.out) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let specs = rheology::sweep_specs(&a.common.scenarios, &out, &valid, replicates, scale);
    if let Err(code) = prepare("rheology-sweep", &a.common, &rates, &specs, &out) {
        return code;
    }
    let started = std::time::Instant::now();
    eprintln!(
        "{} compression runs ({} rates × 5 rules) into {}",
        specs.len(),
        rates.len(),
        out.display()
    );
    let fits = match execute(&specs, a.common.reuse()) {
        Ok(f) => f,
        Err(code) => return code,
    };
    if fits.is_empty() {
        eprintln!("error: every run failed");
        return ExitCode::from(1);
    }
    let csv = match rheology::write_sweep(&out, &fits, &rates) {
        Ok(csv) => csv,
        Err(e) => return fail(&e, false),
    };
    print!("{csv}");
    println!(
        "\nwall time {:.0} s; written: {}/sweep.csv, sweep.json, sweep_mu.svg, sweep_eta.svg, sweep_tau.svg",
        started.elapsed().as_secs_f64(),
        out.display()
    );
    if fits.len() < specs.len() {
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
