//! The strain-rate sweep of Figure 3 C–E: every rule at baseline
//! stiffness at every rate, μ, η and τ_r against ε̇.

use super::table3::compression_scenario;
use super::{mean_sd, RunFit, RunSpec, RULES};
use serde::Serialize;
use std::path::Path;
use tessera_report::chart::{Chart, Series};
use tessera_report::{write_atomic, OutputError};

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
                    cycle_scale: None,
                    edits: Vec::new(),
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
                .map(|rule| {
                    let pts: Vec<(f64, f64)> = points
                        .iter()
                        .filter(|p| p.rule == *rule)
                        .map(|p| (p.rate, get(p)))
                        .filter(|&(_, v)| v.is_finite() && v > 0.0)
                        .collect();
                    Series::new(*rule, pts).every_marker()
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

/// Write `sweep.csv` (one row per rule and rate), `sweep.json` (the points
/// and every run's fits, its run directory relative to `out`,
/// so the directory can be moved) and the three charts of [`sweep_charts`] into
/// `out`; returns the CSV text.
pub fn write_sweep(out: &Path, fits: &[RunFit], rates: &[f64]) -> Result<String, OutputError> {
    let points = sweep_points(fits, rates);
    let mut csv = String::from("rule,rate_nm_per_iter,mu_pn_per_nm,mu_sd,eta_nn_iter_per_nm,eta_sd,tau_r_iter,tau_sd,maxwell_accepted,replicates\n");
    for p in &points {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            p.rule, p.rate, p.mu.0, p.mu.1, p.eta.0, p.eta.1, p.tau_r.0, p.tau_r.1, p.accepted, p.replicates
        ));
    }
    let runs = super::recorded_fits(out, fits);
    let json = serde_json::to_string_pretty(&serde_json::json!({ "points": points, "runs": runs }))
        .unwrap_or_default();
    write_atomic(&out.join("sweep.csv"), csv.as_bytes())?;
    write_atomic(&out.join("sweep.json"), json.as_bytes())?;
    for (file, svg) in sweep_charts(&points) {
        write_atomic(&out.join(file), svg.as_bytes())?;
    }
    Ok(csv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_runs_travel_100_um_or_stop_at_the_cap() {
        let specs = sweep_specs(Path::new("s"), Path::new("o"), &[0.1, 2.0, 40.0], 1, 1.0);
        let acc: Vec<u64> = specs.iter().take(3).map(|s| s.acceptances.unwrap()).collect();
        assert_eq!(acc, vec![200_000, 50_000, 2_500]);
    }
}
