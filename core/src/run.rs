//! The run loop: iterate the engine, sample observers, decide when to stop.
//!
//! The loop reports through a [`RunSink`]; the run directory's sink
//! (`tessera-runner`) writes CSV rows and reports progress, a test's sink
//! collects rows in memory.

pub use crate::checkpoint::LoopState;
use crate::checkpoint::{Checkpoint, CheckpointError, PluginState};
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
    /// Hard cap on iterations (proposals) of the run loop, counted from its start (a resumed run counts what it made before).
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
    /// The sink asked for an interruption ([`RunSink::interrupted`], e.g. on
    /// SIGTERM): the loop offered a checkpoint and stopped between two
    /// iterations, without a final sample. The run is not finished; it
    /// continues from that checkpoint as if it had never stopped.
    Interrupted,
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
            StopReason::Interrupted => "interrupted",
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
    /// Acceptances between checkpoints (`None`, the default: never). Asked once, at the start.
    fn checkpoint_every(&self) -> Option<u64> {
        None
    }
    /// Acceptances between frames (`None`, the default: no frames). Asked once, at the start.
    fn frame_every(&self) -> Option<u64> {
        None
    }
    /// A frame is due: the engine has made a multiple of
    /// [`RunSink::frame_every`] acceptances (or the run starts, at 0). Called
    /// before a checkpoint at the same acceptance, so the checkpoint's past
    /// includes the frame.
    fn frame(&mut self, _engine: &Engine) -> Result<(), Self::Error> {
        Ok(())
    }
    /// A checkpoint is due: the loop is between iterations and `state` is its
    /// own counters. The sink decides whether and how to save it (e.g.
    /// [`make_checkpoint`]). Samples already passed to [`RunSink::sample`]
    /// are part of the checkpointed past.
    fn checkpoint(
        &mut self,
        _engine: &Engine,
        _observers: &[Box<dyn Observer>],
        _state: &LoopState,
    ) -> Result<(), Self::Error> {
        Ok(())
    }
    /// Whether the run must stop now (the default: never). Asked after every
    /// iteration; when it says yes, the loop calls [`RunSink::checkpoint`]
    /// (whatever `checkpoint_every` says) and stops with
    /// [`StopReason::Interrupted`]. The answer must not depend on the run
    /// (it is the world's, e.g. a signal), so that a run that was
    /// interrupted and continued makes the same decisions as one that was not.
    fn interrupted(&self) -> bool {
        false
    }
}

/// Everything [`run_from`] needs to continue: the engine, every observer's state
/// and the loop's counters. `extra` is the caller's (e.g. file lengths).
pub fn make_checkpoint(
    engine: &Engine,
    observers: &[Box<dyn Observer>],
    state: &LoopState,
    extra: PluginState,
) -> Result<Checkpoint, CheckpointError> {
    let observers = observers
        .iter()
        .map(|o| o.save_state().map_err(CheckpointError::Plugin))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Checkpoint {
        run: *state,
        engine: engine.snapshot()?,
        observers,
        extra,
    })
}

/// Restore a checkpoint into an engine and observers freshly built from the
/// same scenario; returns the loop state to pass to [`run_from`].
pub fn restore_checkpoint(
    engine: &mut Engine,
    observers: &mut [Box<dyn Observer>],
    checkpoint: Checkpoint,
) -> Result<LoopState, CheckpointError> {
    if checkpoint.observers.len() != observers.len() {
        return Err(CheckpointError::Mismatch(format!(
            "{} observers in the checkpoint, {} in the scenario",
            checkpoint.observers.len(),
            observers.len()
        )));
    }
    engine.require(observer_needs(observers));
    engine.restore(checkpoint.engine)?;
    for (o, st) in observers.iter_mut().zip(&checkpoint.observers) {
        if let Some(st) = st {
            o.restore_state(st).map_err(CheckpointError::Plugin)?;
        }
    }
    Ok(checkpoint.run)
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// Why it stopped.
    pub reason: StopReason,
    /// Iterations made by the run loop since the run started (across resumes, see [`run_from`]).
    pub iterations: u64,
    /// What failed, when `reason` is [`StopReason::PluginFailed`].
    pub failure: Option<String>,
}

fn observer_failure(observers: &[Box<dyn Observer>]) -> Option<String> {
    observers.iter().find_map(|o| o.failure())
}

