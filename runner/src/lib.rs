//! # tessera-runner
//!
//! Runs one loaded scenario into a run directory ([`run`]) and continues an
//! interrupted one from its last checkpoint ([`resume`]): builds the engine
//! from the [`Loaded`] scenario, drives `tessera_core::run::run_from` with a
//! sink that appends the time series in whole rows and writes checkpoints,
//! and writes every end-of-run file (the layout is `tessera_report::files`).
//! [`run_with`] and [`resume_with`] take one options struct each
//! ([`RunOptions`], [`ResumeOptions`]: `--force`, an [`Interrupt`], a
//! campaign's [`RelaxationStore`], a changed plugin accepted), with
//! `Default` the common case that [`run`] and [`resume`] are.
//!
//! **May depend on:** `tessera-core`, `tessera-plugins` (the registry a
//! resumed run re-resolves against), `tessera-scenario` (its input) and
//! `tessera-report` (the files it writes). Campaigns that make many runs are
//! built on it (`tessera-campaign`), not inside it.
//!
//! **Promises:** a run never writes into a non-empty directory unless asked,
//! and never into one that another run is writing (a [`DirLock`]);
//! every file but `timeseries.csv` is written atomically, and that one is
//! appended in whole rows; a checkpoint records the time series' length and
//! `resume` cuts it back to that; the same scenario and seed give
//! byte-identical files, and a killed and resumed run gives the same files as
//! an uninterrupted one. An [`Interrupt`] (SIGTERM, in the CLI) stops a run
//! between two iterations with a checkpoint ([`RunError::Interrupted`]); its
//! resumed files are byte-identical too. Nothing time-dependent goes into
//! the files. How a run ended is one [`ending::Ending`]: the exit code the
//! CLI returns and the done marker the run directory keeps, the same
//! whoever ran it; a disk that fills is an error of its own
//! ([`RunError::is_disk_full`]) that leaves the directory resumable. It never prints (errors are [`RunError`], logs go through
//! `tracing`).
//!
//! **Architecture invariant:** a finished run directory holds the run of a
//! scenario only if its resolved scenario is the scenario's and its start
//! state's bytes are those the run started from ([`provenance`]: a run from
//! a state file records their length and FNV-1a digest, the digest the
//! [`RelaxationStore`] keys by, in `start_state.json`; a directory without
//! the record counts while the state file is not modified after its
//! `scenario.resolved.ron`). Campaigns reuse a run directory by this rule
//! alone ([`provenance::holds_run_of`]), and [`resume`] refuses a run whose
//! start state changed since it started (`tests/suite/reuse.rs`).
//!
//! ```no_run
//! use std::path::Path;
//! let loaded = tessera_scenario::load(Path::new("scenarios/initial_optimization.ron"))?;
//! let outcome = tessera_runner::run(loaded, Path::new("runs/x"), false, |_sample| true)?;
//! println!("{}", outcome.summary.stop_reason);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod ending;
mod execute;
mod frames;
mod plugins;
pub mod provenance;
mod relaxation;
mod relaxation_store;
mod sink;
mod table;

use execute::{execute, prepare};
pub use relaxation_store::{relaxation_key, RelaxationKey, RelaxationStore};
use serde::{Deserialize, Serialize};
use sink::CheckpointExtra;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tessera_core::checkpoint::{fnv1a, Checkpoint};
use tessera_core::engine::EngineError;
use tessera_core::run::{restore_checkpoint, RunReport, Sample};
use tessera_report::files;
use tessera_report::lock::DirLock;
use tessera_report::out_dir::{
    check_out_dir, io_err, remove_if_present, remove_stale_temporaries, write_atomic,
};
use tessera_report::{OutputError, Summary};
use tessera_scenario::Loaded;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The output directory is refused, or file IO failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The engine refused the initial configuration (bad input).
    #[error("cannot start the simulation: {0}")]
    Engine(#[from] EngineError),
    /// The run directory cannot be resumed.
    #[error("cannot resume: {0}")]
    Resume(String),
    /// The run was stopped by an [`Interrupt`] before it finished; its
    /// directory continues with `tessera resume`.
    #[error(
        "the run was interrupted after {iterations} iterations{}; continue it with `tessera resume {}`",
        if *.checkpoint { " (checkpoint written)" } else { " (no checkpoint: it starts again)" },
        .dir.display()
    )]
    Interrupted {
        /// The run directory.
        dir: PathBuf,
        /// Iterations made (from the run's start).
        iterations: u64,
        /// Whether a checkpoint was written (it was unless the run's plugins cannot save their state).
        checkpoint: bool,
    },
    /// `output.colour` names no per-cell quantity of the run.
    #[error("{0}")]
    Colour(String),
    /// The relaxation stage (`relaxation: Acceptances(n)`) cannot be built or failed.
    #[error("relaxation: {0}")]
    Relaxation(String),
}

