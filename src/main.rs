//! The `tessera` command-line interface: the clap definitions and one
//! function per command that calls a library crate and prints. The only code
//! of Tessera that talks to the terminal.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod bench;
mod fit;
mod movie;
mod plugins;
mod progress;
mod reproduce;
mod rheology;
mod run;
mod signals;
mod sweep;
mod sweep_slurm;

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
    Run(run::RunArgs),
    /// Continue a run that was interrupted (killed, crashed), from its last checkpoint.
    Resume {
        /// The run directory (`--out` of the interrupted `tessera run`).
        dir: PathBuf,
        /// Continue even though a plugin library changed since the run started
        /// (e.g. fixed after it stopped the run with `plugin_failed`); summary.json records it.
        #[arg(long)]
        accept_changed_plugin: bool,
    },
    /// Check a scenario and report every problem.
    Validate {
        /// The scenario file (RON).
        scenario: PathBuf,
    },
    /// List every plugin with its parameters, and the cell-type fields (or what a plugin library offers).
    Plugins(plugins::PluginsArgs),
    /// Write a ready plugin crate (a rule skeleton, a test, a scenario that loads it).
    NewPlugin(plugins::NewPluginArgs),
    /// Measure Monte Carlo throughput on one core (proposals/s, spade at N = 10³…10⁵ and kinetic to 10⁶, full-rebuild baseline).
    Bench(bench::BenchArgs),
    /// Fit the five viscoelastic models of Table 2 to an energy trace (CSV) and write fit.json and fit.svg.
    Fit(fit::FitArgs),
    /// Compression rheology campaigns: Table 3 and the strain-rate sweep (Fig. 3 C–E).
    Rheology {
        #[command(subcommand)]
        command: rheology::RheologyCommand,
    },
    /// Render the frames of a run (`run --frames N`) as an animated GIF, and an MP4 when ffmpeg is on PATH.
    Movie(movie::MovieArgs),
    /// The paper's whole set with replicates on all cores, and a report beside the paper's tables and figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Run a sweep file: a base scenario's parameters over a grid or a sample, with replicates; results.csv and charts.
    Sweep(sweep::SweepArgs),
}

/// Exit code for bad input (scenario, arguments, existing output directory).
const BAD_INPUT: u8 = tessera_runner::ending::EXIT_BAD_INPUT;

/// Exit code of a run or campaign stopped by SIGTERM or SIGINT after writing
/// its checkpoints (EX_TEMPFAIL: `tessera resume` / `--resume` continues it).
const INTERRUPTED: u8 = tessera_runner::ending::EXIT_INTERRUPTED;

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
    use std::io::IsTerminal as _;
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}

/// Inside a Slurm allocation, the thread pools (rayon's `--jobs` default)
/// use the CPUs Slurm gave the task (`SLURM_CPUS_PER_TASK`), not every core
/// of the node; `RAYON_NUM_THREADS`, when set, wins.
fn honour_slurm_cpus() {
    if std::env::var_os("RAYON_NUM_THREADS").is_some() {
        return;
    }
    if let Some(n) = std::env::var("SLURM_CPUS_PER_TASK")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
    {
        // Before any thread exists: rayon reads it when its pool starts.
        std::env::set_var("RAYON_NUM_THREADS", n.to_string());
    }
}

fn main() -> ExitCode {
    tessera_runner::ending::closed_stdout_ends_process();
    honour_slurm_cpus();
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
        Command::Run(args) => run::run(args),
        Command::Resume {
            dir,
            accept_changed_plugin,
        } => run::resume(&dir, accept_changed_plugin),
        Command::Validate { scenario } => run::validate(&scenario),
        Command::Bench(args) => bench::run(&args),
        Command::Fit(args) => fit::run(&args),
        Command::Rheology { command } => rheology::run(command),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Plugins(args) => plugins::list(&args),
        Command::NewPlugin(args) => plugins::new_plugin(&args),
        Command::Movie(args) => movie::run(&args),
    }
}
