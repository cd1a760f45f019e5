//! Running a loaded scenario and writing its run directory.
//!
//! ```text
//! <out>/scenario.resolved.ron   the scenario with every default filled in
//! <out>/timeseries.csv          SAMPLE_COLUMNS then the observers' columns
//! <out>/summary.json            counters, energies, observer summaries
//! <out>/initial.svg, final.svg  pictures (if output.pictures)
//! <out>/final.state.json        the final tissue (TissueState)
//! <out>/msd.csv                 MSD curve points (if the msd observer runs)
//! <out>/population.svg, turnover.svg, speed.svg, msd.svg
//!                               plots of the measurement observers present (crate::plots)
//! ```
//!
//! Every file is written to a temporary name in the directory and renamed, so
//! no reader ever sees a torn file. Nothing time-dependent goes into the
//! files: the same scenario and seed give byte-identical output.

use crate::scenario::Loaded;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use tessera_core::checkpoint::{fnv1a, Checkpoint, PluginState};
use tessera_core::engine::{Engine, EngineError, Stats};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::run::{
    make_checkpoint, observer_columns, restore_checkpoint, LoopState, RunReport, RunSink, Sample, StopReason,
    SAMPLE_COLUMNS,
};
use tessera_core::state::TissueState;

/// File names inside a run directory.
pub mod files {
    /// The resolved scenario.
    pub const RESOLVED: &str = "scenario.resolved.ron";
    /// The time series.
    pub const TIMESERIES: &str = "timeseries.csv";
    /// The summary.
    pub const SUMMARY: &str = "summary.json";
    /// Picture of the initial tissue.
    pub const INITIAL_SVG: &str = "initial.svg";
    /// Picture of the final tissue.
    pub const FINAL_SVG: &str = "final.svg";
    /// The final state.
    pub const FINAL_STATE: &str = "final.state.json";
    /// The last checkpoint (while the run is not finished).
    pub const CHECKPOINT: &str = "checkpoint.bin";
    /// What `tessera resume` needs (while the run is not finished).
    pub const RESUME: &str = "resume.json";
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The output directory exists and is not empty.
    #[error("output directory {} already exists and is not empty; use --force to write into it, or choose another with --out", .0.display())]
    OutDirNotEmpty(PathBuf),
    /// The output path exists but is not a directory.
    #[error("output path {} exists and is not a directory", .0.display())]
    OutNotADirectory(PathBuf),
    /// The engine refused the initial configuration (bad input).
    #[error("cannot start the simulation: {0}")]
    Engine(#[from] EngineError),
    /// The run directory cannot be resumed.
    #[error("cannot resume: {0}")]
    Resume(String),
    /// File IO failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl RunError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, RunError::Io { .. })
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Check that `dir` may be written: missing, empty, or `force`.
pub fn check_out_dir(dir: &Path, force: bool) -> Result<(), RunError> {
    match std::fs::metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(io_err(dir)(e)),
        Ok(m) if !m.is_dir() => Err(RunError::OutNotADirectory(dir.to_path_buf())),
        Ok(_) => {
            let non_empty = std::fs::read_dir(dir).map_err(io_err(dir))?.next().is_some();
            if non_empty && !force {
                Err(RunError::OutDirNotEmpty(dir.to_path_buf()))
            } else {
                Ok(())
            }
        }
    }
}

fn tmp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Write `bytes` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let tmp = tmp_name(path);
    {
        let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
        f.write_all(bytes).map_err(io_err(&tmp))?;
        f.sync_all().map_err(io_err(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Format one CSV row with shortest round-trip float formatting.
fn csv_row(out: &mut String, values: impl IntoIterator<Item = f64>) {
    use std::fmt::Write as _;
    out.clear();
    for (i, v) in values.into_iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(out, "{v}");
    }
    out.push('\n');
}

/// Whole rows of the time series waiting to be written; written (one
/// `write_all`) when this many bytes are pending, at checkpoints and at the end.
const PENDING_ROWS_BYTES: usize = 64 * 1024;

/// What the CLI adds to a checkpoint: how long `timeseries.csv` was when it
/// was taken, and the digest of the resolved scenario it belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct CheckpointExtra {
    csv_len: u64,
    scenario_digest: u64,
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

/// The run directory's [`RunSink`]: appends whole CSV rows to
/// `timeseries.csv`, reports samples to a callback, and writes checkpoints.
struct RunDirSink<P: FnMut(&Sample) -> bool> {
    dir: PathBuf,
    csv: File,
    csv_len: u64,
    pending: String,
    line: String,
    progress: P,
    keep_going: bool,
    checkpoint_every: u64,
    checkpoint_after: Duration,
    started: Instant,
    digest: u64,
    checkpoints_off: bool,
    checkpoints: u64,
}

impl<P: FnMut(&Sample) -> bool> RunDirSink<P> {
    fn flush_rows(&mut self) -> Result<(), RunError> {
        if !self.pending.is_empty() {
            let path = self.dir.join(files::TIMESERIES);
            self.csv
                .write_all(self.pending.as_bytes())
                .map_err(io_err(&path))?;
            self.csv_len += self.pending.len() as u64;
            self.pending.clear();
        }
        Ok(())
    }

    /// Flush, sync and close the time series.
    fn finish(mut self) -> Result<u64, RunError> {
        self.flush_rows()?;
        let path = self.dir.join(files::TIMESERIES);
        self.csv.sync_all().map_err(io_err(&path))?;
        Ok(self.checkpoints)
    }
}

impl<P: FnMut(&Sample) -> bool> RunSink for RunDirSink<P> {
    type Error = RunError;
    fn sample(&mut self, sample: &Sample, observed: &[f64]) -> Result<(), Self::Error> {
        csv_row(
            &mut self.line,
            sample.values().into_iter().chain(observed.iter().copied()),
        );
        self.pending.push_str(&self.line);
        if self.pending.len() >= PENDING_ROWS_BYTES {
            self.flush_rows()?;
        }
        self.keep_going = (self.progress)(sample);
        Ok(())
    }
    fn progress(&mut self, _iteration: u64) -> bool {
        self.keep_going
    }
    fn checkpoint_every(&self) -> Option<u64> {
        Some(self.checkpoint_every).filter(|&n| n > 0)
    }
    fn checkpoint(
        &mut self,
        engine: &Engine,
        observers: &[Box<dyn Observer>],
        state: &LoopState,
    ) -> Result<(), Self::Error> {
        if self.checkpoints_off || self.started.elapsed() < self.checkpoint_after {
            return Ok(());
        }
        // Rows first, durable, then the checkpoint that points at their end.
        let t0 = Instant::now();
        self.flush_rows()?;
        let ts = self.dir.join(files::TIMESERIES);
        self.csv.sync_data().map_err(io_err(&ts))?;
        let extra = CheckpointExtra {
            csv_len: self.csv_len,
            scenario_digest: self.digest,
        };
        let bytes = PluginState::encode(&extra)
            .and_then(|extra| make_checkpoint(engine, observers, state, extra))
            .and_then(|cp| cp.to_bytes());
        match bytes {
            Ok(bytes) => {
                write_atomic(&self.dir.join(files::CHECKPOINT), &bytes)?;
                self.checkpoints += 1;
                tracing::debug!(
                    acceptances = engine.stats().accepted,
                    bytes = bytes.len(),
                    seconds = t0.elapsed().as_secs_f64(),
                    "checkpoint written"
                );
            }
            Err(e) => {
                self.checkpoints_off = true;
                tracing::warn!("checkpoints are off for this run: {e}");
            }
        }
        Ok(())
    }
}

fn csv_header(observer_columns: &[String]) -> String {
    let header: Vec<&str> = SAMPLE_COLUMNS
        .iter()
        .copied()
        .chain(observer_columns.iter().map(String::as_str))
        .collect();
    format!("{}\n", header.join(","))
}

/// The `summary.json` document.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Seed used.
    pub seed: u64,
    /// `StopReason::as_str()`: `max_iterations`, `max_acceptances`, `converged`,
    /// `cancelled`, `population_out_of_band` or `plugin_failed`.
    pub stop_reason: String,
    /// What failed, when `stop_reason` is `plugin_failed` (names the plugin).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// Iterations (proposals) made.
    pub iterations: u64,
    /// Accepted configurations.
    pub acceptances: u64,
    /// Physical time (hours).
    pub hours: f64,
    /// All engine counters.
    pub stats: Stats,
    /// Running total energy at the end (ε).
    pub final_energy: f64,
    /// Total energy from a fresh tessellation (ε); `null` if that failed.
    pub final_energy_from_scratch: Option<f64>,
    /// `|final − scratch| / |scratch|`.
    pub energy_relative_difference: Option<f64>,
    /// `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
    /// Cells at the end.
    pub n_cells: usize,
    /// Each observer's `summary()` pairs, keyed by observer name.
    pub observers: BTreeMap<String, BTreeMap<String, f64>>,
}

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

/// Build the summary of a finished run.
pub fn summarize(
    engine: &Engine,
    observers: &[Box<dyn Observer>],
    names: &[String],
    scenario: &str,
    seed: u64,
    reason: StopReason,
) -> Summary {
    let st = *engine.stats();
    let scratch = match engine.recompute_total_energy_from_scratch() {
        Ok(e) => Some(e),
        Err(e) => {
            tracing::warn!("recomputing the energy from scratch failed: {e}");
            None
        }
    };
    let total = engine.total_energy();
    let rel = scratch.map(|s| (total - s).abs() / s.abs().max(f64::MIN_POSITIVE));
    let ctx = ObserverContext::new(engine);
    let mut obs = BTreeMap::new();
    for (i, o) in observers.iter().enumerate() {
        let base = names.get(i).cloned().unwrap_or_else(|| format!("observer{i}"));
        let mut key = base.clone();
        let mut k = 2;
        while obs.contains_key(&key) {
            key = format!("{base}#{k}");
            k += 1;
        }
        obs.insert(key, o.summary(&ctx).into_iter().collect());
    }
    Summary {
        scenario: scenario.to_string(),
        seed,
        stop_reason: reason.as_str().to_string(),
        failure: None,
        iterations: st.proposals,
        acceptances: st.accepted,
        hours: engine.hours(),
        stats: st,
        final_energy: total,
        final_energy_from_scratch: scratch,
        energy_relative_difference: rel,
        reference_area: engine.reference_area(),
        n_cells: engine.tessellation().len(),
        observers: obs,
    }
}

/// The state file text of an engine.
pub fn state_json(engine: &Engine) -> String {
    let mut s = serde_json::to_string_pretty(&TissueState::from_engine(engine)).unwrap_or_default();
    s.push('\n');
    s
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
        Err(e) => return Err(io_err(&info_path)(e)),
    };
    let info: ResumeInfo = serde_json::from_str(&text)
        .ok()
        .filter(|i: &ResumeInfo| i.format == RESUME_FORMAT && i.version == 1)
        .ok_or_else(|| RunError::Resume(format!("{} is not a {RESUME_FORMAT} file", info_path.display())))?;
    let resolved_path = dir.join(files::RESOLVED);
    let resolved_text = std::fs::read_to_string(&resolved_path).map_err(io_err(&resolved_path))?;
    let loaded = crate::scenario::load_str(
        &resolved_text,
        &resolved_path,
        &info.base_dir,
        &crate::scenario::Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .map_err(|e| RunError::Resume(e.to_string()))?;
    remove_stale_temporaries(dir)?;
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
        Err(e) => return Err(io_err(&cp_path)(e)),
        Ok(bytes) => {
            let bad = |e: String| RunError::Resume(format!("{}: {e}", cp_path.display()));
            let cp = Checkpoint::from_bytes(&bytes).map_err(|e| bad(e.to_string()))?;
            let extra: CheckpointExtra = cp.extra.decode().map_err(|e| bad(e.to_string()))?;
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
            Some((state, extra.csv_len))
        }
    };
    execute(prepared, dir, from, progress)
}

/// A loaded scenario turned into a ready engine.
struct Prepared {
    resolved: crate::scenario::Scenario,
    resolved_text: String,
    engine: Engine,
    observers: Vec<Box<dyn Observer>>,
    observer_names: Vec<String>,
    run_config: tessera_core::run::RunConfig,
    fate_label: String,
}

fn prepare(loaded: Loaded) -> Result<Prepared, RunError> {
    let fate_label = match &loaded.resolved.fate.path {
        Some(path) => format!("fate rule `{}` (plugin {path})", loaded.resolved.fate.name),
        None => format!("fate rule `{}`", loaded.resolved.fate.name),
    };
    let Loaded {
        resolved,
        setup,
        observers,
        observer_names,
        fate,
        fate_is_none,
        fate_cycle,
        reference_means,
        run_config,
        ..
    } = loaded;
    let mut engine = Engine::new(setup)?;
    crate::scenario::attach_fate(&mut engine, fate, fate_is_none, fate_cycle, reference_means)?;
    Ok(Prepared {
        resolved_text: resolved.to_ron(),
        resolved,
        engine,
        observers,
        observer_names,
        run_config,
        fate_label,
    })
}

/// A kill during [`write_atomic`] leaves its hidden temporary file behind
/// (the named file is untouched); a resumed run removes them.
fn remove_stale_temporaries(dir: &Path) -> Result<(), RunError> {
    for entry in std::fs::read_dir(dir).map_err(io_err(dir))? {
        let path = entry.map_err(io_err(dir))?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.starts_with('.') && name.ends_with(".tmp") {
            remove_if_present(&path)?;
        }
    }
    Ok(())
}

fn remove_if_present(path: &Path) -> Result<(), RunError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io_err(path)(e)),
        _ => Ok(()),
    }
}