impl RunError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            RunError::Output(e) => e.is_bad_input(),
            RunError::Engine(_) | RunError::Resume(_) | RunError::Colour(_) | RunError::Relaxation(_) => true,
            RunError::Interrupted { .. } => false,
        }
    }

    /// Whether the run stopped because the disk (or the quota) filled while
    /// it wrote its directory; the directory keeps its last checkpoint, and
    /// `tessera resume` continues it once there is space.
    pub fn is_disk_full(&self) -> bool {
        match self {
            RunError::Output(OutputError::Io { source, .. }) => ending::is_storage_full(source),
            _ => false,
        }
    }
}

/// A request to stop runs early, shared with whoever decides (a signal
/// handler, a campaign stopping its runs). Cloning shares the request; the
/// default is never requested.
#[derive(Clone, Debug, Default)]
pub struct Interrupt(Arc<AtomicBool>);

impl Interrupt {
    /// A fresh, unrequested interrupt.
    pub fn new() -> Interrupt {
        Interrupt::default()
    }
    /// The flag itself (for a signal handler to set).
    pub fn flag(&self) -> &Arc<AtomicBool> {
        &self.0
    }
    /// Ask every run that watches this interrupt to checkpoint and stop.
    pub fn request(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
    /// Whether it was requested.
    pub fn is_requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Check that `loaded` can start: the engine is built from it and its fate
/// rule attached, exactly as [`run`] does before the first iteration, and
/// thrown away. `tessera validate` and campaigns call it so that nothing
/// `run` would refuse passes as valid. The error names the scenario field
/// it is about ([`engine_error_field`]).
pub fn check(loaded: Loaded) -> Result<(), RunError> {
    prepare(loaded).map(drop)
}

/// The scenario field an engine error is about: the initial cells for an
/// empty, mistyped or untessellatable start, the energy terms for a start
/// whose energy cannot be computed, the fate cycle for its settings.
pub fn engine_error_field(e: &EngineError) -> &'static str {
    match e {
        EngineError::NoCells | EngineError::UnknownType { .. } | EngineError::Geometry(_) => "initial",
        EngineError::NonFiniteEnergy { .. } | EngineError::PluginFailed(_) => "energy",
        EngineError::Config(_) => "fate_cycle",
    }
}

/// An error of [`check`] as a scenario [`tessera_scenario::Problem`]: the
/// field it is about ([`engine_error_field`]; `output.colour` for an unknown
/// colour) and its position in `scenario_text`, the scenario's file.
pub fn check_problem(e: &RunError, scenario_text: &str) -> tessera_scenario::Problem {
    let field = match e {
        RunError::Engine(engine) => engine_error_field(engine),
        RunError::Colour(_) => "output.colour",
        _ => "",
    };
    tessera_scenario::Problem {
        field: field.to_string(),
        position: (!field.is_empty())
            .then(|| tessera_scenario::locate::Locator::new(scenario_text).find(field))
            .flatten(),
        message: e.to_string(),
    }
}

/// Written at the start of a run and removed at its end: what `tessera resume`
/// needs besides the run directory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct ResumeInfo {
    format: String,
    version: u32,
    /// Directory the scenario's relative paths (state files, plugin libraries) resolve against.
    base_dir: PathBuf,
    /// Set when a plugin stopped the run (`plugin_failed`): what failed. The
    /// checkpoint is kept; `resume` continues only with a changed library,
    /// when asked (`ResumeOptions::accept_changed_plugin`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stopped: Option<String>,
    /// Libraries accepted as changed by earlier resumes (for `summary.json`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    plugin_changes: Vec<tessera_report::summary::PluginChange>,
}

