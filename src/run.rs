//! `tessera run`, `tessera resume` and `tessera validate`
//! (`tessera_scenario`, `tessera_runner`).

use crate::fail;
use crate::progress::run_progress_bar;
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tessera_runner::{RunError, RunOutcome};
use tessera_scenario::{self as scenario, Overrides};

#[derive(Args, Debug)]
pub struct RunArgs {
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
    /// Write a frame every N acceptances (frames/frame_<acceptance>.vtu, tissue.pvd, cells.csv); overrides output.frames.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    frames: Option<u64>,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    force: bool,
}

/// Check a scenario and print what it holds.
pub fn validate(path: &Path) -> ExitCode {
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

/// Run a scenario into its run directory.
pub fn run(args: RunArgs) -> ExitCode {
    let overrides = Overrides {
        seed: args.seed,
        max_iterations: args.iterations,
        frames: args.frames,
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
    if let Err(e) = tessera_report::check_out_dir(&out, args.force) {
        return fail(&e, e.is_bad_input());
    }

    let bar = run_progress_bar(loaded.run_config.max_iterations);
    let result = tessera_runner::run(loaded, &out, args.force, |s| {
        bar.set_position(s.iteration);
        bar.set_message(format!("acc {} · E {:.2} ε", s.acceptances, s.energy));
        true
    });
    bar.finish_and_clear();
    report_run(result)
}

/// Continue an interrupted run.
pub fn resume(dir: &Path) -> ExitCode {
    // The bar's length is read from the resolved scenario when it exists; a
    // missing one is reported by `resume` itself.
    let max = std::fs::read_to_string(dir.join(tessera_report::files::RESOLVED))
        .ok()
        .and_then(|t| ron::from_str::<scenario::Scenario>(&t).ok())
        .map_or(0, |s| s.stop.max_iterations);
    let bar = run_progress_bar(max);
    let result = tessera_runner::resume(dir, |s| {
        bar.set_position(s.iteration);
        bar.set_message(format!("acc {} · E {:.2} ε", s.acceptances, s.energy));
        true
    });
    bar.finish_and_clear();
    report_run(result)
}

fn report_run(result: Result<RunOutcome, RunError>) -> ExitCode {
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
