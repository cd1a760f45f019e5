//! The energy of each energy term, summed over the cells:
//!
//! ```math
//! E_\text{term} = \sum_i e_\text{term}(i), \qquad E = \sum_\text{term} E_\text{term} .
//! ```
//!
//! The observer declares [`Quantities::TERM_ENERGIES`], so the engine keeps
//! every cell's per-term energies up to date (recomputed with the cell's
//! energy, never accumulated); each sample sums them afresh over the live
//! cells. Columns: `energy_<term>` (ε) for each term in the scenario's
//! `energy` order (a term listed twice gets `energy_<term>_2`). Summary: the
//! same names, at the end of the run. It has no state of its own.
//!
//! The term names come from [`Observer::prepare`]; an observer that was not
//! prepared with the engine's terms (their number differs) writes `NaN` and
//! reports a failure, as it does if the engine does not maintain the
//! per-term energies.

use tessera_core::observer::{Observer, ObserverContext, RunDescription};
use tessera_core::quantity::Quantities;
use tessera_core::registry::PluginInfo;

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "energy_terms",
    description: "energy of each energy term summed over the cells (ε), one column energy_NAME per term",
    params: &[],
};

/// The observer.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnergyTerms {
    columns: Vec<String>,
    failure: Option<String>,
}

impl EnergyTerms {
    /// An observer for terms with these names (in the engine's order).
    pub fn new(terms: &[String]) -> EnergyTerms {
        let mut columns: Vec<String> = Vec::with_capacity(terms.len());
        for (i, t) in terms.iter().enumerate() {
            let k = terms[..i].iter().filter(|u| *u == t).count();
            columns.push(if k == 0 {
                format!("energy_{t}")
            } else {
                format!("energy_{t}_{}", k + 1)
            });
        }
        EnergyTerms {
            columns,
            failure: None,
        }
    }

    /// The per-term totals now (ε), or why they are not available.
    pub fn totals(&self, ctx: &ObserverContext<'_>) -> Result<Vec<f64>, String> {
        let n = ctx.engine().term_count();
        if n != self.columns.len() {
            return Err(format!(
                "energy_terms: the engine has {n} energy terms, the observer was prepared for {}",
                self.columns.len()
            ));
        }
        let mut sums = vec![0.0; n];
        for &id in ctx.tessellation().ids() {
            let Some(e) = ctx.term_energies(id) else {
                return Err("energy_terms: the engine does not maintain per-term energies".into());
            };
            for (s, v) in sums.iter_mut().zip(e) {
                *s += v;
            }
        }
        Ok(sums)
    }
}

impl Observer for EnergyTerms {
    fn needs(&self) -> Quantities {
        Quantities::TERM_ENERGIES
    }

    fn prepare(&mut self, run: &RunDescription<'_>) {
        *self = EnergyTerms::new(run.energy_terms);
    }

    fn columns(&self) -> Vec<String> {
        self.columns.clone()
    }

    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        match self.totals(ctx) {
            Ok(sums) => row.extend(sums),
            Err(e) => {
                self.failure.get_or_insert(e);
                row.extend(self.columns.iter().map(|_| f64::NAN));
            }
        }
    }

    fn summary(&self, ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        match self.totals(ctx) {
            Ok(sums) => self.columns.iter().cloned().zip(sums).collect(),
            Err(_) => Vec::new(),
        }
    }

    fn failure(&self) -> Option<String> {
        self.failure.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_terms_get_numbered_columns() {
        let names: Vec<String> = ["adhesion", "pressure", "adhesion"].map(String::from).to_vec();
        let o = EnergyTerms::new(&names);
        assert_eq!(
            o.columns(),
            ["energy_adhesion", "energy_pressure", "energy_adhesion_2"]
        );
        assert_eq!(o.needs(), Quantities::TERM_ENERGIES);
        assert!(EnergyTerms::default().columns().is_empty());
    }
}