/// How [`run_with`] makes a run; the default is [`run`]'s with `force`
/// off: nothing stops it early and it computes its own relaxation stage.
#[derive(Clone, Debug, Default)]
pub struct RunOptions<'a> {
    /// Write into a non-empty directory (`--force`); without it one is refused.
    pub force: bool,
    /// Stops the run early with a checkpoint ([`RunError::Interrupted`];
    /// [`resume`] continues it).
    pub interrupt: Interrupt,
    /// The campaign's store of shared relaxation stages: the run takes its
    /// stage from it (computed there if no run has yet); the run
    /// directory's files are the same.
    pub relaxations: Option<&'a RelaxationStore>,
}

/// How [`resume_with`] continues a run; the default is [`resume`]'s.
#[derive(Clone, Debug, Default)]
pub struct ResumeOptions<'a> {
    /// Continue with a library whose SHA-256 changed (recorded in
    /// `summary.json`'s `plugin_changes`); without it such a resume is
    /// refused. A run stopped by a plugin (`plugin_failed`) is resumed only
    /// with this and a changed library.
    pub accept_changed_plugin: bool,
    /// Stops the run early with a checkpoint, as [`RunOptions::interrupt`].
    pub interrupt: Interrupt,
    /// A relaxation stage not yet begun in the run directory is taken from
    /// this store, as [`RunOptions::relaxations`].
    pub relaxations: Option<&'a RelaxationStore>,
}

fn write_resume_info(dir: &Path, info: &ResumeInfo) -> Result<(), RunError> {
    let mut json = serde_json::to_string_pretty(info).unwrap_or_default();
    json.push('\n');
    write_atomic(&dir.join(files::RESUME), json.as_bytes())?;
    Ok(())
}

fn read_resume_info(dir: &Path) -> Option<ResumeInfo> {
    let text = std::fs::read_to_string(dir.join(files::RESUME)).ok()?;
    serde_json::from_str(&text)
        .ok()
        .filter(|i: &ResumeInfo| i.format == RESUME_FORMAT && i.version == 1)
}

/// Record in the resume file that a plugin stopped the run in `dir`.
pub(crate) fn mark_stopped(
    dir: &Path,
    failure: &str,
    changes: &[tessera_report::summary::PluginChange],
) -> Result<(), RunError> {
    let Some(mut info) = read_resume_info(dir) else {
        return Ok(());
    };
    info.stopped = Some(failure.to_string());
    info.plugin_changes = changes.to_vec();
    write_resume_info(dir, &info)
}

const RESUME_FORMAT: &str = "tessera-resume";

/// What [`run`] reports back (for the terminal; nothing here is written to files
/// except through [`Summary`]).
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// The summary written to `summary.json`.
    pub summary: Summary,
    /// Loop report (`iterations` counts from the run's start, across resumes).
    pub report: RunReport,
    /// Iterations made by this call (fewer than `report.iterations` after a resume).
    pub iterations_this_call: u64,
    /// Wall time of the Monte Carlo loop.
    pub wall_time: Duration,
    /// Where the files are.
    pub out_dir: PathBuf,
}

impl RunOutcome {
    /// Proposals per second of wall time.
    pub fn proposals_per_second(&self) -> f64 {
        self.iterations_this_call as f64 / self.wall_time.as_secs_f64().max(1e-9)
    }
}

