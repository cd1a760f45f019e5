//! The run proper: a loaded scenario turned into a ready engine
//! ([`prepare`]) and run from the start or from a checkpoint ([`execute`]),
//! then every end-of-run file.

use crate::frames::FrameWriter;
use crate::plugins::{check_colour, colour_values, records};
use crate::sink::{csv_header, RunDirSink};
use crate::table::reopen_cut;
use crate::{RunError, RunOutcome};
use std::fs::File;
use std::io::Write;
use std::path::Path;
use std::time::Instant;
use tessera_core::checkpoint::fnv1a;
use tessera_core::engine::Engine;
use tessera_core::observer::Observer;
use tessera_core::run::{observer_columns, LoopState, Sample, StopReason};
use tessera_report::files;
use tessera_report::out_dir::{io_err, remove_if_present, write_atomic};
use tessera_report::{run_plots, state_json, summarize};
use tessera_scenario::Loaded;

/// A loaded scenario turned into a ready engine.
pub(crate) struct Prepared {
    pub(crate) resolved: tessera_scenario::Scenario,
    pub(crate) resolved_text: String,
    pub(crate) engine: Engine,
    pub(crate) observers: Vec<Box<dyn Observer>>,
    pub(crate) observer_names: Vec<String>,
    pub(crate) run_config: tessera_core::run::RunConfig,
    pub(crate) fate_label: String,
    /// The scenario's library models (for `summary.json`).
    pub(crate) libraries: Vec<tessera_scenario::LibraryModel>,
    /// Libraries accepted as changed by resumes of this run (for `summary.json`).
    pub(crate) plugin_changes: Vec<tessera_report::summary::PluginChange>,
}

pub(crate) fn prepare(loaded: Loaded) -> Result<Prepared, RunError> {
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
        libraries,
        ..
    } = loaded;
    if let Some(name) = &resolved.output.colour {
        check_colour(name, &observers).map_err(RunError::Colour)?;
    }
    let mut engine = Engine::new(setup)?;
    tessera_scenario::attach_fate(&mut engine, fate, fate_is_none, fate_cycle, reference_means)?;
    Ok(Prepared {
        resolved_text: resolved.to_ron(),
        resolved,
        engine,
        observers,
        observer_names,
        run_config,
        fate_label,
        libraries,
        plugin_changes: Vec::new(),
    })
}

/// The run proper: from the start (`from = None`, writing the initial
/// picture and a fresh time series) or from a checkpoint's loop state and
/// time-series length; then every end-of-run file, and finally the removal
/// of the checkpoint and the resume file.
pub(crate) fn execute(
    prepared: Prepared,
    out_dir: &Path,
    from: Option<(LoopState, u64, u64)>,
    interrupt: &crate::Interrupt,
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
        libraries,
        plugin_changes,
    } = prepared;
    let pictures = resolved.output.pictures;
    let colour = resolved.output.colour.clone();
    let picture = |engine: &Engine, observers: &[Box<dyn Observer>], label: &str| {
        let values = colour
            .as_deref()
            .and_then(|c| colour_values(engine, observers, c));
        let colouring = colour
            .as_deref()
            .zip(values.as_deref())
            .map(|(name, values)| tessera_report::tissue::Colouring { name, values });
        tessera_report::tissue::render_coloured(engine, &resolved.name, label, colouring.as_ref())
    };
    let ts_path = out_dir.join(files::TIMESERIES);
    let frames = match resolved.output.frames {
        Some(every) => Some(FrameWriter::open(out_dir, every, from.as_ref().map(|f| f.2))?),
        None => None,
    };
    let (resume_state, csv) = match from {
        None => {
            if pictures {
                write_atomic(
                    &out_dir.join(files::INITIAL_SVG),
                    picture(&engine, &observers, "initial").as_bytes(),
                )?;
            }
            let mut csv = File::create(&ts_path).map_err(io_err(&ts_path))?;
            let header = csv_header(&observer_columns(&observers));
            csv.write_all(header.as_bytes()).map_err(io_err(&ts_path))?;
            (None, (csv, header.len() as u64))
        }
        Some((state, csv_len, _)) => {
            // Rows written after the checkpoint are made again, identically.
            let csv = reopen_cut(&ts_path, csv_len)?;
            (Some(state), (csv, csv_len))
        }
    };
    let (mut csv, csv_len) = csv;
    use std::io::Seek as _;
    csv.seek(std::io::SeekFrom::End(0)).map_err(io_err(&ts_path))?;
    let done_before = resume_state.map_or(0, |s| s.done);
    let mut sink = RunDirSink::new(
        out_dir,
        (files::TIMESERIES, files::CHECKPOINT),
        (csv, csv_len),
        &resolved.output,
        fnv1a(resolved_text.as_bytes()),
        interrupt,
        progress,
    )
    .with_frames(frames);
    let start = Instant::now();
    let report =
        tessera_core::run::run_from(&mut engine, &mut observers, &run_config, &mut sink, resume_state)?;
    let wall_time = start.elapsed();
    let checkpoint = sink.interrupt_saved;
    let checkpoints = sink.finish(&engine)?;
    if report.reason == StopReason::Interrupted {
        tracing::info!(iterations = report.iterations, checkpoint, "run interrupted");
        return Err(RunError::Interrupted {
            dir: out_dir.to_path_buf(),
            iterations: report.iterations,
            checkpoint,
        });
    }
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
    summary.plugins = records(&libraries);
    summary.plugin_changes = plugin_changes;
    if let Some(csv) = tessera_report::summary::take_msd_curves(&mut summary.observers) {
        write_atomic(&out_dir.join(files::MSD_CSV), csv.as_bytes())?;
    }
    let mut json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    json.push('\n');
    write_atomic(&out_dir.join(files::SUMMARY), json.as_bytes())?;
    write_atomic(&out_dir.join(files::FINAL_STATE), state_json(&engine).as_bytes())?;
    if pictures {
        write_atomic(
            &out_dir.join(files::FINAL_SVG),
            picture(&engine, &observers, "final").as_bytes(),
        )?;
    }
    for (name, svg) in run_plots::from_run_dir(out_dir) {
        write_atomic(&out_dir.join(name), svg.as_bytes())?;
    }
    if let Some(failure) = summary.failure.clone() {
        // Stopped by a plugin: the checkpoint stays, so that the run can go
        // on from it with a fixed library (`tessera resume --accept-changed-plugin`).
        crate::mark_stopped(out_dir, &failure, &summary.plugin_changes)?;
    } else {
        // Everything is written: the run no longer needs resuming.
        remove_if_present(&out_dir.join(files::CHECKPOINT))?;
        remove_if_present(&out_dir.join(files::RESUME))?;
    }
    Ok(RunOutcome {
        summary,
        iterations_this_call: report.iterations - done_before,
        report,
        wall_time,
        out_dir: out_dir.to_path_buf(),
    })
}
