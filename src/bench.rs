//! `tessera bench` and its subcommands `accuracy` and `quantities`
//! (`tessera_campaign::bench`).

use crate::progress::{RunsProgress, RUNS};
use crate::{fail, fail_all};
use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use tessera_campaign::bench::accuracy::{self, AccuracyOptions, DEFAULT_SCENARIO};
use tessera_campaign::bench::quantities::{self, QuantitiesBenchError, QuantitiesOptions};
use tessera_campaign::bench::{self, BenchOptions, MEAN_STEP, MECHANICS, TEMPERATURE};
use tessera_report::{check_out_dir, write_atomic};

/// Options of `tessera bench`.
#[derive(Clone, Debug, Args)]
pub struct BenchArgs {
    /// Fewer proposals per measurement (a smoke test, not for quoting).
    #[arg(long)]
    pub quick: bool,
    /// Mechanics used for the benchmark tissue: stiffness (ε/µm²).
    #[arg(long, default_value_t = MECHANICS.stiffness)]
    pub stiffness: f64,
    /// Adhesion (ε/µm).
    #[arg(long, default_value_t = MECHANICS.adhesion)]
    pub adhesion: f64,
    /// Pressure (ε).
    #[arg(long, default_value_t = MECHANICS.pressure)]
    pub pressure: f64,
    /// Temperature kT (ε).
    #[arg(long, default_value_t = TEMPERATURE)]
    pub temperature: f64,
    /// Mean step of a move (µm); smaller steps change the Delaunay
    /// connectivity less often (see the "in place" column).
    #[arg(long, default_value_t = MEAN_STEP)]
    pub mean_step: f64,
    /// Also write the rows as JSON to this file (refused if it exists,
    /// unless `--force`).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Overwrite an existing `--json` file.
    #[arg(long)]
    pub force: bool,
    /// The `clock_fate` plugin library (e.g. target/release/libclock_fate.so):
    /// time its `clock` rule per call against the built-in `clock`.
    #[arg(long)]
    pub plugin: Option<PathBuf>,
    /// Only the fate-call case (needs `--plugin`); skip the Monte Carlo cases.
    #[arg(long, requires = "plugin")]
    pub fate_calls_only: bool,
    /// Other benchmarks.
    #[command(subcommand)]
    pub what: Option<BenchCommand>,
}

impl BenchArgs {
    fn options(&self) -> BenchOptions {
        BenchOptions {
            quick: self.quick,
            stiffness: self.stiffness,
            adhesion: self.adhesion,
            pressure: self.pressure,
            temperature: self.temperature,
            mean_step: self.mean_step,
            json: self.json.clone(),
            force: self.force,
            plugin: self.plugin.clone(),
        }
    }
}

/// `tessera bench <what>`.
#[derive(Clone, Debug, Subcommand)]
pub enum BenchCommand {
    /// Speed against accuracy: move scheme, step size, incremental vs full geometry (SVG charts + table).
    Accuracy(AccuracyArgs),
    /// Cost of the optional per-cell quantities (centroids, per-term energies): proposals/s with and without.
    Quantities(QuantitiesArgs),
}

