//! The relaxation stage of a run (`relaxation: Acceptances(n)`; the two
//! scenarios it splits a run into are `tessera_scenario::relaxation`'s).
//!
//! [`relax`] runs [`Scenario::relaxation_stage`] in the run directory: a
//! static boundary with the state file's domain ([`Held`]: no wall moves,
//! no channel beyond the state's box), no fate rule, no observers, and a
//! random stream of its own ([`RELAXATION_STREAM`] of the run's seed: the
//! protocol draws from stream 0 as a run without the option does, so its
//! bits are those of a run started from the relaxed state). Its samples go
//! to `relaxation.csv` (the engine's columns), its checkpoints to
//! `relaxation.checkpoint.bin`, and its end state to `relaxation.state.json`,
//! written last: a directory that has it is past the relaxation. [`protocol`]
//! then prepares the scenario started from that state.

use crate::execute::{prepare, Prepared};
use crate::sink::{csv_header, CheckpointExtra, RunDirSink};
use crate::table::reopen_cut;
use crate::{Interrupt, RunError};
use std::fs::File;
use std::io::{Seek as _, Write as _};
use std::path::{Path, PathBuf};
use tessera_core::boundary::Boundary;
use tessera_core::checkpoint::Checkpoint;
use tessera_core::engine::Engine;
use tessera_core::geometry::{Polygon, Vec2};
use tessera_core::observer::Observer;
use tessera_core::run::{restore_checkpoint, Sample, StopReason};
use tessera_report::files;
use tessera_report::out_dir::{io_err, remove_if_present, write_atomic};
use tessera_scenario::{Initial, Scenario};

/// The ChaCha stream of the run's seed that the relaxation draws from.
pub const RELAXATION_STREAM: u64 = 1;

/// A boundary held still: the start state's domain, closed walls, never updated.
struct Held {
    domain: Polygon,
}

impl Boundary for Held {
    fn initial_domain(&self) -> Polygon {
        self.domain.clone()
    }
}

fn stage_error(e: impl std::fmt::Display) -> RunError {
    RunError::Relaxation(e.to_string())
}

/// The start state's domain (the relaxation's walls).
fn state_domain(sc: &Scenario) -> Result<Polygon, RunError> {
    let Initial::FromState { path, .. } = &sc.initial else {
        return Err(stage_error("a relaxation needs `initial: FromState(...)`"));
    };
    let state = tessera_scenario::read_state(Path::new(path)).map_err(stage_error)?;
    let vertices: Vec<Vec2> = state.domain.iter().map(|&[x, y]| Vec2::new(x, y)).collect();
    Polygon::new(vertices).map_err(|e| stage_error(format!("{path}: the state's domain: {e}")))
}

/// Run the relaxation stage of `resolved` in `dir` (or continue it from its
/// checkpoint when `resume`; a directory past it is left as it is) and
/// return the path of the relaxed state. `digest` is the run's scenario
/// digest, which the stage's checkpoints carry.
pub(crate) fn relax(
    resolved: &Scenario,
    base_dir: &Path,
    digest: u64,
    dir: &Path,
    resume: bool,
    interrupt: &Interrupt,
    progress: impl FnMut(&Sample) -> bool,
) -> Result<PathBuf, RunError> {
    let state_path = dir.join(files::RELAXATION_STATE);
    let state_path = std::fs::canonicalize(dir)
        .map(|d| d.join(files::RELAXATION_STATE))
        .unwrap_or(state_path);
    if resume && state_path.is_file() {
        return Ok(state_path);
    }
    let stage = resolved
        .relaxation_stage()
        .ok_or_else(|| stage_error("the scenario has no relaxation"))?;
    run_stage(&stage, base_dir, digest, dir, resume, interrupt, progress)?;
    Ok(state_path)
}

/// The problems of resolving a stage, as one error.
pub(crate) fn resolve_stage(stage: &Scenario, base_dir: &Path) -> Result<tessera_scenario::Loaded, RunError> {
    stage
        .resolve(base_dir, &tessera_plugins::builtin_registry())
        .map_err(|p| stage_error(p.iter().map(|q| q.to_string()).collect::<Vec<_>>().join("; ")))
}

