//! `tessera bench quantities`: what the optional per-cell quantities cost.
//!
//! The same scenario, seed and number of proposals, with the engine
//! maintaining nothing optional, [`Quantities::CENTROID`],
//! [`Quantities::TERM_ENERGIES`], and both ([`Engine::require`] before the
//! first step; no observers, so only the engine's own work is timed). Every
//! case runs the same Markov chain — keeping a quantity never changes the
//! trajectory — which the report checks (the final total energy, bit for
//! bit). The cases are interleaved over `rounds` rounds and each case's
//! median rate is reported, so a slow moment of a shared machine hits all
//! cases alike.

use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tessera_core::engine::{Engine, EngineError};
use tessera_core::quantity::Quantities;
use tessera_scenario::{self as scenario, Overrides, ScenarioError};

/// What `tessera bench quantities` measures.
#[derive(Clone, Debug, PartialEq)]
pub struct QuantitiesOptions {
    /// Scenario whose tissue is stepped.
    pub scenario: PathBuf,
    /// Proposals per case and round.
    pub proposals: u64,
    /// Rounds (each runs every case once; the median is reported).
    pub rounds: usize,
}

/// Why the benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum QuantitiesBenchError {
    /// The scenario could not be loaded.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The engine refused it.
    #[error("{0}")]
    Engine(#[from] EngineError),
    /// Nothing to measure.
    #[error("--proposals and --rounds must be ≥ 1")]
    Empty,
}

/// One case of the measurement.
#[derive(Clone, Debug, Serialize)]
pub struct QuantitiesRow {
    /// What the engine maintained besides the geometry.
    pub optional: String,
    /// Median proposals per second over the rounds.
    pub proposals_per_s: f64,
    /// Slowest and fastest round (proposals per second).
    pub range: (f64, f64),
    /// `proposals_per_s` over that of the case with nothing optional.
    pub ratio: f64,
    /// Centroid recomputations per proposal (cells).
    pub centroids_per_proposal: f64,
    /// Per-term energy recomputations per proposal (cells).
    pub term_energies_per_proposal: f64,
    /// The final total energy's bits equal the case with nothing optional.
    pub same_chain: bool,
}

/// The cases, in report order.
pub const CASES: [Quantities; 4] = [
    Quantities::NONE,
    Quantities::CENTROID,
    Quantities::TERM_ENERGIES,
    Quantities::OPTIONAL,
];

fn engine(path: &Path) -> Result<Engine, QuantitiesBenchError> {
    let l = scenario::load_with(path, &Overrides::default(), &tessera_plugins::builtin_registry())?;
    let mut e = Engine::new(l.setup)?;
    scenario::attach_fate(&mut e, l.fate, l.fate_is_none, l.fate_cycle, l.reference_means)?;
    Ok(e)
}

/// Run the measurement; `progress(done, total)` after each timed run.
pub fn measure(
    a: &QuantitiesOptions,
    mut progress: impl FnMut(usize, usize),
) -> Result<(usize, Vec<QuantitiesRow>), QuantitiesBenchError> {
    if a.proposals == 0 || a.rounds == 0 {
        return Err(QuantitiesBenchError::Empty);
    }
    let total = a.rounds * CASES.len();
    let mut rates: Vec<Vec<f64>> = vec![Vec::new(); CASES.len()];
    let mut last = vec![(0u64, 0.0, 0.0); CASES.len()];
    let mut n = 0;
    for round in 0..a.rounds {
        for (k, &q) in CASES.iter().enumerate() {
            let mut e = engine(&a.scenario)?;
            n = e.tessellation().len();
            e.require(q);
            let before = e.quantity_counts();
            let t = Instant::now();
            for _ in 0..a.proposals {
                e.step();
            }
            let s = t.elapsed().as_secs_f64();
            rates[k].push(a.proposals as f64 / s);
            let after = e.quantity_counts();
            let p = a.proposals as f64;
            last[k] = (
                e.total_energy().to_bits(),
                (after.centroids - before.centroids) as f64 / p,
                (after.term_energies - before.term_energies) as f64 / p,
            );
            progress(round * CASES.len() + k + 1, total);
        }
    }
    let medians: Vec<f64> = rates.iter_mut().map(|r| median(r)).collect();
    // `median` sorted each case's rates.
    let ranges: Vec<(f64, f64)> = rates.iter().map(|r| (r[0], r[r.len() - 1])).collect();
    let rows = CASES
        .iter()
        .enumerate()
        .map(|(k, q)| QuantitiesRow {
            optional: q.to_string(),
            proposals_per_s: medians[k],
            range: ranges[k],
            ratio: medians[k] / medians[0],
            centroids_per_proposal: last[k].1,
            term_energies_per_proposal: last[k].2,
            same_chain: last[k].0 == last[0].0,
        })
        .collect();
    Ok((n, rows))
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// The report as a Markdown table.
pub fn table(a: &QuantitiesOptions, n: usize, rows: &[QuantitiesRow]) -> String {
    let mut s = format!(
        "{} ({n} cells), {} proposals per case, median of {} interleaved rounds\n\n",
        a.scenario.display(),
        a.proposals,
        a.rounds
    );
    s.push_str("| optional quantities | proposals/s (median) | slowest–fastest round | ratio to none | centroids/proposal | term energies/proposal | same chain |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {:.0} | {:.0}–{:.0} | {:.3} | {:.2} | {:.2} | {} |\n",
            r.optional,
            r.proposals_per_s,
            r.range.0,
            r.range.1,
            r.ratio,
            r.centroids_per_proposal,
            r.term_energies_per_proposal,
            if r.same_chain { "yes" } else { "NO" }
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
    }

    #[test]
    fn zero_proposals_is_an_error_not_a_division_by_zero() {
        let a = QuantitiesOptions {
            scenario: PathBuf::from(crate::bench::accuracy::DEFAULT_SCENARIO),
            proposals: 0,
            rounds: 3,
        };
        assert!(matches!(measure(&a, |_, _| {}), Err(QuantitiesBenchError::Empty)));
    }
}
