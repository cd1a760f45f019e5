//! The run loop: iterate the engine, sample observers, decide when to stop.
//!
//! The loop reports through a [`RunSink`]; the CLI's sink writes CSV rows
//! and drives the progress bar, a test's sink collects rows in memory.

use crate::engine::{Engine, Stats};
use crate::observer::{Observer, ObserverContext};

/// The paper's stopping rule for the initial optimisation: stop when the
/// energy changed by less than `rel_change` (relative) over `window` iterations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence {
    /// Iterations between comparisons.
    pub window: u64,
    /// Relative change threshold, e.g. 0.005 for 0.5%.
    pub rel_change: f64,
}

/// When to stop and how often to sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunConfig {
    /// Hard cap on iterations (proposals) in this call.
    pub max_iterations: u64,
    /// Stop once this many configurations have been accepted in total (the paper's time axis).
    pub max_acceptances: Option<u64>,
    /// Optional convergence test.
    pub convergence: Option<Convergence>,
    /// Iterations between time-series samples (≥ 1).
    pub sample_every: u64,
}

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// `max_iterations` reached.
    MaxIterations,
    /// `max_acceptances` reached.
    MaxAcceptances,
    /// The convergence test passed.
    Converged,
    /// The sink asked to stop.
    Cancelled,
    /// The population left the fate cycle's band (it exploded or died out).
    PopulationOutOfBand,
    /// A plugin failed: a fate rule returned probabilities outside `[0, 1]`
    /// (or `NaN`), or an energy term, rule or observer reported a failure (e.g.
    /// a panic caught at a dynamic-library boundary). The state is the last
    /// consistent one; [`RunReport::failure`] says what happened.
    PluginFailed,
}

impl StopReason {
    /// Stable snake_case name for summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::MaxIterations => "max_iterations",
            StopReason::MaxAcceptances => "max_acceptances",
            StopReason::Converged => "converged",
            StopReason::Cancelled => "cancelled",
            StopReason::PopulationOutOfBand => "population_out_of_band",
            StopReason::PluginFailed => "plugin_failed",
        }
    }
}

/// One time-series sample of the engine's own quantities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Iterations so far.
    pub iteration: u64,
    /// Accepted configurations so far.
    pub acceptances: u64,
    /// Physical time (hours).
    pub hours: f64,
    /// Total energy (ε).
    pub energy: f64,
    /// Number of cells.
    pub n_cells: usize,
    /// Accepted / proposed since the previous sample.
    pub acceptance_ratio: f64,
    /// All counters so far.
    pub stats: Stats,
}

/// Names of the engine's own time-series columns, in [`Sample`] order.
pub const SAMPLE_COLUMNS: &[&str] = &[
    "iteration",
    "acceptances",
    "hours",
    "energy",
    "n_cells",
    "acceptance_ratio",
    "rejected_outside",
];

impl Sample {
    /// Values in [`SAMPLE_COLUMNS`] order.
    pub fn values(&self) -> [f64; 7] {
        [
            self.iteration as f64,
            self.acceptances as f64,
            self.hours,
            self.energy,
            self.n_cells as f64,
            self.acceptance_ratio,
            self.stats.rejected_outside as f64,
        ]
    }
}

/// Where the run loop reports.
pub trait RunSink {
    /// Error type of the sink (e.g. IO).
    type Error;
    /// A sample: the engine's values and the observers' values, in column order.
    fn sample(&mut self, sample: &Sample, observed: &[f64]) -> Result<(), Self::Error>;
    /// Progress; return `false` to stop the run. Called every `sample_every` iterations.
    fn progress(&mut self, _iteration: u64) -> bool {
        true
    }
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// Why it stopped.
    pub reason: StopReason,
    /// Iterations made in this call.
    pub iterations: u64,
    /// What failed, when `reason` is [`StopReason::PluginFailed`].
    pub failure: Option<String>,
}

fn observer_failure(observers: &[Box<dyn Observer>]) -> Option<String> {
    observers.iter().find_map(|o| o.failure())
}

