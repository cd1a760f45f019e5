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
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use tessera_core::engine::{Engine, EngineError, Stats};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::run::{observer_columns, RunReport, RunSink, Sample, StopReason, SAMPLE_COLUMNS};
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

/// A [`RunSink`] that appends CSV rows to a writer and reports each sample to a callback.
pub struct CsvSink<W: Write, P: FnMut(&Sample) -> bool> {
    writer: W,
    line: String,
    progress: P,
    last: Option<Sample>,
    keep_going: bool,
}

impl<W: Write, P: FnMut(&Sample) -> bool> CsvSink<W, P> {
    /// Write the header (`SAMPLE_COLUMNS` then `observer_columns`) and return the sink.
    /// `progress` sees every sample; returning `false` cancels the run.
    pub fn new(mut writer: W, observer_columns: &[String], progress: P) -> std::io::Result<Self> {
        let header: Vec<&str> = SAMPLE_COLUMNS
            .iter()
            .copied()
            .chain(observer_columns.iter().map(String::as_str))
            .collect();
        writeln!(writer, "{}", header.join(","))?;
        Ok(CsvSink {
            writer,
            line: String::new(),
            progress,
            last: None,
            keep_going: true,
        })
    }

    /// The most recent sample.
    pub fn last(&self) -> Option<&Sample> {
        self.last.as_ref()
    }

    /// Flush and return the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.writer.flush()?;
        Ok(self.writer)
    }
}

impl<W: Write, P: FnMut(&Sample) -> bool> RunSink for CsvSink<W, P> {
    type Error = std::io::Error;
    fn sample(&mut self, sample: &Sample, observed: &[f64]) -> Result<(), Self::Error> {
        csv_row(
            &mut self.line,
            sample.values().into_iter().chain(observed.iter().copied()),
        );
        self.writer.write_all(self.line.as_bytes())?;
        self.last = Some(*sample);
        self.keep_going = (self.progress)(sample);
        Ok(())
    }
    fn progress(&mut self, _iteration: u64) -> bool {
        self.keep_going
    }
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
    /// Loop report.
    pub report: RunReport,
    /// Wall time of the Monte Carlo loop.
    pub wall_time: Duration,
    /// Where the files are.
    pub out_dir: PathBuf,
}

impl RunOutcome {
    /// Proposals per second of wall time.
    pub fn proposals_per_second(&self) -> f64 {
        self.report.iterations as f64 / self.wall_time.as_secs_f64().max(1e-9)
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
/// (return `false` to cancel; the run still writes its files).
pub fn run(
    loaded: Loaded,
    out_dir: &Path,
    force: bool,
    mut progress: impl FnMut(&Sample) -> bool,
) -> Result<RunOutcome, RunError> {
    check_out_dir(out_dir, force)?;
    let fate_label = match &loaded.resolved.fate.path {
        Some(path) => format!("fate rule `{}` (plugin {path})", loaded.resolved.fate.name),
        None => format!("fate rule `{}`", loaded.resolved.fate.name),
    };
    let Loaded {
        resolved,
        setup,
        mut observers,
        observer_names,
        fate,
        fate_is_none,
        fate_cycle,
        reference_means,
        run_config,
    } = loaded;
    let mut engine = Engine::new(setup)?;
    crate::scenario::attach_fate(&mut engine, fate, fate_is_none, fate_cycle, reference_means)?;
    std::fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    tracing::info!(dir = %out_dir.display(), "writing run directory");

    write_atomic(&out_dir.join(files::RESOLVED), resolved.to_ron().as_bytes())?;
    let pictures = resolved.output.pictures;
    let picture = |engine: &Engine, label: &str| crate::svg::render(engine, &resolved.name, label);
    if pictures {
        write_atomic(
            &out_dir.join(files::INITIAL_SVG),
            picture(&engine, "initial").as_bytes(),
        )?;
    }

    let ts_path = out_dir.join(files::TIMESERIES);
    let ts_tmp = tmp_name(&ts_path);
    let file = File::create(&ts_tmp).map_err(io_err(&ts_tmp))?;
    let columns = observer_columns(&observers);
    let mut sink = CsvSink::new(BufWriter::new(file), &columns, &mut progress).map_err(io_err(&ts_tmp))?;
    let start = Instant::now();
    let report = tessera_core::run::run(&mut engine, &mut observers, &run_config, &mut sink)
        .map_err(io_err(&ts_tmp))?;
    let wall_time = start.elapsed();
    let file = sink
        .finish()
        .map_err(io_err(&ts_tmp))?
        .into_inner()
        .map_err(|e| io_err(&ts_tmp)(e.into_error()))?;
    file.sync_all().map_err(io_err(&ts_tmp))?;
    drop(file);
    std::fs::rename(&ts_tmp, &ts_path).map_err(io_err(&ts_path))?;
    tracing::info!(
        reason = report.reason.as_str(),
        iterations = report.iterations,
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
    Ok(RunOutcome {
        summary,
        report,
        wall_time,
        out_dir: out_dir.to_path_buf(),
    })
}
