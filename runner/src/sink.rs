//! The run directory's [`RunSink`]: appends whole CSV rows to
//! `timeseries.csv`, reports samples to a callback, and writes checkpoints
//! that point at the end of the rows written.

use crate::frames::FrameWriter;
use crate::RunError;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use tessera_core::checkpoint::{CheckpointError, PluginState};
use tessera_core::engine::Engine;
use tessera_core::observer::Observer;
use tessera_core::run::{make_checkpoint, LoopState, RunSink, Sample, SAMPLE_COLUMNS};
use tessera_report::out_dir::{io_err, write_atomic};
use tessera_scenario::OutputOptions;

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

/// What the run directory adds to a checkpoint: how long `timeseries.csv` was when it
/// was taken, and the digest of the resolved scenario it belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct CheckpointExtra {
    pub(crate) csv_len: u64,
    pub(crate) scenario_digest: u64,
    /// Length of `cells.csv` (0 without frames).
    pub(crate) cells_len: u64,
}

/// [`CheckpointExtra`] as builds before frames wrote it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct CheckpointExtraV1 {
    csv_len: u64,
    scenario_digest: u64,
}

impl CheckpointExtra {
    /// Decode the run directory's part of a checkpoint, also from a build
    /// before frames (no `cells_len`).
    pub(crate) fn decode(state: &PluginState) -> Result<CheckpointExtra, CheckpointError> {
        state
            .decode()
            .or_else(|e| match state.decode::<CheckpointExtraV1>() {
                Ok(v1) => Ok(CheckpointExtra {
                    csv_len: v1.csv_len,
                    scenario_digest: v1.scenario_digest,
                    cells_len: 0,
                }),
                Err(_) => Err(e),
            })
    }
}

/// The run directory's [`RunSink`]: appends whole CSV rows to
/// `timeseries.csv`, reports samples to a callback, and writes checkpoints.
pub(crate) struct RunDirSink<P: FnMut(&Sample) -> bool> {
    pub(crate) dir: PathBuf,
    /// The time series' file name in `dir` (`timeseries.csv`, or the relaxation's).
    pub(crate) csv_name: &'static str,
    /// The checkpoint's file name in `dir` (`checkpoint.bin`, or the relaxation's).
    pub(crate) checkpoint_name: &'static str,
    pub(crate) csv: File,
    pub(crate) csv_len: u64,
    pub(crate) pending: String,
    pub(crate) line: String,
    pub(crate) progress: P,
    pub(crate) keep_going: bool,
    pub(crate) checkpoint_every: u64,
    pub(crate) checkpoint_after: Duration,
    pub(crate) started: Instant,
    pub(crate) digest: u64,
    pub(crate) checkpoints_off: bool,
    pub(crate) checkpoints: u64,
    pub(crate) interrupt: crate::Interrupt,
    /// Whether the checkpoint of an interruption was written.
    pub(crate) interrupt_saved: bool,
    pub(crate) frames: Option<FrameWriter>,
}

impl<P: FnMut(&Sample) -> bool> RunDirSink<P> {
    /// A sink writing the time series `names.0` (open as `csv`, `csv.1`
    /// bytes long) and checkpoints `names.1` in `dir`, on `output`'s
    /// schedule, for the scenario of `digest`; no frames (see [`Self::with_frames`]).
    pub(crate) fn new(
        dir: &Path,
        names: (&'static str, &'static str),
        csv: (File, u64),
        output: &OutputOptions,
        digest: u64,
        interrupt: &crate::Interrupt,
        progress: P,
    ) -> Self {
        RunDirSink {
            dir: dir.to_path_buf(),
            csv_name: names.0,
            checkpoint_name: names.1,
            csv: csv.0,
            csv_len: csv.1,
            pending: String::new(),
            line: String::new(),
            progress,
            keep_going: true,
            checkpoint_every: output.checkpoint_every,
            checkpoint_after: Duration::from_secs_f64(output.checkpoint_after_seconds),
            started: Instant::now(),
            digest,
            checkpoints_off: false,
            checkpoints: 0,
            interrupt: interrupt.clone(),
            interrupt_saved: false,
            frames: None,
        }
    }

    /// The same sink, writing `frames`.
    pub(crate) fn with_frames(mut self, frames: Option<FrameWriter>) -> Self {
        self.frames = frames;
        self
    }

    fn flush_rows(&mut self) -> Result<(), RunError> {
        if !self.pending.is_empty() {
            let path = self.dir.join(self.csv_name);
            self.csv
                .write_all(self.pending.as_bytes())
                .map_err(io_err(&path))?;
            self.csv_len += self.pending.len() as u64;
            self.pending.clear();
        }
        Ok(())
    }

    /// Flush, sync and close the time series; write the last frame and the `.pvd`.
    pub(crate) fn finish(mut self, engine: &Engine) -> Result<u64, RunError> {
        self.flush_rows()?;
        let path = self.dir.join(self.csv_name);
        self.csv.sync_all().map_err(io_err(&path))?;
        if let Some(frames) = self.frames.take() {
            frames.finish(engine)?;
        }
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
    fn interrupted(&self) -> bool {
        self.interrupt.is_requested()
    }
    fn frame_every(&self) -> Option<u64> {
        self.frames.as_ref().map(FrameWriter::every)
    }
    fn frame(&mut self, engine: &Engine) -> Result<(), Self::Error> {
        match &mut self.frames {
            Some(f) => f.write(engine),
            None => Ok(()),
        }
    }
    fn checkpoint(
        &mut self,
        engine: &Engine,
        observers: &[Box<dyn Observer>],
        state: &LoopState,
    ) -> Result<(), Self::Error> {
        // An interruption checkpoints whatever the schedule says: it is the
        // run's only way not to lose its work.
        let interrupted = self.interrupt.is_requested();
        if self.checkpoints_off || (!interrupted && self.started.elapsed() < self.checkpoint_after) {
            return Ok(());
        }
        // Rows first, durable, then the checkpoint that points at their end.
        let t0 = Instant::now();
        self.flush_rows()?;
        let ts = self.dir.join(self.csv_name);
        self.csv.sync_data().map_err(io_err(&ts))?;
        if let Some(f) = &mut self.frames {
            f.sync()?;
        }
        let extra = CheckpointExtra {
            csv_len: self.csv_len,
            scenario_digest: self.digest,
            cells_len: self.frames.as_ref().map_or(0, |f| f.cells_len),
        };
        let bytes = PluginState::encode(&extra)
            .and_then(|extra| make_checkpoint(engine, observers, state, extra))
            .and_then(|cp| cp.to_bytes());
        match bytes {
            Ok(bytes) => {
                write_atomic(&self.dir.join(self.checkpoint_name), &bytes)?;
                self.checkpoints += 1;
                self.interrupt_saved = interrupted;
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

pub(crate) fn csv_header(observer_columns: &[String]) -> String {
    let header: Vec<&str> = SAMPLE_COLUMNS
        .iter()
        .copied()
        .chain(observer_columns.iter().map(String::as_str))
        .collect();
    format!("{}\n", header.join(","))
}