/// Run the relaxation stage `stage` (a [`Scenario::relaxation_stage`]) in
/// `dir`: `relaxation.csv`, its checkpoints (carrying `digest`) and, last,
/// `relaxation.state.json`; continued from its checkpoint when `resume`.
pub(crate) fn run_stage(
    stage: &Scenario,
    base_dir: &Path,
    digest: u64,
    dir: &Path,
    resume: bool,
    interrupt: &Interrupt,
    progress: impl FnMut(&Sample) -> bool,
) -> Result<(), RunError> {
    let state_path = dir.join(files::RELAXATION_STATE);
    let mut loaded = resolve_stage(stage, base_dir)?;
    loaded.setup.boundary = Box::new(Held {
        domain: state_domain(stage)?,
    });
    let mut rng = tessera_core::rng_from_seed(stage.seed);
    rng.set_stream(RELAXATION_STREAM);
    loaded.setup.rng = rng;
    let mut engine = Engine::new(loaded.setup)?;
    let mut observers: Vec<Box<dyn Observer>> = Vec::new();
    let csv_path = dir.join(files::RELAXATION_CSV);
    let cp_path = dir.join(files::RELAXATION_CHECKPOINT);
    let from = match std::fs::read(&cp_path) {
        Ok(bytes) if resume => {
            let bad = |e: String| RunError::Resume(format!("{}: {e}", cp_path.display()));
            let cp = Checkpoint::from_bytes(&bytes).map_err(|e| bad(e.to_string()))?;
            let extra = CheckpointExtra::decode(&cp.extra).map_err(|e| bad(e.to_string()))?;
            if extra.scenario_digest != digest {
                return Err(bad(format!(
                    "it belongs to another scenario than {}",
                    files::RESOLVED
                )));
            }
            let st = restore_checkpoint(&mut engine, &mut observers, cp).map_err(|e| bad(e.to_string()))?;
            tracing::info!(acceptances = engine.stats().accepted, "resuming the relaxation");
            Some((st, extra.csv_len))
        }
        Ok(_) => None,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(io_err(&cp_path)(e).into()),
    };
    let (resume_state, mut csv, csv_len) = match from {
        None => {
            let mut csv = File::create(&csv_path).map_err(io_err(&csv_path))?;
            let header = csv_header(&[]);
            csv.write_all(header.as_bytes()).map_err(io_err(&csv_path))?;
            (None, csv, header.len() as u64)
        }
        Some((st, len)) => (Some(st), reopen_cut(&csv_path, len)?, len),
    };
    csv.seek(std::io::SeekFrom::End(0)).map_err(io_err(&csv_path))?;
    let mut sink = RunDirSink::new(
        dir,
        (files::RELAXATION_CSV, files::RELAXATION_CHECKPOINT),
        (csv, csv_len),
        &stage.output,
        digest,
        interrupt,
        progress,
    );
    let report = tessera_core::run::run_from(
        &mut engine,
        &mut observers,
        &loaded.run_config,
        &mut sink,
        resume_state,
    )?;
    let checkpoint = sink.interrupt_saved;
    sink.finish(&engine)?;
    match report.reason {
        StopReason::Interrupted => {
            return Err(RunError::Interrupted {
                dir: dir.to_path_buf(),
                iterations: report.iterations,
                checkpoint,
            })
        }
        StopReason::PluginFailed => {
            return Err(stage_error(format!(
                "the relaxation stopped: {}",
                report.failure.unwrap_or_default()
            )))
        }
        StopReason::MaxIterations if stage.stop.max_acceptances.is_some() => tracing::warn!(
            acceptances = engine.stats().accepted,
            proposals = report.iterations,
            "the relaxation reached stop.max_iterations before its acceptances; the protocol starts from there"
        ),
        _ => {}
    }
    tracing::info!(
        acceptances = engine.stats().accepted,
        proposals = engine.stats().proposals,
        energy = engine.total_energy(),
        "relaxation finished"
    );
    write_atomic(&state_path, tessera_report::state_json(&engine).as_bytes())?;
    remove_if_present(&cp_path)?;
    Ok(())
}

/// The run's protocol after its relaxation: `prepared`'s scenario started
/// from `state`, keeping `prepared`'s resolved scenario (the one the run
/// directory records, whose digest its checkpoints carry).
pub(crate) fn protocol(prepared: Prepared, state: &Path, base_dir: &Path) -> Result<Prepared, RunError> {
    let sc = prepared.resolved.after_relaxation(state);
    let loaded = resolve_stage(&sc, base_dir)?;
    let mut p = prepare(loaded)?;
    p.resolved = prepared.resolved;
    p.resolved_text = prepared.resolved_text;
    p.plugin_changes = prepared.plugin_changes;
    Ok(p)
}
