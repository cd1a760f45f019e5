//! # tessera-runner
//!
//! Runs one loaded scenario into a run directory ([`run`]) and continues an
//! interrupted one from its last checkpoint ([`resume`]): builds the engine
//! from the [`Loaded`] scenario, drives `tessera_core::run::run_from` with a
//! sink that appends the time series in whole rows and writes checkpoints,
//! and writes every end-of-run file (the layout is `tessera_report::files`).
//!
//! **May depend on:** `tessera-core`, `tessera-plugins` (the registry a
//! resumed run re-resolves against), `tessera-scenario` (its input) and
//! `tessera-report` (the files it writes). Campaigns that make many runs are
//! built on it (`tessera-campaign`), not inside it.
//!
//! **Promises:** a run never writes into a non-empty directory unless asked;
//! every file but `timeseries.csv` is written atomically, and that one is
//! appended in whole rows; a checkpoint records the time series' length and
//! `resume` cuts it back to that; the same scenario and seed give
//! byte-identical files, and a killed and resumed run gives the same files as
//! an uninterrupted one. Nothing time-dependent goes into the files. It never
//! prints (errors are [`RunError`], logs go through `tracing`).
//!
//! ```no_run
//! use std::path::Path;
//! let loaded = tessera_scenario::load(Path::new("scenarios/initial_optimization.ron"))?;
//! let outcome = tessera_runner::run(loaded, Path::new("runs/x"), false, |_sample| true)?;
//! println!("{}", outcome.summary.stop_reason);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod execute;
mod frames;
mod sink;
mod table;

use execute::{execute, prepare};
use serde::{Deserialize, Serialize};
use sink::CheckpointExtra;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tessera_core::checkpoint::{fnv1a, Checkpoint};
use tessera_core::engine::EngineError;
use tessera_core::run::{restore_checkpoint, RunReport, Sample};
use tessera_report::files;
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
}

impl RunError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            RunError::Output(e) => e.is_bad_input(),
            RunError::Engine(_) | RunError::Resume(_) => true,
        }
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
/// [`resume`] can continue the run after a crash or a kill.
pub fn run(
    loaded: Loaded,
    out_dir: &Path,
    force: bool,
    progress: impl FnMut(&Sample) -> bool,
) -> Result<RunOutcome, RunError> {
    check_out_dir(out_dir, force)?;
    let base_dir = loaded.base_dir.clone();
    let prepared = prepare(loaded)?;
    std::fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    tracing::info!(dir = %out_dir.display(), "writing run directory");
    let base_dir = std::fs::canonicalize(&base_dir).unwrap_or(base_dir);
    let info = ResumeInfo {
        format: RESUME_FORMAT.into(),
        version: 1,
        base_dir,
    };
    let mut json = serde_json::to_string_pretty(&info).unwrap_or_default();
    json.push('\n');
    write_atomic(&out_dir.join(files::RESUME), json.as_bytes())?;
    write_atomic(&out_dir.join(files::RESOLVED), prepared.resolved_text.as_bytes())?;
    // A stale checkpoint of an earlier run in a --force'd directory must not be resumed.
    remove_if_present(&out_dir.join(files::CHECKPOINT))?;
    execute(prepared, out_dir, None, progress)
}

/// Whether `dir` holds a run that [`resume`] can continue.
pub fn is_resumable(dir: &Path) -> bool {
    dir.join(files::RESUME).is_file()
}

/// Continue the run in `dir` that was interrupted (killed, crashed, power
/// lost): from its last checkpoint if it wrote one, else from the start. The
/// finished run's files are byte-identical to those of an uninterrupted run.
pub fn resume(dir: &Path, progress: impl FnMut(&Sample) -> bool) -> Result<RunOutcome, RunError> {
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
    let resolved_path = dir.join(files::RESOLVED);
    let resolved_text = std::fs::read_to_string(&resolved_path).map_err(io_err(&resolved_path))?;
    let loaded = tessera_scenario::load_str(
        &resolved_text,
        &resolved_path,
        &info.base_dir,
        &tessera_scenario::Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .map_err(|e| RunError::Resume(e.to_string()))?;
    remove_stale_temporaries(dir)?;
    let frames_dir = dir.join(files::FRAMES_DIR);
    if frames_dir.is_dir() {
        remove_stale_temporaries(&frames_dir)?;
    }
    let mut prepared = prepare(loaded)?;
    if prepared.resolved_text != resolved_text {
        return Err(RunError::Resume(format!(
            "{} resolves differently with this build of tessera (its defaults changed); \
             the run cannot be continued bit for bit: start it again",
            resolved_path.display()
        )));
    }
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
    execute(prepared, dir, from, progress)
}
