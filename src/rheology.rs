//! The CLI side of the multi-run commands: `tessera rheology table|sweep`
//! ([`tessera::rheology`]) and `tessera bench accuracy` ([`tessera::accuracy`]),
//! and the progress bar every long command shares.

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tessera::output::{check_out_dir, write_atomic};
use tessera::rheology::{self, RunFit, RunSpec};
use tessera_fit::FitOptions;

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
/// and sizes the thread pool.
fn prepare(c: &Common, rates: &[f64], specs: &[RunSpec], out: &Path) -> Result<(), ExitCode> {
    let problems = problems(c, rates, specs);
    if !problems.is_empty() {
        return Err(crate::fail_all(&problems));
    }
    if let Err(e) = check_out_dir(out, c.force) {
        return Err(crate::fail(&e, e.is_bad_input()));
    }
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("error: cannot create {}: {e}", out.display());
        return Err(ExitCode::from(1));
    }
    if let Some(j) = c.jobs {
        // Only fails if a global pool exists already, which it does not here.
        let _ = rayon::ThreadPoolBuilder::new().num_threads(j).build_global();
    }
    Ok(())
}

/// A progress bar of `len` steps on stderr (hidden when stderr is not a
/// terminal), drawn with the indicatif `template`.
pub fn progress_bar(len: u64, template: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len),
        if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

const RUNS: &str = "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs (eta {eta})";

/// Run everything with a progress bar; report failed runs on stderr.
fn execute(specs: &[RunSpec], force: bool, reuse: bool) -> Vec<RunFit> {
    let bar = progress_bar(specs.len() as u64, RUNS);
    let results = rheology::run_all(specs, force, reuse, &FitOptions::default(), |done, _| {
        bar.set_position(done as u64)
    });
    bar.finish_and_clear();
    let mut fits = Vec::new();
    for r in results {
        match r {
            Ok(f) => fits.push(f),
            Err(e) => eprintln!("warning: {e}"),
        }
    }
    fits
}

fn write(out: &Path, name: &str, text: &str) -> Result<(), ExitCode> {
    write_atomic(&out.join(name), text.as_bytes()).map_err(|e| crate::fail(&e, false))
}