/// Options of `tessera bench accuracy`.
#[derive(Clone, Debug, Args)]
pub struct AccuracyArgs {
    /// Small budgets and two replicates (a smoke test, not for quoting).
    #[arg(long)]
    pub quick: bool,
    /// Replicates (seeds) per method and budget [default: 4, --quick: 2].
    #[arg(long)]
    pub replicates: Option<u64>,
    /// Scenario whose tissue, mechanics, kT and boundary are measured.
    #[arg(long, default_value = DEFAULT_SCENARIO)]
    pub scenario: PathBuf,
    /// Output directory for accuracy.md, accuracy.json and the SVG charts.
    #[arg(long, short, default_value = "runs/accuracy")]
    pub out: PathBuf,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

impl AccuracyArgs {
    fn options(&self) -> AccuracyOptions {
        AccuracyOptions {
            quick: self.quick,
            replicates: self.replicates,
            scenario: self.scenario.clone(),
            out: self.out.clone(),
            force: self.force,
        }
    }
}

/// Options of `tessera bench quantities`.
#[derive(Clone, Debug, Args)]
pub struct QuantitiesArgs {
    /// Scenario whose tissue is stepped.
    #[arg(long, default_value = DEFAULT_SCENARIO)]
    pub scenario: PathBuf,
    /// Proposals per case and round.
    #[arg(long, default_value_t = 20_000)]
    pub proposals: u64,
    /// Rounds (each runs every case once; the median is reported).
    #[arg(long, default_value_t = 5)]
    pub rounds: usize,
}

impl QuantitiesArgs {
    fn options(&self) -> QuantitiesOptions {
        QuantitiesOptions {
            scenario: self.scenario.clone(),
            proposals: self.proposals,
            rounds: self.rounds,
        }
    }
}

/// `tessera bench`: the throughput table, or a subcommand.
pub fn run(args: &BenchArgs) -> ExitCode {
    match &args.what {
        Some(BenchCommand::Accuracy(a)) => return run_accuracy(&a.options()),
        Some(BenchCommand::Quantities(a)) => return run_quantities(&a.options()),
        None => {}
    }
    let options = args.options();
    let problems = options.problems();
    if !problems.is_empty() {
        return fail_all(&problems);
    }
    eprintln!("benchmarking on one core; this takes a few minutes (--quick for a smoke test)");
    let rows = if args.fate_calls_only {
        Vec::new()
    } else {
        bench::run(&options)
    };
    if !rows.is_empty() {
        print!("{}", bench::table(&rows));
    }
    match bench::fate_calls(&options) {
        None => println!("\n(pass --plugin target/release/libclock_fate.so to time a dylib fate rule)"),
        Some(Ok(calls)) => print!("\n{}", bench::fate_table(&calls)),
        Some(Err(e)) => {
            return fail(&e, true);
        }
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&rows).unwrap_or_default();
        if let Err(e) = write_atomic(path, text.as_bytes()) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}

fn run_quantities(a: &QuantitiesOptions) -> ExitCode {
    eprintln!(
        "timing the optional per-cell quantities on {}",
        a.scenario.display()
    );
    match quantities::measure(a, |done, total| eprint!("\r{done}/{total} runs")) {
        Ok((n, rows)) => {
            eprintln!();
            print!("{}", quantities::table(a, n, &rows));
            ExitCode::SUCCESS
        }
        Err(e) => {
            let bad = matches!(e, QuantitiesBenchError::Scenario(_) | QuantitiesBenchError::Empty);
            fail(&e, bad)
        }
    }
}

/// `tessera bench accuracy`.
fn run_accuracy(a: &AccuracyOptions) -> ExitCode {
    if let Err(e) = check_out_dir(&a.out, a.force) {
        return fail(&e, e.is_bad_input());
    }
    eprintln!(
        "speed against accuracy on {}; several minutes (--quick: seconds)",
        a.scenario.display()
    );
    let progress = RunsProgress::new(RUNS);
    let started = std::time::Instant::now();
    let report = progress.around(|| accuracy::measure_all(a, |done, total| progress.set(done, total)));
    let report = match report {
        Ok(r) => r,
        Err(e) => {
            return fail(&e, e.is_bad_input());
        }
    };
    // Only now: a bad scenario leaves no empty directory behind.
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        eprintln!("error: cannot create {}: {e}", a.out.display());
        return ExitCode::from(1);
    }
    let md = match accuracy::write_report(a, &report, started.elapsed().as_secs_f64()) {
        Ok(md) => md,
        Err(e) => return fail(&e, false),
    };
    print!("{md}");
    println!(
        "\nwritten: {}/accuracy.md, accuracy.json, accuracy_*.svg",
        a.out.display()
    );
    ExitCode::SUCCESS
}
