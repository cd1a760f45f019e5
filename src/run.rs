//! `tessera run`, `tessera resume` and `tessera validate`
//! (`tessera_scenario`, `tessera_runner`).

use crate::fail;
use crate::progress::{Relaxing, RunProgress};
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
    /// Colour the pictures' cells by this per-cell quantity (`sides`, `neighbours`, `age`, …, or one an
    /// observer reports) instead of the shape index; overrides output.colour.
    #[arg(long, value_name = "QUANTITY")]
    colour: Option<String>,
    /// Set PATH=VALUE in the scenario before it runs, with the paths of `tessera reproduce --set`
    /// (`monte_carlo.temperature=30`, `cell_types.*.adhesion=20`, `fate.params.p=0.02`,
    /// `reference_area=Fixed`); repeatable. Edits scoped to other scenarios (`fate[<rule>].…` of another rule,
    /// a `fate.params.<name>` this rule lacks, `cell_types.phantom.…` without phantoms) are skipped with a note,
    /// so one candidate set fits every scenario. The run's scenario.resolved.ron holds the edited values.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

/// Check a scenario and print what it holds: everything `run` checks
/// before its first iteration, the engine built from the scenario included.
pub fn validate(path: &Path) -> ExitCode {
    let l = match scenario::load(path) {
        Ok(l) => l,
        Err(e) => return fail(&e, true),
    };
    let r = &l.resolved;
    let energy: Vec<&str> = r.energy.iter().map(|e| e.name.as_str()).collect();
    let observers = if l.observer_names.is_empty() {
        "none".to_string()
    } else {
        l.observer_names.join(", ")
    };
    let line = format!(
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
    match tessera_runner::check(l) {
        Ok(()) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => fail(&engine_problem(path, &e), true),
    }
}

/// `file:line:col: field: message` for an error of [`tessera_runner::check`].
pub fn engine_problem(path: &Path, e: &RunError) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let p = tessera_runner::check_problem(e, &text);
    match (p.position, p.field.is_empty()) {
        (_, true) => format!("{}: {e}", path.display()),
        (Some(_), false) => format!("{}:{p}", path.display()),
        (None, false) => format!("{}: {p}", path.display()),
    }
}

/// Run a scenario into its run directory.
pub fn run(args: RunArgs) -> ExitCode {
    let overrides = Overrides {
        seed: args.seed,
        max_iterations: args.iterations,
        frames: args.frames,
    };
    let mut loaded = match load_edited(&args.scenario, &overrides, &args.set) {
        Ok(l) => l,
        Err(code) => return code,
    };
    if args.colour.is_some() {
        loaded.resolved.output.colour = args.colour.clone();
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("runs").join(&loaded.resolved.name));
    // Refuse early, before any work.
    if let Err(e) = tessera_report::check_out_dir(&out, args.force) {
        return fail(&e, e.is_bad_input());
    }

    let mut progress = RunProgress::new(
        loaded.run_config.max_iterations,
        loaded.run_config.max_acceptances,
        Relaxing::of(&loaded.resolved.relaxation),
    );
    let interrupt = crate::signals::interrupt();
    let result = catch_panic(|| {
        let options = tessera_runner::RunOptions {
            force: args.force,
            interrupt,
            relaxations: None,
        };
        tessera_runner::run_with(loaded, &out, &options, |s| {
            progress.sample(s);
            true
        })
    });
    progress.finish();
    report_run(result, &out)
}

