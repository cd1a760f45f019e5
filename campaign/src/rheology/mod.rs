//! Compression rheology campaigns: the paper's Table 3 (ten compression
//! scenarios × replicates, Maxwell fits, mean ± sd beside the paper) and the
//! strain-rate sweep of Figure 3 C–E (μ, η and τ_r against ε̇).
//!
//! Each run is an ordinary run directory written by [`crate::output::run`];
//! its `timeseries.csv` columns `acceptances` (Iter) and `energy_change`
//! (ε, from the `compression` observer) are fitted with
//! [`tessera_fit::fit_all`] after converting ε to pN·nm with
//! [`PN_NM_PER_EPSILON`]. Runs go in parallel on all cores (rayon); each
//! run is deterministic, so the campaign is too.
//!
//! This module does no printing: progress goes through a callback and the
//! results come back as values; the CLI writes and prints.

use crate::output::{self, RunError};
use crate::scenario::{self, ScenarioError};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use tessera_fit::{FitOptions, ModelFit};

/// pN·nm per ε. The energy unit is fixed by `k = 1 ε/µm²` ≙ the paper's
/// baseline 200 Pa over the paper's characteristic length `L = 10 µm`:
/// `200 Pa · 10 µm = 2 pN/nm`, so `1 ε/µm² = 2 pN/nm` and
/// `1 ε = 2 pN/nm · (10³ nm)² = 2 × 10⁶ pN·nm` (book, "Units").
pub const PN_NM_PER_EPSILON: f64 = 2.0e6;

/// The rules in the paper's column order.
pub const RULES: [&str; 5] = ["area", "perimeter", "random", "shape", "none"];

/// One of the paper's Table 3 entries: mean and sd.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PaperValue {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub sd: f64,
}

const fn pv(mean: f64, sd: f64) -> PaperValue {
    PaperValue { mean, sd }
}

/// The paper's Table 3: `[stiffness][rule] = (μ pN/nm, η nN·Iter/nm, τ_r Iter)`,
/// stiffness 0 = baseline (200 Pa), 1 = half (100 Pa), rules in [`RULES`] order.
/// The paper labels η "µN·Iter/nm", but its τ_r = η/μ holds only with
/// nN·Iter/nm (area: 14.4 nN·Iter/nm / 13.5 pN/nm = 1067 Iter against 1130),
/// so we read the values as nN·Iter/nm.
pub const PAPER_TABLE3: [[[PaperValue; 3]; 5]; 2] = [
    [
        [pv(13.5, 4.0), pv(14.4, 2.0), pv(1130.0, 213.0)],
        [pv(264.8, 53.4), pv(79.2, 8.7), pv(306.0, 32.0)],
        [pv(1.1, 0.3), pv(21.6, 2.1), pv(19798.0, 3977.0)],
        [pv(1.5, 0.0), pv(30.7, 1.2), pv(20188.0, 1139.0)],
        [pv(1.0, 0.0), pv(18.0, 0.2), pv(17705.0, 188.0)],
    ],
    [
        [pv(9.6, 2.9), pv(11.9, 1.4), pv(1310.0, 214.0)],
        [pv(214.9, 32.2), pv(73.4, 7.5), pv(344.0, 17.0)],
        [pv(1.0, 0.0), pv(19.7, 1.0), pv(19091.0, 1194.0)],
        [pv(1.3, 0.2), pv(33.3, 2.5), pv(25521.0, 4893.0)],
        [pv(0.9, 0.0), pv(18.2, 0.3), pv(19483.0, 510.0)],
    ],
];