/// Run `loaded` to completion, writing the run directory `out_dir`.
///
/// Refuses a non-empty `out_dir` unless `force`. `progress` sees every sample
/// (return `false` to cancel; the run still writes its files). With
/// `output.checkpoint_every > 0`, once `output.checkpoint_after_seconds` have
/// passed, a checkpoint is written every that many acceptances, so that
/// [`resume`] can continue the run after a crash or a kill. [`run_with`]
/// takes the other options (an [`Interrupt`], a [`RelaxationStore`]).
pub fn run(
    loaded: Loaded,
    out_dir: &Path,
    force: bool,
    progress: impl FnMut(&Sample) -> bool,
) -> Result<RunOutcome, RunError> {
    let options = RunOptions {
        force,
        ..RunOptions::default()
    };
    run_with(loaded, out_dir, &options, progress)
}

/// [`run`] with `options`: `force`, stopped early by `options.interrupt`
/// with a checkpoint ([`RunError::Interrupted`]; [`resume`] continues it),
/// the relaxation stage taken from `options.relaxations`.
pub fn run_with(
    loaded: Loaded,
    out_dir: &Path,
    options: &RunOptions,
    progress: impl FnMut(&Sample) -> bool,
) -> Result<RunOutcome, RunError> {
    let interrupt = &options.interrupt;
    check_out_dir(out_dir, options.force)?;
    let base_dir = loaded.base_dir.clone();
    let prepared = prepare(loaded)?;
    std::fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    let lock = DirLock::acquire(out_dir)?;
    tessera_report::done::clear(out_dir)?;
    tracing::info!(dir = %out_dir.display(), "writing run directory");
    let base_dir = std::fs::canonicalize(&base_dir).unwrap_or(base_dir);
    let info = ResumeInfo {
        format: RESUME_FORMAT.into(),
        version: 1,
        base_dir,
        stopped: None,
        plugin_changes: Vec::new(),
    };
    // A stale checkpoint or relaxed state of an earlier run in a --force'd
    // directory must not be resumed, nor its relaxation's rows be taken for
    // this run's, nor its summary make the directory look finished (and so
    // reusable, `provenance::holds_run_of`) before this run ends.
    for stale in [
        files::SUMMARY,
        files::CHECKPOINT,
        files::RELAXATION_CSV,
        files::RELAXATION_CHECKPOINT,
        files::RELAXATION_STATE,
    ] {
        remove_if_present(&out_dir.join(stale))?;
    }
    // The resume file last: it is what makes the directory resumable, and
    // what it needs (the resolved scenario, the start state's record) is
    // then in place.
    provenance::record(out_dir, &prepared.resolved, &info.base_dir)?;
    write_atomic(&out_dir.join(files::RESOLVED), prepared.resolved_text.as_bytes())?;
    write_resume_info(out_dir, &info)?;
    let mut progress = progress;
    let stage = Stage {
        base_dir: &info.base_dir,
        dir: out_dir,
        resume: false,
        interrupt,
        relaxations: options.relaxations,
    };
    let prepared = relax_if_asked(prepared, &stage, &mut progress)?;
    let outcome = execute(prepared, out_dir, None, interrupt, progress);
    drop(lock);
    outcome
}

/// Where and how a run's relaxation stage runs.
struct Stage<'a> {
    base_dir: &'a Path,
    /// The run directory.
    dir: &'a Path,
    /// Continue the stage from its checkpoint.
    resume: bool,
    interrupt: &'a Interrupt,
    relaxations: Option<&'a RelaxationStore>,
}

/// `prepared`, or, if its scenario has a relaxation stage, the protocol
/// after it: the stage is taken from the store, or run in the run directory
/// (continued from its checkpoint when resuming, also when the run started
/// without a store; skipped when the directory is past it).
fn relax_if_asked(
    prepared: execute::Prepared,
    stage: &Stage,
    progress: &mut impl FnMut(&Sample) -> bool,
) -> Result<execute::Prepared, RunError> {
    if prepared.resolved.relaxation == tessera_scenario::Relaxation::None {
        return Ok(prepared);
    }
    let own_checkpoint = stage.resume && stage.dir.join(files::RELAXATION_CHECKPOINT).is_file();
    let state = match stage.relaxations {
        Some(store) if !own_checkpoint => relaxation_store::relax_shared(
            store,
            &prepared.resolved,
            stage.base_dir,
            stage.dir,
            stage.interrupt,
        )?,
        _ => relaxation::relax(
            &prepared.resolved,
            stage.base_dir,
            fnv1a(prepared.resolved_text.as_bytes()),
            stage.dir,
            stage.resume,
            stage.interrupt,
            progress,
        )?,
    };
    relaxation::protocol(prepared, &state, stage.base_dir)
}