/// Column names contributed by the observers, in order.
pub fn observer_columns(observers: &[Box<dyn Observer>]) -> Vec<String> {
    observers.iter().flat_map(|o| o.columns()).collect()
}

fn emit<S: RunSink>(
    engine: &Engine,
    observers: &mut [Box<dyn Observer>],
    last: &mut (u64, u64),
    buf: &mut Vec<f64>,
    sink: &mut S,
) -> Result<(), S::Error> {
    let st = *engine.stats();
    let dp = st.proposals - last.0;
    let da = st.accepted - last.1;
    *last = (st.proposals, st.accepted);
    let sample = Sample {
        iteration: st.proposals,
        acceptances: st.accepted,
        hours: engine.hours(),
        energy: engine.total_energy(),
        n_cells: engine.tessellation().len(),
        acceptance_ratio: if dp == 0 { f64::NAN } else { da as f64 / dp as f64 },
        stats: st,
    };
    buf.clear();
    let ctx = ObserverContext::new(engine);
    for o in observers.iter_mut() {
        o.sample(&ctx, buf);
    }
    sink.sample(&sample, buf)
}

/// Run the engine until a stop criterion holds. Samples at the start, every
/// `sample_every` iterations and at the end.
pub fn run<S: RunSink>(
    engine: &mut Engine,
    observers: &mut [Box<dyn Observer>],
    config: &RunConfig,
    sink: &mut S,
) -> Result<RunReport, S::Error> {
    let every = config.sample_every.max(1);
    let start = engine.stats().proposals;
    let mut last = (start, engine.stats().accepted);
    let mut buf = Vec::new();
    emit(engine, observers, &mut last, &mut buf, sink)?;
    let mut failure = observer_failure(observers);
    let mut reason = if failure.is_some() {
        StopReason::PluginFailed
    } else {
        StopReason::MaxIterations
    };
    let mut reference = engine.total_energy();
    let has_hooks = !observers.is_empty();
    let mut done = 0u64;
    let mut emitted_at = 0u64;
    while failure.is_none() && done < config.max_iterations {
        let outcome = engine.step();
        done += 1;
        failure = engine.failure();
        if failure.is_some() {
            reason = StopReason::PluginFailed;
            break;
        }
        if outcome == crate::engine::Outcome::Accepted {
            if has_hooks {
                let ctx = ObserverContext::new(engine);
                for o in observers.iter_mut() {
                    o.on_accept(&ctx);
                }
                failure = observer_failure(observers);
                if failure.is_some() {
                    reason = StopReason::PluginFailed;
                    break;
                }
            }
            if config
                .max_acceptances
                .is_some_and(|m| engine.stats().accepted >= m)
            {
                reason = StopReason::MaxAcceptances;
                break;
            }
            if !engine.population_in_band() {
                tracing::warn!(
                    n = engine.tessellation().len(),
                    start = engine.initial_population(),
                    "population left its band; stopping"
                );
                reason = StopReason::PopulationOutOfBand;
                break;
            }
        }
        if done.is_multiple_of(every) {
            emit(engine, observers, &mut last, &mut buf, sink)?;
            emitted_at = done;
            failure = observer_failure(observers);
            if failure.is_some() {
                reason = StopReason::PluginFailed;
                break;
            }
            if !sink.progress(start + done) {
                reason = StopReason::Cancelled;
                break;
            }
        }
        if let Some(c) = config.convergence {
            if c.window > 0 && done.is_multiple_of(c.window) {
                let e = engine.total_energy();
                if (e - reference).abs() < c.rel_change * reference.abs() {
                    reason = StopReason::Converged;
                    break;
                }
                reference = e;
            }
        }
    }
    if emitted_at != done {
        emit(engine, observers, &mut last, &mut buf, sink)?;
    }
    if let Some(msg) = &failure {
        tracing::error!("stopping: {msg}");
    }
    Ok(RunReport {
        reason,
        iterations: done,
        failure,
    })
}
