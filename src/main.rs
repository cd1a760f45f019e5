//! The `tessera` command-line interface. The only place that prints.

use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tessera::scenario::{self, Overrides};

mod campaign_cmd;

/// Voronoi tissue simulations with mechanosensitive death and division (Reddy & Katira).
#[derive(Parser, Debug)]
#[command(name = "tessera", version, about, propagate_version = true)]
struct Cli {
    /// More log output (-v info, -vv debug, -vvv trace); RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario and write its run directory.
    Run(RunArgs),
    /// Continue a run that was interrupted (killed, crashed), from its last checkpoint.
    Resume {
        /// The run directory (`--out` of the interrupted `tessera run`).
        dir: PathBuf,
    },
    /// Check a scenario and report every problem.
    Validate {
        /// The scenario file (RON).
        scenario: PathBuf,
    },
    /// List every plugin with its parameters, and the cell-type fields.
    Plugins,
    /// Measure Monte Carlo throughput on one core (proposals/s at N = 10³…10⁵, full-rebuild baseline).
    Bench(tessera::bench::BenchArgs),
    /// Fit the five viscoelastic models of Table 2 to an energy trace (CSV) and write fit.json and fit.svg.
    Fit(tessera::fit_cmd::FitArgs),
    /// Compression rheology campaigns: Table 3 and the strain-rate sweep (Fig. 3 C–E).
    Rheology {
        #[command(subcommand)]
        command: campaign_cmd::RheologyCommand,
    },
    /// The paper's whole set with replicates on all cores, and a report beside the paper's tables and figures.
    Reproduce(campaign_cmd::ReproduceArgs),
}

#[derive(Args, Debug)]
struct RunArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// Output directory [default: runs/<scenario name>].
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Override stop.max_iterations.
    #[arg(long)]
    iterations: Option<u64>,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    force: bool,
}

/// Exit code for bad input (scenario, arguments, existing output directory).
const BAD_INPUT: u8 = 2;

/// Print `e` as an error and return the exit code: [`BAD_INPUT`] for bad
/// input, 1 for any other failure.
fn fail(e: &dyn std::fmt::Display, bad_input: bool) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(if bad_input { BAD_INPUT } else { 1 })
}

/// Print every problem of the input, one `error:` line each, and return
/// [`BAD_INPUT`].
fn fail_all(problems: &[String]) -> ExitCode {
    for p in problems {
        eprintln!("error: {p}");
    }
    ExitCode::from(BAD_INPUT)
}

fn init_tracing(verbose: u8) {
    use tracing_subscriber::EnvFilter;
    let default = match verbose {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(default));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(BAD_INPUT)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    init_tracing(cli.verbose);
    match cli.command {
        Command::Run(args) => cmd_run(args),
        Command::Resume { dir } => cmd_resume(&dir),
        Command::Validate { scenario } => cmd_validate(&scenario),
        Command::Bench(args) => cmd_bench(&args),
        Command::Fit(args) => cmd_fit(&args),
        Command::Rheology { command } => campaign_cmd::run(command),
        Command::Reproduce(args) => campaign_cmd::reproduce(&args),
        Command::Plugins => {
            print!(
                "{}",
                tessera::catalog::plugin_catalog(&tessera_plugins::builtin_registry())
            );
            ExitCode::SUCCESS
        }
    }
}

fn cmd_bench(args: &tessera::bench::BenchArgs) -> ExitCode {
    match &args.what {
        Some(tessera::bench::BenchCommand::Accuracy(a)) => return campaign_cmd::accuracy(a),
        Some(tessera::bench::BenchCommand::Quantities(a)) => return bench_quantities(a),
        None => {}
    }
    let problems = args.problems();
    if !problems.is_empty() {
        return fail_all(&problems);
    }
    eprintln!("benchmarking on one core; this takes a minute or two (--quick for a smoke test)");
    let rows = if args.fate_calls_only {
        Vec::new()
    } else {
        tessera::bench::run(args)
    };
    if !rows.is_empty() {
        print!("{}", tessera::bench::table(&rows));
    }
    match tessera::bench::fate_calls(args) {
        None => println!("\n(pass --plugin target/release/libclock_fate.so to time a dylib fate rule)"),
        Some(Ok(calls)) => print!("\n{}", tessera::bench::fate_table(&calls)),
        Some(Err(e)) => {
            return fail(&e, true);
        }
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&rows).unwrap_or_default();
        if let Err(e) = tessera::output::write_atomic(path, text.as_bytes()) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}

fn bench_quantities(a: &tessera::quantities_bench::QuantitiesArgs) -> ExitCode {
    use tessera::quantities_bench::{measure, table, QuantitiesBenchError};
    eprintln!(
        "timing the optional per-cell quantities on {}",
        a.scenario.display()
    );
    match measure(a, |done, total| eprint!("\r{done}/{total} runs")) {
        Ok((n, rows)) => {
            eprintln!();
            print!("{}", table(a, n, &rows));
            ExitCode::SUCCESS
        }
        Err(e) => {
            let bad = matches!(e, QuantitiesBenchError::Scenario(_) | QuantitiesBenchError::Empty);
            fail(&e, bad)
        }
    }
}