/// Errors of a campaign.
#[derive(Debug, thiserror::Error)]
pub enum RheologyError {
    /// A scenario could not be loaded.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A run failed.
    #[error("{scenario} (seed {seed}): {source}")]
    Run {
        /// Scenario name.
        scenario: String,
        /// Seed.
        seed: u64,
        /// What went wrong.
        source: RunError,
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

fn load(spec: &RunSpec) -> Result<scenario::Loaded, ScenarioError> {
    let text = std::fs::read_to_string(&spec.scenario).map_err(|source| ScenarioError::Read {
        path: spec.scenario.clone(),
        source,
    })?;
    let base = spec.scenario.parent().unwrap_or(Path::new("."));
    let registry = tessera_plugins::builtin_registry();
    scenario::load_str_edited(&text, &spec.scenario, base, &registry, |sc| {
        sc.seed = spec.seed;
        if let Some(r) = spec.rate {
            sc.boundary.params.0.insert("rate".into(), r);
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
        if let Err(e) = load(spec) {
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
    let cols =
        crate::fit_cmd::read_csv_columns(&spec.out.join("timeseries.csv"), "acceptances", "energy_change")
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

/// Run one compression and fit it. `force` lets it overwrite its directory;
/// `reuse` fits a finished run directory (one with `summary.json`) again
/// instead of running it.
pub fn run_and_fit(
    spec: &RunSpec,
    force: bool,
    reuse: bool,
    opts: &FitOptions,
) -> Result<RunFit, RheologyError> {
    let loaded = load(spec)?;
    let name = loaded.resolved.name.clone();
    let rate = loaded
        .resolved
        .boundary
        .params
        .0
        .get("rate")
        .copied()
        .unwrap_or(f64::NAN);
    if reuse && spec.out.join("summary.json").is_file() {
        return fit_run(spec, rate, opts);
    }
    output::run(loaded, &spec.out, force, |_| true).map_err(|source| RheologyError::Run {
        scenario: name,
        seed: spec.seed,
        source,
    })?;
    fit_run(spec, rate, opts)
}

/// Run every spec in parallel; `progress(done, total)` after each.
pub fn run_all<F: Fn(usize, usize) + Sync>(
    specs: &[RunSpec],
    force: bool,
    reuse: bool,
    opts: &FitOptions,
    progress: F,
) -> Vec<Result<RunFit, RheologyError>> {
    let done = AtomicUsize::new(0);
    specs
        .par_iter()
        .map(|s| {
            let r = run_and_fit(s, force, reuse, opts);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, specs.len());
            r
        })
        .collect()
}

/// The scenario file of `rule` at baseline (`half = false`) or half stiffness.
pub fn compression_scenario(dir: &Path, rule: &str, half: bool) -> PathBuf {
    dir.join(if half {
        format!("compression_{rule}_half.ron")
    } else {
        format!("compression_{rule}.ron")
    })
}

/// The runs of Table 3: both stiffnesses × five rules × `replicates` seeds
/// (1, 2, …), into `out/runs/<scenario>_s<seed>`. `acceptances` shortens the
/// runs (for `--quick`).
pub fn table3_specs(scenarios: &Path, out: &Path, replicates: u64, acceptances: Option<u64>) -> Vec<RunSpec> {
    let mut specs = Vec::new();
    for half in [false, true] {
        for rule in RULES {
            for seed in 1..=replicates {
                let scenario = compression_scenario(scenarios, rule, half);
                let stem = scenario
                    .file_stem()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned();
                specs.push(RunSpec {
                    out: out.join("runs").join(format!("{stem}_s{seed}")),
                    scenario,
                    seed,
                    rate: None,
                    acceptances,
                    sample_every: None,
                });
            }
        }
    }
    specs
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

/// One cell group of our Table 3: one rule at one stiffness.
#[derive(Clone, Debug, Serialize)]
pub struct Table3Entry {
    /// Rule.
    pub rule: String,
    /// Half stiffness (100 Pa) or baseline (200 Pa).
    pub half: bool,
    /// Replicates fitted.
    pub replicates: usize,
    /// μ (pN/nm): mean, sd.
    pub mu: (f64, f64),
    /// η (nN·Iter/nm): mean, sd.
    pub eta: (f64, f64),
    /// τ_r (Iter): mean, sd.
    pub tau_r: (f64, f64),
    /// Replicates whose Maxwell fit passed the acceptance test.
    pub maxwell_accepted: usize,
    /// Mean adjusted R² of the Maxwell fits.
    pub adj_r2: f64,
    /// For each Table 2 model, the replicates in which it passed.
    pub accepted_by_model: [usize; 5],
    /// The paper's (μ, η, τ_r).
    pub paper: [PaperValue; 3],
}

/// Group the fits of [`table3_specs`] runs by stiffness and rule.
pub fn table3(fits: &[RunFit], scenarios: &Path) -> Vec<Table3Entry> {
    let mut out = Vec::new();
    for (h, half) in [false, true].into_iter().enumerate() {
        for (r, rule) in RULES.iter().enumerate() {
            let path = compression_scenario(scenarios, rule, half);
            let group: Vec<&RunFit> = fits.iter().filter(|f| f.spec.scenario == path).collect();
            let col = |g: fn(&RunFit) -> f64| mean_sd(&group.iter().map(|f| g(f)).collect::<Vec<_>>());
            let mut by_model = [0usize; 5];
            for f in &group {
                for &m in &f.accepted_models {
                    by_model[usize::from(m - 1)] += 1;
                }
            }
            out.push(Table3Entry {
                rule: rule.to_string(),
                half,
                replicates: group.len(),
                mu: col(|f| f.mu),
                eta: col(|f| f.eta),
                tau_r: col(|f| f.tau_r),
                maxwell_accepted: group.iter().filter(|f| f.maxwell_accepted).count(),
                adj_r2: col(|f| f.adj_r2).0,
                accepted_by_model: by_model,
                paper: PAPER_TABLE3[h][r],
            });
        }
    }
    out
}

fn pm(v: (f64, f64)) -> String {
    use crate::plots::fmt_sig;
    format!("{} ± {}", fmt_sig(v.0, 3), fmt_sig(v.1, 2))
}

/// Table 3 as Markdown: ours and the paper's side by side.
pub fn table3_markdown(entries: &[Table3Entry]) -> String {
    let mut s = String::new();
    for half in [false, true] {
        s.push_str(if half {
            "\n### Half stiffness (100 Pa, k = 0.5 ε/µm²)\n\n"
        } else {
            "\n### Baseline stiffness (200 Pa, k = 1 ε/µm²)\n\n"
        });
        s.push_str("| rule | μ ours (pN/nm) | μ paper | η ours (nN·Iter/nm) | η paper | τ_r ours (Iter) | τ_r paper | Maxwell accepted | adj. R² | models accepted (1–5) |\n");
        s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
        for e in entries.iter().filter(|e| e.half == half) {
            let paper = |k: usize| pm((e.paper[k].mean, e.paper[k].sd));
            let models: Vec<String> = e.accepted_by_model.iter().map(|c| c.to_string()).collect();
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} | {}/{} | {} | {} |\n",
                e.rule,
                pm(e.mu),
                paper(0),
                pm(e.eta),
                paper(1),
                pm(e.tau_r),
                paper(2),
                e.maxwell_accepted,
                e.replicates,
                crate::plots::fmt_sig(e.adj_r2, 3),
                models.join(" / ")
            ));
        }
    }
    s
}

/// The paper's strain rates for the sweep (nm/Iter), 0.1–40.
pub const SWEEP_RATES: [f64; 9] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 40.0];

/// Wall travel of a sweep run (µm) and the cap on its length (Iter): a run
/// lasts `travel / ε̇`, at most `cap` Iter (the slowest rates travel less).
pub const SWEEP_TRAVEL_UM: f64 = 100.0;
/// See [`SWEEP_TRAVEL_UM`].
pub const SWEEP_CAP_ITER: u64 = 200_000;

/// Sweep runs: every rule at baseline stiffness at every rate, seeds 1..=replicates.
pub fn sweep_specs(scenarios: &Path, out: &Path, rates: &[f64], replicates: u64, scale: f64) -> Vec<RunSpec> {
    let mut specs = Vec::new();
    for rule in RULES {
        for &rate in rates {
            let acc = ((SWEEP_TRAVEL_UM * 1e3 / rate).round() as u64).min(SWEEP_CAP_ITER);
            let acc = ((acc as f64 * scale).round() as u64).max(200);
            for seed in 1..=replicates {
                specs.push(RunSpec {
                    scenario: compression_scenario(scenarios, rule, false),
                    seed,
                    rate: Some(rate),
                    acceptances: Some(acc),
                    // ~3 proposals per acceptance under compression: ~300 rows.
                    sample_every: Some((acc / 100).max(10)),
                    out: out.join("runs").join(format!("{rule}_rate{rate}_s{seed}")),
                });
            }
        }
    }
    specs
}

/// One point of the sweep curves.
#[derive(Clone, Debug, Serialize)]
pub struct SweepPoint {
    /// Rule.
    pub rule: String,
    /// ε̇ (nm/Iter).
    pub rate: f64,
    /// μ (pN/nm): mean, sd over the replicates whose Maxwell fit passed.
    pub mu: (f64, f64),
    /// η (nN·Iter/nm): mean, sd.
    pub eta: (f64, f64),
    /// τ_r (Iter): mean, sd.
    pub tau_r: (f64, f64),
    /// Replicates whose Maxwell fit passed.
    pub accepted: usize,
    /// Replicates.
    pub replicates: usize,
}

/// Group sweep fits by rule and rate.
pub fn sweep_points(fits: &[RunFit], rates: &[f64]) -> Vec<SweepPoint> {
    let mut out = Vec::new();
    for rule in RULES {
        for &rate in rates {
            let g: Vec<&RunFit> = fits
                .iter()
                .filter(|f| f.rate == rate && f.spec.scenario.ends_with(format!("compression_{rule}.ron")))
                .collect();
            // Means over the replicates whose Maxwell fit passed the
            // acceptance test; NaN (no point on the chart) if none did.
            let ok: Vec<&RunFit> = g.iter().copied().filter(|f| f.maxwell_accepted).collect();
            let col = |get: fn(&RunFit) -> f64| mean_sd(&ok.iter().map(|f| get(f)).collect::<Vec<_>>());
            out.push(SweepPoint {
                rule: rule.to_string(),
                rate,
                mu: col(|f| f.mu),
                eta: col(|f| f.eta),
                tau_r: col(|f| f.tau_r),
                accepted: ok.len(),
                replicates: g.len(),
            });
        }
    }
    out
}

/// The three log-log charts of Figure 3 C–E: (file name, SVG).
pub fn sweep_charts(points: &[SweepPoint]) -> Vec<(&'static str, String)> {
    use crate::plots::{Chart, Series, PALETTE};
    type Quantity = (&'static str, &'static str, &'static str, fn(&SweepPoint) -> f64);
    let quantities: [Quantity; 3] = [
        (
            "sweep_mu.svg",
            "Stiffness μ against strain rate (Fig. 3C)",
            "μ (pN/nm)",
            |p| p.mu.0,
        ),
        (
            "sweep_eta.svg",
            "Viscosity η against strain rate (Fig. 3D)",
            "η (nN·Iter/nm)",
            |p| p.eta.0,
        ),
        (
            "sweep_tau.svg",
            "Relaxation time τ_r = η/μ against strain rate (Fig. 3E)",
            "τ_r (Iter)",
            |p| p.tau_r.0,
        ),
    ];
    quantities
        .iter()
        .map(|&(file, title, y_label, get)| {
            let series = RULES
                .iter()
                .enumerate()
                .map(|(k, rule)| {
                    let pts: Vec<(f64, f64)> = points
                        .iter()
                        .filter(|p| p.rule == *rule)
                        .map(|p| (p.rate, get(p)))
                        .filter(|&(_, v)| v.is_finite() && v > 0.0)
                        .collect();
                    Series::line(*rule, PALETTE[k % PALETTE.len()], pts).with_markers()
                })
                .collect();
            let chart = Chart::log_log(
                title,
                "Maxwell fits of the energy trace that pass the acceptance test; mean over replicates",
                "strain rate ε̇ (nm/Iter)",
                y_label,
                series,
            );
            (file, chart.render())
        })
        .collect()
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
    fn paper_table_is_consistent_with_tau_equals_eta_over_mu_in_nn() {
        // The reason we read η in nN·Iter/nm: τ_r ≈ η/μ for every entry whose
        // μ has more than one significant digit, within the spread the paper
        // gives (mean of ratios ≠ ratio of means; allow a factor 1.6).
        for table in PAPER_TABLE3 {
            for [mu, eta, tau] in table {
                if mu.mean < 5.0 {
                    continue; // 1.0, 1.1, 1.5: one significant digit
                }
                let ratio = eta.mean * 1e3 / mu.mean / tau.mean;
                assert!(
                    (1.0 / 1.6..1.6).contains(&ratio),
                    "{mu:?} {eta:?} {tau:?}: {ratio}"
                );
            }
        }
    }

    #[test]
    fn energy_unit_matches_the_200_pa_reading() {
        // k = 1 ε/µm² must be 200 Pa at L = 10 µm: k [pN/nm] = ε/µm² in pN·nm / nm².
        let k_pn_per_nm = PN_NM_PER_EPSILON / 1e6;
        let pa = k_pn_per_nm * 1e-3 / 10e-6;
        assert!((pa - 200.0).abs() < 1e-9);
    }

    #[test]
    fn sweep_runs_travel_100_um_or_stop_at_the_cap() {
        let specs = sweep_specs(Path::new("s"), Path::new("o"), &[0.1, 2.0, 40.0], 1, 1.0);
        let acc: Vec<u64> = specs.iter().take(3).map(|s| s.acceptances.unwrap()).collect();
        assert_eq!(acc, vec![200_000, 50_000, 2_500]);
    }
}