/// The union of the per-cell quantities the observers declare ([`Observer::needs`]).
pub fn observer_needs(observers: &[Box<dyn Observer>]) -> crate::quantity::Quantities {
    observers
        .iter()
        .fold(crate::quantity::Quantities::NONE, |q, o| q | o.needs())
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
    run_from(engine, observers, config, sink, None)
}

/// [`run`], or its continuation from a checkpoint's loop state (`resume`,
/// after [`restore_checkpoint`]): the continued run makes the same samples,
/// checkpoints and decisions as an uninterrupted one. `max_iterations`
/// counts from the original start.
pub fn run_from<S: RunSink>(
    engine: &mut Engine,
    observers: &mut [Box<dyn Observer>],
    config: &RunConfig,
    sink: &mut S,
    resume: Option<LoopState>,
) -> Result<RunReport, S::Error> {
    // Before the first sample: the observers' quantities must be maintained.
    engine.require(observer_needs(observers));
    tracing::debug!(
        optional = %engine.maintained().intersection(crate::quantity::Quantities::OPTIONAL),
        "optional per-cell quantities maintained in this run"
    );
    let every = config.sample_every.max(1);
    let checkpoint_every = sink.checkpoint_every().filter(|&n| n > 0);
    let frame_every = sink.frame_every().filter(|&n| n > 0);
    let mut buf = Vec::new();
    let mut st = match resume {
        Some(st) => st,
        None => {
            let mut st = LoopState {
                done: 0,
                last_sample: (engine.stats().proposals, engine.stats().accepted),
                emitted_at: 0,
                reference_energy: engine.total_energy(),
                start: engine.stats().proposals,
            };
            emit(engine, observers, &mut st.last_sample, &mut buf, sink)?;
            if frame_every.is_some() {
                sink.frame(engine)?;
            }
            st
        }
    };
    let mut failure = observer_failure(observers).or_else(|| engine.failure());
    let mut reason = if failure.is_some() {
        StopReason::PluginFailed
    } else {
        StopReason::MaxIterations
    };
    let has_hooks = !observers.is_empty();
    while failure.is_none() && st.done < config.max_iterations {
        let outcome = engine.step();
        st.done += 1;
        let done = st.done;
        failure = engine.failure();
        if failure.is_some() {
            reason = StopReason::PluginFailed;
            break;
        }
        let accepted = outcome == crate::engine::Outcome::Accepted;
        if accepted {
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
        }
        // After every proposal: a fate clock that counts proposals also
        // kills and divides on rejected ones.
        if !engine.population_in_band() {
            tracing::warn!(
                n = engine.tessellation().len(),
                start = engine.initial_population(),
                "population left its band; stopping"
            );
            reason = StopReason::PopulationOutOfBand;
            break;
        }
        if done.is_multiple_of(every) {
            emit(engine, observers, &mut st.last_sample, &mut buf, sink)?;
            st.emitted_at = done;
            failure = observer_failure(observers);
            if failure.is_some() {
                reason = StopReason::PluginFailed;
                break;
            }
            if !sink.progress(st.start + done) {
                reason = StopReason::Cancelled;
                break;
            }
        }
        if let Some(c) = config.convergence {
            if c.window > 0 && done.is_multiple_of(c.window) {
                let e = engine.total_energy();
                if (e - st.reference_energy).abs() < c.rel_change * st.reference_energy.abs() {
                    reason = StopReason::Converged;
                    break;
                }
                st.reference_energy = e;
            }
        }
        if accepted && frame_every.is_some_and(|n| engine.stats().accepted.is_multiple_of(n)) {
            sink.frame(engine)?;
        }
        if accepted
            && checkpoint_every.is_some_and(|n| engine.stats().accepted.is_multiple_of(n))
            && st.done < config.max_iterations
        {
            sink.checkpoint(engine, observers, &st)?;
        }
        if sink.interrupted() && st.done < config.max_iterations {
            sink.checkpoint(engine, observers, &st)?;
            reason = StopReason::Interrupted;
            break;
        }
    }
    if reason != StopReason::Interrupted && st.emitted_at != st.done {
        emit(engine, observers, &mut st.last_sample, &mut buf, sink)?;
    }
    if let Some(msg) = &failure {
        // The caller reports it (`RunReport::failure`); logged here only in detail.
        tracing::debug!("stopping: {msg}");
    }
    Ok(RunReport {
        reason,
        iterations: st.done,
        failure,
    })
}