fn cmd_fit(args: &tessera::fit_cmd::FitArgs) -> ExitCode {
    use tessera::fit_cmd::{fit_csv, report, write_fit_dir};
    let out = args.out_dir();
    let result = tessera::output::check_out_dir(&out, args.force)
        .map_err(Into::into)
        .and_then(|()| fit_csv(&args.file, &args.x, &args.y, &args.settings()))
        .and_then(|fit| write_fit_dir(&out, args.force, &fit).map(|files| (fit, files)));
    match result {
        Ok((fit, files)) => {
            use std::io::Write as _;
            // A closed stdout (`| head`) is not an error of the fit: ignore write failures.
            let mut stdout = std::io::stdout().lock();
            let _ = write!(stdout, "{}", report(&fit));
            for f in files {
                let _ = writeln!(stdout, "wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e, e.is_bad_input()),
    }
}

fn cmd_validate(path: &Path) -> ExitCode {
    match scenario::load(path) {
        Ok(l) => {
            let r = &l.resolved;
            let energy: Vec<&str> = r.energy.iter().map(|e| e.name.as_str()).collect();
            let observers = if l.observer_names.is_empty() {
                "none".to_string()
            } else {
                l.observer_names.join(", ")
            };
            println!(
                "ok: {} — {} cells, {} cell type(s), boundary {}, energy [{}], fate {}, observers [{}], seed {}, max {} iterations",
                r.name,
                l.setup.cells.len(),
                l.setup.cell_types.len(),
                r.boundary.name,
                energy.join(", "),
                r.fate.name,
                observers,
                r.seed,
                l.run_config.max_iterations
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e, true),
    }
}

fn cmd_run(args: RunArgs) -> ExitCode {
    let overrides = Overrides {
        seed: args.seed,
        max_iterations: args.iterations,
    };
    let loaded = match scenario::load_with(&args.scenario, &overrides, &tessera_plugins::builtin_registry()) {
        Ok(l) => l,
        Err(e) => {
            return fail(&e, true);
        }
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("runs").join(&loaded.resolved.name));
    // Refuse early, before any work.
    if let Err(e) = tessera::output::check_out_dir(&out, args.force) {
        return fail(&e, e.is_bad_input());
    }

    let bar = run_progress_bar(loaded.run_config.max_iterations);
    let result = tessera::output::run(loaded, &out, args.force, |s| {
        bar.set_position(s.iteration);
        bar.set_message(format!("acc {} · E {:.2} ε", s.acceptances, s.energy));
        true
    });
    bar.finish_and_clear();
    report_run(result)
}

fn run_progress_bar(max_iterations: u64) -> indicatif::ProgressBar {
    campaign_cmd::progress_bar(
        max_iterations,
        "{spinner} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} it (eta {eta}) {msg}",
    )
}

fn cmd_resume(dir: &Path) -> ExitCode {
    // The bar's length is read from the resolved scenario when it exists; a
    // missing one is reported by `resume` itself.
    let max = std::fs::read_to_string(dir.join(tessera::output::files::RESOLVED))
        .ok()
        .and_then(|t| ron::from_str::<scenario::Scenario>(&t).ok())
        .map_or(0, |s| s.stop.max_iterations);
    let bar = run_progress_bar(max);
    let result = tessera::output::resume(dir, |s| {
        bar.set_position(s.iteration);
        bar.set_message(format!("acc {} · E {:.2} ε", s.acceptances, s.energy));
        true
    });
    bar.finish_and_clear();
    report_run(result)
}

fn report_run(result: Result<tessera::output::RunOutcome, tessera::output::RunError>) -> ExitCode {
    match result {
        Ok(o) => {
            let s = &o.summary;
            println!("stop reason:    {}", s.stop_reason);
            if s.stop_reason == "population_out_of_band" {
                eprintln!(
                    "warning: the population left the fate cycle's band (fate_cycle.population_min/max); \
                     the run stopped early with {} cells; everything up to this point is in {}",
                    s.n_cells,
                    o.out_dir.display()
                );
            }
            if let Some(f) = &s.failure {
                eprintln!(
                    "error: {f}\nthe run stopped after {} iterations; everything up to this point is in {}",
                    s.iterations,
                    o.out_dir.display()
                );
            }
            println!("iterations:     {}", s.iterations);
            println!(
                "acceptances:    {} ({:.1} %), {:.2} h",
                s.acceptances,
                100.0 * s.acceptances as f64 / (s.iterations.max(1)) as f64,
                s.hours
            );
            println!("final energy:   {} ε", s.final_energy);
            if let Some(d) = s.energy_relative_difference {
                println!("energy drift:   {d:.3e} (relative, vs. fresh tessellation)");
            }
            println!("wall time:      {:.2} s", o.wall_time.as_secs_f64());
            println!("proposals/s:    {:.0}", o.proposals_per_second());
            println!("output:         {}", o.out_dir.display());
            if s.failure.is_some() {
                // A plugin failed at run time: not the scenario's syntax, but not a success.
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => fail(&e, e.is_bad_input()),
    }
}
