//! The names of the files in a run directory:
//!
//! ```text
//! <out>/scenario.resolved.ron   the scenario with every default filled in
//! <out>/timeseries.csv          SAMPLE_COLUMNS then the observers' columns
//! <out>/summary.json            counters, energies, observer summaries
//! <out>/initial.svg, final.svg  pictures (if output.pictures)
//! <out>/final.state.json        the final tissue (TissueState)
//! <out>/msd.csv                 MSD curve points (if the msd observer runs)
//! <out>/population.svg, turnover.svg, speed.svg, msd.svg
//!                               plots of the measurement observers present (crate::run_plots)
//! <out>/frames/frame_<acceptance>.vtu, tissue.pvd, cells.csv
//!                               frames for ParaView and the per-cell table (if output.frames)
//! <out>/checkpoint.bin, resume.json
//!                               while the run is not finished (tessera resume)
//! <out>/relaxation.csv, relaxation.state.json
//!                               the relaxation stage's samples (SAMPLE_COLUMNS) and end
//!                               state (scenario field `relaxation`; absent without one)
//! <out>/relaxation.checkpoint.bin
//!                               while the relaxation stage is not finished
//! <out>/done.json               how the last `tessera run`/`resume` in it ended
//!                               (exit code, status: crate::done)
//! <out>/start_state.json        the start state's length and FNV-1a digest, for a
//!                               run from a state file (`tessera_runner::provenance`)
//! <out>/.tessera.lock           while a process writes it (crate::lock)
//! ```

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
/// The relaxation stage's time series (the engine's columns only; `relaxation: Acceptances(n)`).
pub const RELAXATION_CSV: &str = "relaxation.csv";
/// The relaxed tissue the protocol starts from (a state file).
pub const RELAXATION_STATE: &str = "relaxation.state.json";
/// The relaxation stage's last checkpoint (while it is not finished).
pub const RELAXATION_CHECKPOINT: &str = "relaxation.checkpoint.bin";
/// What `tessera resume` needs (while the run is not finished).
pub const RESUME: &str = "resume.json";
/// The lock file of a directory's writer (hidden; `crate::lock`; ignored by
/// `check_out_dir`).
pub const LOCK: &str = ".tessera.lock";
/// The done marker: how the last process that ran here ended (`crate::done`).
pub const DONE: &str = "done.json";
/// The bytes a run from a state file started from: their length and FNV-1a
/// digest (`tessera_runner::provenance`; absent for a generated start).
pub const START_STATE: &str = "start_state.json";
/// N / N_start vs time.
pub const POPULATION: &str = "population.svg";
/// Cumulative deaths and divisions vs time.
pub const TURNOVER: &str = "turnover.svg";
/// Speed vs time.
pub const SPEED: &str = "speed.svg";
/// MSD vs lag.
pub const MSD: &str = "msd.svg";
/// MSD curve points: `window,t_hours,msd,cells`.
pub const MSD_CSV: &str = "msd.csv";
/// The directory of the frame files (`frame_<acceptance>.vtu`).
pub const FRAMES_DIR: &str = "frames";
/// The ParaView collection of the frames, with their times (h).
pub const PVD: &str = "tissue.pvd";
/// One row per cell per frame (`crate::cells_table`).
pub const CELLS_CSV: &str = "cells.csv";