/// Whether `dir` holds a run that [`resume`] can continue.
pub fn is_resumable(dir: &Path) -> bool {
    dir.join(files::RESUME).is_file()
}

/// Continue the run in `dir` that was interrupted (killed, crashed, power
/// lost): from its last checkpoint if it wrote one, else from the start. The
/// finished run's files are byte-identical to those of an uninterrupted run.
/// A plugin library that changed since the run started is refused.
pub fn resume(dir: &Path, progress: impl FnMut(&Sample) -> bool) -> Result<RunOutcome, RunError> {
    resume_with(dir, &ResumeOptions::default(), progress)
}

fn describe_changes(changes: &[tessera_report::summary::PluginChange]) -> String {
    changes
        .iter()
        .map(|c| {
            format!(
                "the plugin library {} ({}) changed since the run started: SHA-256 {} then, {} now",
                c.path, c.field, c.sha256_before, c.sha256_after
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// [`resume`] with `options`: with `options.accept_changed_plugin` also
/// with plugin libraries that changed since the run started — the way to
/// continue a run that a plugin stopped (`plugin_failed`) once the plugin is
/// fixed; the summary records every library accepted so (`plugin_changes`).
/// Stopped early by `options.interrupt` with a checkpoint; a relaxation
/// stage not yet begun in `dir` is taken from `options.relaxations` (as
/// [`run_with`]).
pub fn resume_with(
    dir: &Path,
    options: &ResumeOptions,
    progress: impl FnMut(&Sample) -> bool,
) -> Result<RunOutcome, RunError> {
    let interrupt = &options.interrupt;
    let lock = if dir.is_dir() {
        Some(DirLock::acquire(dir)?)
    } else {
        None
    };
    let info_path = dir.join(files::RESUME);
    let text = match std::fs::read_to_string(&info_path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(if dir.join(files::SUMMARY).is_file() {
                RunError::Resume(format!(
                    "the run in {} finished; there is nothing to resume",
                    dir.display()
                ))
            } else {
                RunError::Resume(format!(
                    "{} is not a run directory that `tessera run` started (no {})",
                    dir.display(),
                    files::RESUME
                ))
            });
        }
        Err(e) => return Err(io_err(&info_path)(e).into()),
    };
    let info: ResumeInfo = serde_json::from_str(&text)
        .ok()
        .filter(|i: &ResumeInfo| i.format == RESUME_FORMAT && i.version == 1)
        .ok_or_else(|| RunError::Resume(format!("{} is not a {RESUME_FORMAT} file", info_path.display())))?;
    // The directory is a run's: the marker of the process before is stale.
    tessera_report::done::clear(dir)?;
    let resolved_path = dir.join(files::RESOLVED);
    let resolved_text = std::fs::read_to_string(&resolved_path).map_err(io_err(&resolved_path))?;
    let before = tessera_scenario::parse_str(&resolved_text, &resolved_path)
        .map_err(|e| RunError::Resume(e.to_string()))?;
    // Resolved with the libraries as they are now; their hashes are compared below.
    let loaded = tessera_scenario::load_str_edited(
        &resolved_text,
        &resolved_path,
        &info.base_dir,
        &tessera_plugins::builtin_registry(),
        plugins::unpin,
    )
    .map_err(|e| RunError::Resume(e.to_string()))?;
    let mut changes = plugins::changes(&before, &loaded.resolved, &loaded.libraries);
    let d = dir.display();
    let again = format!("or start again: `tessera run <your scenario> --out {d} --force`");
    if let Err(m) = provenance::start_state_unchanged(dir, &before, &info.base_dir) {
        return Err(RunError::Resume(format!(
            "{m}: the run cannot be continued bit for bit; start it again: \
             `tessera run <your scenario> --out {d} --force`"
        )));
    }
    if let Some(failure) = &info.stopped {
        if changes.is_empty() {
            return Err(RunError::Resume(format!(
                "the run in {d} stopped because {failure}; its plugin libraries are unchanged, so it \
                 would stop the same way. Fix the plugin and rebuild it; then \
                 `tessera resume --accept-changed-plugin {d}` continues from the last checkpoint with \
                 the fixed library; {again}"
            )));
        }
        if !options.accept_changed_plugin {
            return Err(RunError::Resume(format!(
                "the run in {d} stopped because {failure}, and {}. To continue from the last \
                 checkpoint with the changed library: `tessera resume --accept-changed-plugin {d}` \
                 (summary.json records it); {again}",
                describe_changes(&changes)
            )));
        }
    } else if !changes.is_empty() && !options.accept_changed_plugin {
        return Err(RunError::Resume(format!(
            "{}. A run continues bit for bit only with the libraries it started with: rebuild the \
             library it was, {again}, or continue with the changed library anyway: \
             `tessera resume --accept-changed-plugin {d}` (summary.json records it)",
            describe_changes(&changes)
        )));
    }
    remove_stale_temporaries(dir)?;
    let frames_dir = dir.join(files::FRAMES_DIR);
    if frames_dir.is_dir() {
        remove_stale_temporaries(&frames_dir)?;
    }
    let prepared = prepare(loaded)?;
    let mut same = prepared.resolved.clone();
    plugins::pin_like(&mut same, &before);
    if same.to_ron() != resolved_text {
        return Err(RunError::Resume(format!(
            "{} resolves differently with this build of tessera (its defaults changed); \
             the run cannot be continued bit for bit: start it again",
            resolved_path.display()
        )));
    }
    let mut progress = progress;
    let stage = Stage {
        base_dir: &info.base_dir,
        dir,
        resume: true,
        interrupt,
        relaxations: options.relaxations,
    };
    let mut prepared = relax_if_asked(prepared, &stage, &mut progress)?;
    let cp_path = dir.join(files::CHECKPOINT);
    let from = match std::fs::read(&cp_path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            tracing::info!("no checkpoint: the run starts again from the beginning");
            None
        }
        Err(e) => return Err(io_err(&cp_path)(e).into()),
        Ok(bytes) => {
            let bad = |e: String| RunError::Resume(format!("{}: {e}", cp_path.display()));
            let cp = Checkpoint::from_bytes(&bytes).map_err(|e| bad(e.to_string()))?;
            let extra = CheckpointExtra::decode(&cp.extra).map_err(|e| bad(e.to_string()))?;
            if extra.scenario_digest != fnv1a(resolved_text.as_bytes()) {
                return Err(bad(format!(
                    "it belongs to another scenario than {}",
                    files::RESOLVED
                )));
            }
            let state = restore_checkpoint(&mut prepared.engine, &mut prepared.observers, cp)
                .map_err(|e| bad(e.to_string()))?;
            tracing::info!(
                acceptances = prepared.engine.stats().accepted,
                iterations = state.done,
                "resuming from the checkpoint"
            );
            Some((state, extra.csv_len, extra.cells_len))
        }
    };
    let at = prepared.engine.stats().accepted;
    for c in &mut changes {
        c.from_acceptance = at;
    }
    let mut all = info.plugin_changes.clone();
    all.extend(changes.iter().cloned());
    if !changes.is_empty() {
        tracing::warn!(
            "continuing with a changed plugin library: {}",
            describe_changes(&changes)
        );
        // From here on the run belongs to the scenario with the new hashes.
        write_atomic(&resolved_path, prepared.resolved_text.as_bytes())?;
        write_resume_info(
            dir,
            &ResumeInfo {
                stopped: None,
                plugin_changes: all.clone(),
                ..info
            },
        )?;
    }
    prepared.plugin_changes = all;
    let outcome = execute(prepared, dir, from, interrupt, progress);
    drop(lock);
    outcome
}