/// The scenario at `path` with `overrides` and the `--set` edits applied,
/// or the exit code after every problem is printed. Without edits it is
/// [`scenario::load_with`]: the same bytes as before `--set` existed.
fn load_edited(path: &Path, overrides: &Overrides, set: &[String]) -> Result<scenario::Loaded, ExitCode> {
    use tessera_campaign::edits::{self, Edit};
    let registry = tessera_plugins::builtin_registry();
    if set.is_empty() {
        return scenario::load_with(path, overrides, &registry).map_err(|e| fail(&e, true));
    }
    let (edits, bad): (Vec<_>, Vec<_>) = set.iter().map(|s| Edit::parse(s)).partition(Result::is_ok);
    let mut problems: Vec<String> = bad.into_iter().filter_map(Result::err).collect();
    let edits: Vec<Edit> = edits.into_iter().filter_map(Result::ok).collect();
    let text = scenario::read_text(path).map_err(|e| fail(&e, true))?;
    let parsed = scenario::parse_str(&text, path).map_err(|e| fail(&e, true))?;
    let checked = edits::check_one(&parsed, &edits, &registry);
    problems.extend(
        checked
            .problems
            .iter()
            .map(|p| format!("{}: {p}", path.display())),
    );
    if !problems.is_empty() {
        return Err(crate::fail_all(&problems));
    }
    for note in &checked.skipped {
        eprintln!("note: {note}");
    }
    let base = path.parent().unwrap_or(Path::new("."));
    scenario::load_str_edited(&text, path, base, &registry, |s| {
        s.apply(overrides);
        // Checked above: every edit applies.
        let _ = edits::apply(s, &edits, &registry);
    })
    .map_err(|e| fail(&e, true))
}

/// Continue an interrupted run.
pub fn resume(dir: &Path, accept_changed_plugin: bool) -> ExitCode {
    // The bar's length is read from the resolved scenario when it exists; a
    // missing one is reported by `resume` itself.
    let resolved = std::fs::read_to_string(dir.join(tessera_report::files::RESOLVED))
        .ok()
        .and_then(|t| scenario::parse_str(&t, dir).ok());
    let stop = resolved.as_ref().map(|s| s.stop);
    // The relaxation stage is still to run (or to finish) until its state is written.
    let relaxing = resolved
        .as_ref()
        .and_then(|s| Relaxing::of(&s.relaxation))
        .filter(|_| !dir.join(tessera_report::files::RELAXATION_STATE).is_file());
    let mut progress = RunProgress::new(
        stop.map_or(0, |s| s.max_iterations),
        stop.and_then(|s| s.max_acceptances),
        relaxing,
    );
    let interrupt = crate::signals::interrupt();
    let options = tessera_runner::ResumeOptions {
        accept_changed_plugin,
        interrupt,
        relaxations: None,
    };
    let result = catch_panic(|| {
        tessera_runner::resume_with(dir, &options, |s| {
            progress.sample(s);
            true
        })
    });
    progress.finish();
    report_run(result, dir)
}

/// `f`'s result, or `None` if it panicked (the panic message is printed by
/// the default hook), so that the done marker still says how the run ended.
fn catch_panic<T>(f: impl FnOnce() -> T) -> Option<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).ok()
}

/// Print how the run ended, write its done marker into `dir`
/// ([`tessera_report::done`]) and return its exit code
/// ([`tessera_runner::ending`]). No marker is written when the directory was
/// never the run's: it was refused (not empty, in use) or is not a run
/// directory, or the run did not get as far as creating it.
fn report_run(result: Option<Result<RunOutcome, RunError>>, dir: &Path) -> ExitCode {
    let ending = tessera_runner::ending::ending(result.as_ref());
    if let Some(result) = result {
        print_outcome(result, dir);
    }
    if let Err(e) = tessera_runner::ending::mark(dir, ending) {
        eprintln!("warning: cannot write the done marker: {e}");
    }
    ExitCode::from(ending.exit_code)
}

/// Print how the run in `dir` ended.
fn print_outcome(result: Result<RunOutcome, RunError>, dir: &Path) {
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
        }
        Err(e @ RunError::Interrupted { .. }) => eprintln!("interrupted: {e}"),
        Err(e) if e.is_disk_full() => {
            let resumable = tessera_runner::is_resumable(dir);
            eprintln!(
                "error: the disk is full: {e}\n{}",
                if resumable {
                    format!(
                        "the run stopped; {} keeps its last checkpoint and nothing in it passes for \
                         finished: free some space, then `tessera resume {}` continues it",
                        dir.display(),
                        dir.display()
                    )
                } else {
                    "the run stopped before it could start its directory: free some space and run it again"
                        .to_string()
                }
            );
        }
        Err(e) => eprintln!("error: {e}"),
    }
}