fn table(a: TableArgs) -> ExitCode {
    let replicates = a.common.replicates.unwrap_or(if a.common.quick { 1 } else { 3 });
    let acceptances = a.common.quick.then_some(5000);
    let specs = rheology::table3_specs(&a.common.scenarios, &a.out, replicates, acceptances);
    if let Err(code) = prepare(&a.common, &[], &specs, &a.out) {
        return code;
    }
    let started = std::time::Instant::now();
    eprintln!(
        "{} compression runs ({} replicate(s) × 10 scenarios) into {}",
        specs.len(),
        replicates,
        a.out.display()
    );
    let fits = execute(&specs, true, a.common.reuse);
    if fits.is_empty() {
        eprintln!("error: every run failed");
        return ExitCode::from(1);
    }
    let entries = rheology::table3(&fits, &a.common.scenarios);
    let md = format!(
        "# Table 3: ours beside the paper's\n\nε̇ = 2 nm/Iter; Maxwell (model 1) fits of the energy \
         trace; mean ± sd over {replicates} replicate(s){}. Wall time {:.0} s.\n{}",
        if a.common.quick {
            " (--quick: 5 000 Iter runs)"
        } else {
            ""
        },
        started.elapsed().as_secs_f64(),
        rheology::table3_markdown(&entries)
    );
    let json = serde_json::json!({ "entries": entries, "runs": fits });
    let json = serde_json::to_string_pretty(&json).unwrap_or_default();
    if write(&a.out, "table3.md", &md).is_err() || write(&a.out, "table3.json", &json).is_err() {
        return ExitCode::from(1);
    }
    print!("{md}");
    println!("\nwritten: {}/table3.md, table3.json", a.out.display());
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
    let specs = rheology::sweep_specs(&a.common.scenarios, &a.out, &valid, replicates, scale);
    if let Err(code) = prepare(&a.common, &rates, &specs, &a.out) {
        return code;
    }
    let started = std::time::Instant::now();
    eprintln!(
        "{} compression runs ({} rates × 5 rules) into {}",
        specs.len(),
        rates.len(),
        a.out.display()
    );
    let fits = execute(&specs, true, a.common.reuse);
    if fits.is_empty() {
        eprintln!("error: every run failed");
        return ExitCode::from(1);
    }
    let points = rheology::sweep_points(&fits, &rates);
    let mut csv = String::from("rule,rate_nm_per_iter,mu_pn_per_nm,mu_sd,eta_nn_iter_per_nm,eta_sd,tau_r_iter,tau_sd,maxwell_accepted,replicates\n");
    for p in &points {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            p.rule, p.rate, p.mu.0, p.mu.1, p.eta.0, p.eta.1, p.tau_r.0, p.tau_r.1, p.accepted, p.replicates
        ));
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({ "points": points, "runs": fits }))
        .unwrap_or_default();
    if write(&a.out, "sweep.csv", &csv).is_err() || write(&a.out, "sweep.json", &json).is_err() {
        return ExitCode::from(1);
    }
    for (file, svg) in rheology::sweep_charts(&points) {
        if write(&a.out, file, &svg).is_err() {
            return ExitCode::from(1);
        }
    }
    print!("{csv}");
    println!(
        "\nwall time {:.0} s; written: {}/sweep.csv, sweep.json, sweep_mu.svg, sweep_eta.svg, sweep_tau.svg",
        started.elapsed().as_secs_f64(),
        a.out.display()
    );
    if fits.len() < specs.len() {
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

/// `tessera bench accuracy` (here for its progress bar and writer helpers).
pub fn accuracy(a: &tessera::accuracy::AccuracyArgs) -> ExitCode {
    use tessera::accuracy;
    if let Err(e) = check_out_dir(&a.out, a.force) {
        return crate::fail(&e, e.is_bad_input());
    }
    eprintln!(
        "speed against accuracy on {}; several minutes (--quick: seconds)",
        a.scenario.display()
    );
    let bar = progress_bar(0, RUNS);
    let started = std::time::Instant::now();
    let report = accuracy::measure_all(a, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64)
    });
    bar.finish_and_clear();
    let report = match report {
        Ok(r) => r,
        Err(e) => {
            return crate::fail(&e, e.is_bad_input());
        }
    };
    // Only now: a bad scenario leaves no empty directory behind.
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        eprintln!("error: cannot create {}: {e}", a.out.display());
        return ExitCode::from(1);
    }
    let md = format!(
        "# Speed against accuracy\n\nTotal wall time {:.0} s{}.\n\n{}",
        started.elapsed().as_secs_f64(),
        if a.quick { " (--quick)" } else { "" },
        accuracy::table(&report)
    );
    let json = serde_json::to_string_pretty(&report).unwrap_or_default();
    if write(&a.out, "accuracy.md", &md).is_err() || write(&a.out, "accuracy.json", &json).is_err() {
        return ExitCode::from(1);
    }
    for (file, svg) in accuracy::charts(&report) {
        if write(&a.out, file, &svg).is_err() {
            return ExitCode::from(1);
        }
    }
    print!("{md}");
    println!(
        "\nwritten: {}/accuracy.md, accuracy.json, accuracy_*.svg",
        a.out.display()
    );
    ExitCode::SUCCESS
}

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
}

/// `tessera reproduce`: one progress bar over every run, the running stages as its message.
pub fn reproduce(a: &ReproduceArgs) -> ExitCode {
    use tessera::reproduce::{self, Config, Mode};
    let mode = if a.tiny {
        Mode::Tiny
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
    cfg.jobs = a.jobs;
    cfg.force = a.force;
    cfg.reuse = a.reuse;
    eprintln!("reproducing the paper ({mode:?}) into {}", out.display());
    let bar = progress_bar(
        0,
        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs (eta {eta}) {msg}",
    );
    // Without a terminal (a run in the background) the bar is hidden: log
    // one line per finished run instead.
    let log_lines = !std::io::stderr().is_terminal();
    let logged = std::sync::atomic::AtomicUsize::new(0);
    let started = std::time::Instant::now();
    let result = reproduce::reproduce(&cfg, |p| {
        bar.set_length(p.total as u64);
        bar.set_position(p.done as u64);
        bar.set_message(p.running());
        if log_lines && logged.fetch_max(p.done, std::sync::atomic::Ordering::Relaxed) < p.done {
            eprintln!(
                "[{:>6.0} s] {}/{} runs done; running: {}",
                started.elapsed().as_secs_f64(),
                p.done,
                p.total,
                p.running()
            );
        }
    });
    bar.finish_and_clear();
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
            if failed.len() == o.report.runs.len() {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(reproduce::ReproduceError::Config(problems)) => crate::fail_all(&problems),
        Err(e) => crate::fail(&e, e.is_bad_input()),
    }
}