/// The run proper: from the start (`from = None`, writing the initial
/// picture and a fresh time series) or from a checkpoint's loop state and
/// time-series length; then every end-of-run file, and finally the removal
/// of the checkpoint and the resume file.
fn execute(
    prepared: Prepared,
    out_dir: &Path,
    from: Option<(LoopState, u64)>,
    progress: impl FnMut(&Sample) -> bool,
) -> Result<RunOutcome, RunError> {
    let Prepared {
        resolved,
        resolved_text,
        mut engine,
        mut observers,
        observer_names,
        run_config,
        fate_label,
    } = prepared;
    let pictures = resolved.output.pictures;
    let picture = |engine: &Engine, label: &str| crate::svg::render(engine, &resolved.name, label);
    let ts_path = out_dir.join(files::TIMESERIES);
    let (resume_state, csv) = match from {
        None => {
            if pictures {
                write_atomic(
                    &out_dir.join(files::INITIAL_SVG),
                    picture(&engine, "initial").as_bytes(),
                )?;
            }
            let mut csv = File::create(&ts_path).map_err(io_err(&ts_path))?;
            let header = csv_header(&observer_columns(&observers));
            csv.write_all(header.as_bytes()).map_err(io_err(&ts_path))?;
            (None, (csv, header.len() as u64))
        }
        Some((state, csv_len)) => {
            let csv = std::fs::OpenOptions::new()
                .write(true)
                .open(&ts_path)
                .map_err(io_err(&ts_path))?;
            let actual = csv.metadata().map_err(io_err(&ts_path))?.len();
            if actual < csv_len {
                return Err(RunError::Resume(format!(
                    "{} has {actual} bytes, fewer than the {csv_len} the checkpoint recorded",
                    ts_path.display()
                )));
            }
            // Rows written after the checkpoint are made again, identically.
            csv.set_len(csv_len).map_err(io_err(&ts_path))?;
            (Some(state), (csv, csv_len))
        }
    };
    let (mut csv, csv_len) = csv;
    use std::io::Seek as _;
    csv.seek(std::io::SeekFrom::End(0)).map_err(io_err(&ts_path))?;
    let done_before = resume_state.map_or(0, |s| s.done);
    let mut sink = RunDirSink {
        dir: out_dir.to_path_buf(),
        csv,
        csv_len,
        pending: String::new(),
        line: String::new(),
        progress,
        keep_going: true,
        checkpoint_every: resolved.output.checkpoint_every,
        checkpoint_after: Duration::from_secs_f64(resolved.output.checkpoint_after_seconds),
        started: Instant::now(),
        digest: fnv1a(resolved_text.as_bytes()),
        checkpoints_off: false,
        checkpoints: 0,
    };
    let start = Instant::now();
    let report =
        tessera_core::run::run_from(&mut engine, &mut observers, &run_config, &mut sink, resume_state)?;
    let wall_time = start.elapsed();
    let checkpoints = sink.finish()?;
    tracing::info!(
        reason = report.reason.as_str(),
        iterations = report.iterations,
        checkpoints,
        "run finished"
    );

    let mut summary = summarize(
        &engine,
        &observers,
        &observer_names,
        &resolved.name,
        resolved.seed,
        report.reason,
    );
    // The engine's own message about invalid probabilities does not know the rule's name.
    summary.failure = report
        .failure
        .as_ref()
        .map(|f| match f.strip_prefix("fate rule returned ") {
            Some(rest) => format!("{fate_label} returned {rest}"),
            None => f.clone(),
        });
    if let Some(csv) = crate::plots::take_msd_curves(&mut summary.observers) {
        write_atomic(&out_dir.join(crate::plots::files::MSD_CSV), csv.as_bytes())?;
    }
    let mut json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    json.push('\n');
    write_atomic(&out_dir.join(files::SUMMARY), json.as_bytes())?;
    write_atomic(&out_dir.join(files::FINAL_STATE), state_json(&engine).as_bytes())?;
    if pictures {
        write_atomic(
            &out_dir.join(files::FINAL_SVG),
            picture(&engine, "final").as_bytes(),
        )?;
    }
    for (name, svg) in crate::plots::from_run_dir(out_dir) {
        write_atomic(&out_dir.join(name), svg.as_bytes())?;
    }
    // Everything is written: the run no longer needs resuming.
    remove_if_present(&out_dir.join(files::CHECKPOINT))?;
    remove_if_present(&out_dir.join(files::RESUME))?;
    Ok(RunOutcome {
        summary,
        iterations_this_call: report.iterations - done_before,
        report,
        wall_time,
        out_dir: out_dir.to_path_buf(),
    })
}
