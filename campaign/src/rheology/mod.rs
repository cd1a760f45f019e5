//! Compression rheology campaigns: the paper's Table 3 (ten compression
//! scenarios × replicates, Maxwell fits, mean ± sd beside the paper) and the
//! strain-rate sweep of Figure 3 C–E (μ, η and τ_r against ε̇).
//!
//! Each run is an ordinary run directory written by [`tessera_runner::run`];
//! its `timeseries.csv` columns `acceptances` (Iter) and `energy_change`
//! (ε, from the `compression` observer) are fitted with
//! [`tessera_fit::fit_all`] after converting ε to pN·nm with
//! [`PN_NM_PER_EPSILON`]. Runs go in parallel on all cores (rayon); each
//! run is deterministic, so the campaign is too.
//!
//! This module does no printing: progress goes through a callback and the
//! results come back as values and files (`write_table3`, `write_sweep`).

mod sweep;
mod table3;

pub use sweep::{
    sweep_charts, sweep_points, sweep_specs, write_sweep, SweepPoint, SWEEP_CAP_ITER, SWEEP_RATES,
    SWEEP_TRAVEL_UM,
};
pub use table3::{
    compression_scenario, table3, table3_markdown, table3_specs, write_table3, PaperValue, Table3Entry,
    PAPER_TABLE3,
};

use crate::one_run::RunStatus;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use tessera_fit::{FitOptions, ModelFit};
use tessera_runner::Interrupt;
use tessera_scenario::{self as scenario, ScenarioError};

/// pN·nm per ε. The energy unit is fixed by `k = 1 ε/µm²` ≙ the paper's
/// baseline 200 Pa over the paper's characteristic length `L = 10 µm`:
/// `200 Pa · 10 µm = 2 pN/nm`, so `1 ε/µm² = 2 pN/nm` and
/// `1 ε = 2 pN/nm · (10³ nm)² = 2 × 10⁶ pN·nm` (book, "Units").
pub const PN_NM_PER_EPSILON: f64 = 2.0e6;

/// The rules in the paper's column order.
pub const RULES: [&str; 5] = ["area", "perimeter", "random", "shape", "none"];

