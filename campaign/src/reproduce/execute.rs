//! Running one job: an ordinary run of a reduced shipped scenario, or a
//! compression run and its fit, and the measured values of its run
//! directory as they go into `report.json`.

use super::plan::{read_scenario, stem, Job, Work};
use super::{Config, RunRecord};
use crate::one_run::{MakeOptions, RunStatus};
use crate::rheology::{self, RunFit};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;
use tessera_fit::FitOptions;
use tessera_report::csv::Table;
use tessera_report::files;
use tessera_report::summary::observer_summaries;
use tessera_runner::RelaxationStore;
use tessera_scenario::Loaded;

fn flatten_summary(dir: &Path, values: &mut BTreeMap<String, f64>) -> Result<(), String> {
    let text = std::fs::read_to_string(dir.join(files::SUMMARY))
        .map_err(|e| format!("{}: {e}", dir.join(files::SUMMARY).display()))?;
    for (obs, kv) in observer_summaries(&text) {
        for (k, v) in kv.into_iter().filter(|(k, _)| !k.starts_with("curve.")) {
            values.insert(format!("{obs}.{k}"), v);
        }
    }
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    if let Some(a) = v["acceptances"].as_f64() {
        values.insert("acceptances".into(), a);
    }
    let ts = Table::parse(&std::fs::read_to_string(dir.join(files::TIMESERIES)).unwrap_or_default());
    for col in ["segregation", "interface_length", "lead_distance", "invaded_area"] {
        if let Some(first) = ts.column(col).and_then(|c| c.first().copied()) {
            values.insert(format!("start.{col}"), first);
        }
    }
    trace_values(&ts, values);
    Ok(())
}

/// The value of `col` at the last sample with `acceptances ≤ at`.
fn at_acceptances(ts: &Table, col: &str, at: f64) -> Option<f64> {
    let pts = ts.xy("acceptances", col)?;
    pts.iter().rev().find(|p| p.0 <= at).map(|p| p.1)
}

/// Numbers of the time series that the claims read (`trace.*`), each only
/// where its column exists:
/// - `trace.n_step_sd`: sd of the change of `n_cells` between samples (cells);
/// - `trace.lead_distance_quarter`, `trace.lead_distance_half`: the leading
///   cell's distance (µm) at a quarter and at half of the run's acceptances;
/// - `trace.energy_rise`: `(E(T) − E(T/2)) / (E(T/2) − E(0))` of
///   `energy_change` (≈ 0 saturated, 1 straight, 3 parabolic);
/// - `trace.window`: `T`, the run's last `acceptances` (Iter);
/// - `trace.density_ratio`: `density` at the end over at the start.
fn trace_values(ts: &Table, values: &mut BTreeMap<String, f64>) {
    let Some(t) = ts.column("acceptances").and_then(|c| c.last().copied()) else {
        return;
    };
    if let Some(n) = ts.column("n_cells") {
        let d: Vec<f64> = n.windows(2).map(|w| w[1] - w[0]).collect();
        if d.len() >= 2 {
            values.insert("trace.n_step_sd".into(), crate::rheology::mean_sd(&d).1);
        }
    }
    if ts.column("lead_distance").is_some() {
        for (key, f) in [("quarter", 0.25), ("half", 0.5)] {
            if let Some(v) = at_acceptances(ts, "lead_distance", f * t) {
                values.insert(format!("trace.lead_distance_{key}"), v);
            }
        }
    }
    if let (Some(e0), Some(eh), Some(et)) = (
        at_acceptances(ts, "energy_change", 0.0),
        at_acceptances(ts, "energy_change", 0.5 * t),
        at_acceptances(ts, "energy_change", t),
    ) {
        values.insert("trace.energy_rise".into(), (et - eh) / (eh - e0));
        values.insert("trace.window".into(), t);
    }
    if let Some(rho) = ts.column("density").filter(|c| c.len() >= 2) {
        values.insert("trace.density_ratio".into(), rho[rho.len() - 1] / rho[0]);
    }
}

