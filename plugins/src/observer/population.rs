//! Population size and turnover (paper, Results "Homeostasis", Figure 2 A–B).
//!
//! Columns: `n_cells_rel` = N / N_start (real cells; phantoms are not counted), and the cumulative `deaths` and
//! `divisions` of the engine's fate cycle (0 without a fate rule). N_start is
//! the engine's [`initial_population`](tessera_core::engine::Engine::initial_population).
//!
//! Summary: `n_start`, `final_n`, `final_rel`, `min_rel` and `max_rel` (over
//! the samples and the end state), `deaths`, `divisions`, `failed_divisions`
//! and `turnover` = (deaths + divisions) / N_start.

use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::registry::PluginInfo;

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "population",
    description: "N/N_start and cumulative deaths and divisions; turnover = (deaths + divisions)/N_start",
    params: &[],
};

/// Event counters as the observer reports them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Cells deleted.
    pub deaths: u64,
    /// Cells replaced by two daughters.
    pub divisions: u64,
    /// Divisions abandoned.
    pub failed_divisions: u64,
}

fn counts(ctx: &ObserverContext<'_>) -> Counts {
    ctx.engine()
        .fate_counts()
        .map(|c| Counts {
            deaths: c.deaths,
            divisions: c.divisions,
            failed_divisions: c.failed_divisions,
        })
        .unwrap_or_default()
}

fn n_start(ctx: &ObserverContext<'_>) -> usize {
    ctx.engine().initial_population()
}

/// N / N_start; NaN when N_start is 0.
pub fn relative(n: usize, n_start: usize) -> f64 {
    if n_start == 0 {
        f64::NAN
    } else {
        n as f64 / n_start as f64
    }
}

/// Turnover (deaths + divisions) / N_start; NaN when N_start is 0.
pub fn turnover(c: Counts, n_start: usize) -> f64 {
    if n_start == 0 {
        f64::NAN
    } else {
        (c.deaths + c.divisions) as f64 / n_start as f64
    }
}

/// The observer.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct Population {
    min_rel: f64,
    max_rel: f64,
}

impl Default for Population {
    fn default() -> Self {
        Population {
            min_rel: f64::INFINITY,
            max_rel: f64::NEG_INFINITY,
        }
    }
}

impl Population {
    /// Record one value of N / N_start (non-finite values are ignored).
    pub fn record(&mut self, rel: f64) {
        if rel.is_finite() {
            self.min_rel = self.min_rel.min(rel);
            self.max_rel = self.max_rel.max(rel);
        }
    }

    /// (min, max) of the recorded N / N_start, `None` before any.
    pub fn range(&self) -> Option<(f64, f64)> {
        (self.min_rel <= self.max_rel).then_some((self.min_rel, self.max_rel))
    }

    /// Summary pairs for a final state (N, N_start, counts); non-finite values are left out.
    pub fn summary_pairs(&self, n: usize, n_start: usize, c: Counts) -> Vec<(String, f64)> {
        let mut me = *self;
        let rel = relative(n, n_start);
        me.record(rel);
        let mut out = vec![
            ("n_start".to_string(), n_start as f64),
            ("final_n".to_string(), n as f64),
            ("deaths".to_string(), c.deaths as f64),
            ("divisions".to_string(), c.divisions as f64),
            ("failed_divisions".to_string(), c.failed_divisions as f64),
        ];
        let t = turnover(c, n_start);
        let mut optional = vec![("final_rel", rel), ("turnover", t)];
        if let Some((lo, hi)) = me.range() {
            optional.push(("min_rel", lo));
            optional.push(("max_rel", hi));
        }
        out.extend(
            optional
                .into_iter()
                .filter(|(_, v)| v.is_finite())
                .map(|(k, v)| (k.to_string(), v)),
        );
        out
    }
}

impl Observer for Population {
    crate::checkpoint::whole_struct_state!();
    fn columns(&self) -> Vec<String> {
        ["n_cells_rel", "deaths", "divisions"].map(String::from).to_vec()
    }

    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        let rel = relative(ctx.engine().real_population(), n_start(ctx));
        self.record(rel);
        let c = counts(ctx);
        row.push(rel);
        row.push(c.deaths as f64);
        row.push(c.divisions as f64);
    }

    fn summary(&self, ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        self.summary_pairs(ctx.engine().real_population(), n_start(ctx), counts(ctx))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observer::speed::tests::{free_engine, run};
    use std::collections::BTreeMap;
    use tessera_core::engine::MoveScheme;

    #[test]
    fn turnover_and_range_by_hand() {
        let mut p = Population::default();
        assert_eq!(p.range(), None);
        for r in [1.0, 0.93, f64::NAN, 1.08, 1.01] {
            p.record(r);
        }
        assert_eq!(p.range(), Some((0.93, 1.08)));
        let c = Counts {
            deaths: 120,
            divisions: 130,
            failed_divisions: 2,
        };
        let s: BTreeMap<String, f64> = p.summary_pairs(110, 100, c).into_iter().collect();
        assert_eq!(s["turnover"], 2.5);
        assert_eq!(s["final_rel"], 1.1);
        assert_eq!((s["min_rel"], s["max_rel"]), (0.93, 1.1));
        assert_eq!(
            (s["deaths"], s["divisions"], s["failed_divisions"]),
            (120.0, 130.0, 2.0)
        );
    }

    #[test]
    fn empty_population_reports_no_nan() {
        let s = Population::default().summary_pairs(0, 0, Counts::default());
        assert!(s.iter().all(|(_, v)| v.is_finite()), "{s:?}");
        assert!(s.iter().all(|(k, _)| k != "turnover" && k != "min_rel"));
        assert!(relative(3, 0).is_nan());
    }

    #[test]
    fn without_a_fate_rule_the_population_is_constant() {
        let mut engine = free_engine(30, 1000.0, 5, MoveScheme::Single);
        let mut obs: Vec<Box<dyn Observer>> = vec![Box::new(Population::default())];
        let rows = run(&mut engine, &mut obs, 3000);
        assert!(rows.len() >= 2);
        assert!(rows.iter().all(|r| r == &vec![1.0, 0.0, 0.0]), "{rows:?}");
        let ctx = ObserverContext::new(&engine);
        let s: BTreeMap<String, f64> = obs[0].summary(&ctx).into_iter().collect();
        assert_eq!((s["n_start"], s["final_n"], s["turnover"]), (30.0, 30.0, 0.0));
        assert_eq!((s["min_rel"], s["max_rel"]), (1.0, 1.0));
    }
}