/// Errors of a campaign.
#[derive(Debug, thiserror::Error)]
pub enum RheologyError {
    /// A scenario could not be loaded.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A run failed.
    #[error("{scenario} (seed {seed}): {message}")]
    Run {
        /// Scenario name.
        scenario: String,
        /// Seed.
        seed: u64,
        /// What went wrong.
        message: String,
    },
    /// An [`Interrupt`] stopped the run with a checkpoint, or came before it
    /// started; running the campaign again with `reuse` continues it.
    #[error("{} (seed {seed}): interrupted; its directory keeps its checkpoint", dir.display())]
    Interrupted {
        /// The run directory.
        dir: PathBuf,
        /// Seed.
        seed: u64,
    },
    /// A run's time series could not be read or fitted.
    #[error("{dir}: {message}")]
    Trace {
        /// Run directory.
        dir: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// One compression run of a campaign.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSpec {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Seed.
    pub seed: u64,
    /// Strain rate (nm/Iter) replacing the scenario's, if any.
    pub rate: Option<f64>,
    /// Accepted configurations replacing `stop.max_acceptances`, if any.
    pub acceptances: Option<u64>,
    /// Time-series row spacing replacing `output.sample_every`, if any.
    pub sample_every: Option<u64>,
    /// Multiplies `fate_cycle.cycle` (a reduced run's), if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cycle_scale: Option<f64>,
    /// Edits of the whole reproduction, applied first
    /// ([`crate::edits`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub edits: Vec<crate::edits::Edit>,
    /// Output directory.
    pub out: PathBuf,
}

/// The Maxwell (model 1) result of one run, and which models passed.
#[derive(Clone, Debug, Serialize)]
pub struct RunFit {
    /// The run.
    pub spec: RunSpec,
    /// Strain rate used (nm/Iter).
    pub rate: f64,
    /// Maxwell μ (pN/nm).
    pub mu: f64,
    /// Maxwell η (nN·Iter/nm).
    pub eta: f64,
    /// Maxwell τ_r (Iter).
    pub tau_r: f64,
    /// Maxwell adjusted R².
    pub adj_r2: f64,
    /// Whether the Maxwell fit passed the acceptance test.
    pub maxwell_accepted: bool,
    /// Table 2 numbers of the models that passed.
    pub accepted_models: Vec<u8>,
    /// Final strain of the run (the `compression` observer's `final_strain`).
    pub final_strain: f64,
    /// Cells at the end / at the start (the `population` observer's `final_rel`).
    pub final_rel_population: f64,
    /// All five fits.
    pub fits: Vec<ModelFit>,
}

/// `fits` as a campaign's files record them (`sweep.json`, `table3.json`):
/// each run directory (`spec.out`) relative to the campaign directory `out`
/// that holds the file, so the directory reads the same wherever it is moved
/// or copied. A reader joins the path to the file's directory, which also
/// resolves the absolute paths that files written before held. A run
/// outside `out` keeps its path.
pub(crate) fn recorded_fits(out: &Path, fits: &[RunFit]) -> Vec<RunFit> {
    fits.iter()
        .cloned()
        .map(|mut f| {
            if let Ok(rel) = f.spec.out.strip_prefix(out) {
                f.spec.out = rel.to_path_buf();
            }
            f
        })
        .collect()
}

/// The resolved scenario of `spec`, as [`run_and_fit`] runs it: the scenario
/// with the edits, the scaled fate cycle, the seed, the rate, the length and
/// the sampling of the spec.
pub fn load_spec(spec: &RunSpec) -> Result<scenario::Loaded, ScenarioError> {
    let text = scenario::read_text(&spec.scenario)?;
    let base = spec.scenario.parent().unwrap_or(Path::new("."));
    let registry = tessera_plugins::builtin_registry();
    scenario::load_str_edited(&text, &spec.scenario, base, &registry, |sc| {
        // A value a scenario refuses was reported before any run (the
        // reproduction checks its edits over the whole set).
        let _ = crate::edits::apply(sc, &spec.edits, &registry);
        if let Some(f) = spec.cycle_scale {
            sc.fate_cycle.cycle = ((sc.fate_cycle.cycle as f64 * f).round() as u64).max(1);
        }
        sc.seed = spec.seed;
        if let Some(r) = spec.rate {
            sc.boundary.params.set_number("rate", r);
        }
        if let Some(a) = spec.acceptances {
            sc.stop.max_acceptances = Some(a);
        }
        if let Some(s) = spec.sample_every {
            sc.output.sample_every = s;
        }
        sc.output.pictures = false;
    })
}

/// Loads the scenario of every spec (once per file, with the first spec's
/// edits) without running anything: every problem a campaign would meet
/// at the start of its runs, found before it starts.
pub fn check_specs(specs: &[RunSpec]) -> Vec<ScenarioError> {
    let mut seen: Vec<&Path> = Vec::new();
    let mut errors = Vec::new();
    for spec in specs {
        if seen.contains(&spec.scenario.as_path()) {
            continue;
        }
        seen.push(&spec.scenario);
        if let Err(e) = load_spec(spec) {
            errors.push(e);
        }
    }
    errors
}

/// Fit the energy trace of a finished compression run directory.
pub fn fit_run(spec: &RunSpec, rate: f64, opts: &FitOptions) -> Result<RunFit, RheologyError> {
    let err = |message: String| RheologyError::Trace {
        dir: spec.out.clone(),
        message,
    };
    let cols = tessera_report::fit_report::read_csv_columns(
        &spec.out.join("timeseries.csv"),
        "acceptances",
        "energy_change",
    )
    .map_err(|e| err(e.to_string()))?;
    // Keep one row per acceptance count (rows between acceptances repeat x).
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for (&t, &e) in cols.x.iter().zip(&cols.y) {
        if x.last().is_none_or(|&last| t > last) {
            x.push(t);
            y.push(e * PN_NM_PER_EPSILON);
        }
    }
    let summary: serde_json::Value = std::fs::read_to_string(spec.out.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .ok_or_else(|| err("cannot read summary.json".into()))?;
    let observed =
        |observer: &str, key: &str| summary["observers"][observer][key].as_f64().unwrap_or(f64::NAN);
    let fits = tessera_fit::fit_all(&x, &y, rate, opts).map_err(|e| err(e.to_string()))?;
    let maxwell = fits
        .iter()
        .find(|f| f.model == 1)
        .ok_or_else(|| err("no Maxwell fit".into()))?;
    let value = |name: &str| maxwell.param(name).map_or(f64::NAN, |p| p.value());
    Ok(RunFit {
        spec: spec.clone(),
        rate,
        mu: value("mu"),
        eta: value("eta") * 1e-3,
        tau_r: maxwell.tau_r.value,
        adj_r2: maxwell.adj_r2,
        maxwell_accepted: maxwell.accepted,
        accepted_models: fits.iter().filter(|f| f.accepted).map(|f| f.model).collect(),
        final_strain: observed("compression", "final_strain"),
        final_rel_population: observed("population", "final_rel"),
        fits,
    })
}

/// Run one compression and fit it, in its directory, through the campaigns'
/// executor ([`crate::one_run::make`] with `make`): `make.reuse` fits a
/// finished run of the same scenario again instead of running it; an
/// interrupted run is resumed from its checkpoint; `make.interrupt` stops it
/// with one; `make.relaxations` shares its relaxation stage.
pub fn run_and_fit(
    spec: &RunSpec,
    make: &crate::one_run::MakeOptions,
    opts: &FitOptions,
) -> Result<RunFit, RheologyError> {
    let loaded = load_spec(spec)?;
    let name = loaded.resolved.name.clone();
    let rate = loaded.resolved.boundary.params.number("rate").unwrap_or(f64::NAN);
    match crate::one_run::make(loaded, &spec.out, make) {
        RunStatus::Failed(message) => Err(RheologyError::Run {
            scenario: name,
            seed: spec.seed,
            message,
        }),
        RunStatus::Interrupted => Err(RheologyError::Interrupted {
            dir: spec.out.clone(),
            seed: spec.seed,
        }),
        RunStatus::Ran | RunStatus::Resumed | RunStatus::Reused => fit_run(spec, rate, opts),
    }
}

/// The runs of `specs` for a batch system ([`crate::slurm::campaign_tasks`]):
/// each one's resolved scenario and run directory; or every problem.
pub fn planned_runs(specs: &[RunSpec]) -> Result<Vec<crate::slurm::PlannedRun>, Vec<ScenarioError>> {
    let mut runs = Vec::with_capacity(specs.len());
    let mut errors = Vec::new();
    for spec in specs {
        match load_spec(spec) {
            Ok(loaded) => runs.push(crate::slurm::PlannedRun {
                dir: spec.out.clone(),
                cost: loaded
                    .run_config
                    .max_acceptances
                    .unwrap_or(loaded.run_config.max_iterations) as f64,
                loaded,
            }),
            Err(e) => errors.push(e),
        }
    }
    if errors.is_empty() {
        Ok(runs)
    } else {
        Err(errors)
    }
}

/// Run every spec in parallel; `progress(done, total)` after each.
pub fn run_all<F: Fn(usize, usize) + Sync>(
    specs: &[RunSpec],
    reuse: bool,
    interrupt: &Interrupt,
    opts: &FitOptions,
    progress: F,
) -> Vec<Result<RunFit, RheologyError>> {
    let done = AtomicUsize::new(0);
    let make = crate::one_run::MakeOptions {
        reuse,
        interrupt: interrupt.clone(),
        relaxations: None,
    };
    specs
        .par_iter()
        .map(|s| {
            let r = run_and_fit(s, &make, opts);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, specs.len());
            r
        })
        .collect()
}

/// Mean and sample standard deviation (sd 0 for one value, NaN for none).
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_sd_of_known_values() {
        assert_eq!(mean_sd(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).0, 5.0);
        // Sample sd of that set: sqrt(32/7).
        assert!(
            (mean_sd(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).1 - (32.0f64 / 7.0).sqrt()).abs() < 1e-12
        );
        assert_eq!(mean_sd(&[3.0]), (3.0, 0.0));
        assert!(mean_sd(&[]).0.is_nan());
    }

    #[test]
    fn energy_unit_matches_the_200_pa_reading() {
        // k = 1 ε/µm² must be 200 Pa at L = 10 µm: k [pN/nm] = ε/µm² in pN·nm / nm².
        let k_pn_per_nm = PN_NM_PER_EPSILON / 1e6;
        let pa = k_pn_per_nm * 1e-3 / 10e-6;
        assert!((pa - 200.0).abs() < 1e-9);
    }
}
