//! Table 3: the ten compression scenarios (five rules × two stiffnesses)
//! × replicates, grouped into mean ± sd beside the paper's values.

use super::{mean_sd, RunFit, RunSpec, RULES};
use serde::Serialize;
use std::path::{Path, PathBuf};
use tessera_report::chart::fmt_sig;
use tessera_report::{write_atomic, OutputError};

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
                    cycle_scale: None,
                    edits: Vec::new(),
                });
            }
        }
    }
    specs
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
                fmt_sig(e.adj_r2, 3),
                models.join(" / ")
            ));
        }
    }
    s
}

/// Write `table3.md` (ours beside the paper's, with the replicate count,
/// whether the runs were `quick`, and the campaign's `wall_seconds`) and
/// `table3.json` (the entries and every run's fits, its run directory
/// relative to `out`, so the directory can be moved) into `out`; returns
/// the Markdown.
pub fn write_table3(
    out: &Path,
    fits: &[RunFit],
    scenarios: &Path,
    replicates: u64,
    quick: bool,
    wall_seconds: f64,
) -> Result<String, OutputError> {
    let entries = table3(fits, scenarios);
    let md = format!(
        "# Table 3: ours beside the paper's\n\nε̇ = 2 nm/Iter; Maxwell (model 1) fits of the energy \
         trace; mean ± sd over {replicates} replicate(s){}. Wall time {:.0} s.\n{}",
        if quick { " (--quick: 5 000 Iter runs)" } else { "" },
        wall_seconds,
        table3_markdown(&entries)
    );
    let runs = super::recorded_fits(out, fits);
    let json = serde_json::json!({ "entries": entries, "runs": runs });
    let json = serde_json::to_string_pretty(&json).unwrap_or_default();
    write_atomic(&out.join("table3.md"), md.as_bytes())?;
    write_atomic(&out.join("table3.json"), json.as_bytes())?;
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