/// The resolved scenario of an ordinary job: the shipped scenario with the
/// reproduction's edits, the job's seed and the mode's reduction.
pub(crate) fn load_plain(cfg: &Config, job: &Job, scenario: &Path, f: f64) -> Result<Loaded, String> {
    let (text, _) = read_scenario(scenario).map_err(|e| e.to_string())?;
    let base = scenario.parent().unwrap_or(Path::new("."));
    let registry = tessera_plugins::builtin_registry();
    tessera_scenario::load_str_edited(&text, scenario, base, &registry, |sc| {
        // Refused values were reported by the plan, before any run.
        let _ = super::edits::apply(sc, &cfg.edits, &registry);
        sc.seed = job.seed;
        sc.output.pictures = false;
        super::plan::reduce_for(sc, cfg.mode, f);
    })
    .map_err(|e| e.to_string())
}

/// The resolved scenario of `job`, as [`execute`] runs it.
pub(crate) fn load_job(cfg: &Config, job: &Job) -> Result<Loaded, String> {
    match &job.work {
        Work::Plain { scenario, fraction } => load_plain(cfg, job, scenario, *fraction),
        Work::Compression(spec) => rheology::load_spec(spec).map_err(|e| e.to_string()),
    }
}

fn run_plain(
    cfg: &Config,
    job: &Job,
    (scenario, f): (&Path, f64),
    make: &MakeOptions,
) -> Result<BTreeMap<String, f64>, String> {
    let dir = cfg.out.join(&job.dir);
    let loaded = load_plain(cfg, job, scenario, f)?;
    match crate::one_run::make(loaded, &dir, make) {
        RunStatus::Failed(e) => return Err(e),
        RunStatus::Interrupted => return Err(INTERRUPTED.to_string()),
        RunStatus::Ran | RunStatus::Resumed | RunStatus::Reused => {}
    }
    let mut values = BTreeMap::new();
    flatten_summary(&dir, &mut values)?;
    Ok(values)
}

/// The error of a run that an interrupt stopped (or that it kept from starting).
pub(crate) const INTERRUPTED: &str = "interrupted; its directory keeps its checkpoint";

fn fit_values(fit: &RunFit) -> BTreeMap<String, f64> {
    BTreeMap::from([
        ("rate".to_string(), fit.rate),
        ("mu".to_string(), fit.mu),
        ("eta".to_string(), fit.eta),
        ("tau_r".to_string(), fit.tau_r),
        ("adj_r2".to_string(), fit.adj_r2),
        (
            "maxwell_accepted".to_string(),
            f64::from(u8::from(fit.maxwell_accepted)),
        ),
        ("final_strain".to_string(), fit.final_strain),
        ("final_rel_population".to_string(), fit.final_rel_population),
    ])
}

pub(crate) struct Finished {
    pub(crate) record: RunRecord,
    pub(crate) fit: Option<RunFit>,
    pub(crate) seconds: f64,
}

pub(crate) fn execute(cfg: &Config, job: &Job, relaxations: Option<&RelaxationStore>) -> Finished {
    let started = Instant::now();
    let make = MakeOptions {
        reuse: cfg.reuse,
        interrupt: cfg.interrupt.clone(),
        relaxations,
    };
    let (result, fit, variant) = match &job.work {
        Work::Plain { scenario, fraction } => {
            let r = run_plain(cfg, job, (scenario, *fraction), &make);
            (r, None, stem(scenario))
        }
        Work::Compression(spec) => {
            let variant = match spec.rate {
                Some(r) => format!("{}_rate{r}", stem(&spec.scenario)),
                None => stem(&spec.scenario),
            };
            let opts = FitOptions::default();
            match rheology::run_and_fit(spec, &make, &opts) {
                Ok(fit) => {
                    let mut values = fit_values(&fit);
                    let ts = std::fs::read_to_string(spec.out.join(files::TIMESERIES)).unwrap_or_default();
                    trace_values(&Table::parse(&ts), &mut values);
                    (Ok(values), Some(fit), variant)
                }
                Err(e) => (Err(e.to_string()), None, variant),
            }
        }
    };
    let (values, error) = match result {
        Ok(v) => (v, None),
        Err(e) => (BTreeMap::new(), Some(e)),
    };
    Finished {
        record: RunRecord {
            stage: job.stage,
            rule: job.rule.clone(),
            seed: job.seed,
            dir: job.dir.clone(),
            variant,
            error,
            values,
        },
        fit,
        seconds: started.elapsed().as_secs_f64(),
    }
}
