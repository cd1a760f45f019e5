//! `random`: every cell has the same death and division probability `p`
//! (Table 1, "Random"), whatever its geometry.
//!
//! ```math
//! p_{death} = p_{division} = p
//! ```
//!
//! `p` is dimensionless, per fate cycle. The rule never reads the geometry, so
//! even a degenerate cell (zero or `NaN` area) gets `p`.

use super::common::{RuleInputs, P_PARAM};
use tessera_core::fate::{CycleExtremes, FateContext, FateProbabilities, FateRule, ReferenceMeans};
use tessera_core::registry::{Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "random",
    description: "death = division = p for every cell, independent of its geometry",
    params: &[P_PARAM],
};

/// The rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomFate {
    /// Baseline probability per fate cycle, in `[0, 1]`.
    pub p: f64,
}

impl RandomFate {
    /// The rule with baseline `p` (clamped into `[0, 1]`; `NaN` becomes 0).
    pub fn new(p: f64) -> Self {
        RandomFate {
            p: if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) },
        }
    }

    /// Probabilities for a cell with these inputs: always `(p, p)`.
    pub fn probabilities_of(&self, _x: &RuleInputs) -> FateProbabilities {
        FateProbabilities {
            death: self.p,
            division: self.p,
        }
    }
}

/// Factory: reads `p`.
pub fn build(params: &Params) -> Result<Box<dyn FateRule>, Vec<String>> {
    Ok(Box::new(RandomFate::new(params.get("p"))))
}

impl FateRule for RandomFate {
    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
        self.probabilities_of(&RuleInputs::from_context(ctx))
    }

    /// Every cell's: `(p, p)`.
    fn cycle_bound(
        &self,
        _e: &CycleExtremes,
        _means: &ReferenceMeans,
        _a0: f64,
    ) -> Option<FateProbabilities> {
        Some(FateProbabilities {
            death: self.p,
            division: self.p,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fate::common::testutil::{any_p, bound_holds, cell, config, tissue};
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    #[test]
    fn returns_p_regardless_of_geometry() {
        let r = RandomFate::new(0.07);
        for (a, per) in [
            (100.0, 40.0),
            (1.0, 400.0),
            (0.0, 0.0),
            (f64::NAN, f64::INFINITY),
            (1e6, 1.0),
        ] {
            let pr = r.probabilities_of(&cell(a, per));
            assert_eq!((pr.death, pr.division), (0.07, 0.07));
        }
    }

    #[test]
    fn default_and_out_of_range_p() {
        let params = Params::defaults(&INFO).unwrap();
        assert_eq!(params.get("p"), 0.01);
        assert!(build(&params).is_ok());
        let given = BTreeMap::from([("p".to_string(), 1.5)]);
        let errs = Params::resolve(&INFO, &given).unwrap_err();
        assert!(
            errs.iter()
                .any(|e| e.contains("`random.p` = 1.5 is above its maximum 1")),
            "{errs:?}"
        );
        let given = BTreeMap::from([("p".to_string(), -0.1)]);
        assert!(Params::resolve(&INFO, &given).is_err());
    }

    #[test]
    fn new_sanitises_p() {
        assert_eq!(RandomFate::new(f64::NAN).p, 0.0);
        assert_eq!(RandomFate::new(2.0).p, 1.0);
        assert_eq!(RandomFate::new(-1.0).p, 0.0);
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn no_cell_exceeds_the_cycle_bound(p in any_p(), cells in tissue()) {
            let r = RandomFate::new(p);
            let held = bound_holds(&r, |x| r.probabilities_of(x), &cells);
            prop_assert!(held.is_ok(), "p {p}: {held:?}");
        }

        #[test]
        fn probabilities_are_p(p in any_p(), a in 0.0..1e6f64, per in 0.0..1e4f64) {
            let pr = RandomFate::new(p).probabilities_of(&cell(a, per));
            prop_assert_eq!(pr.death, p);
            prop_assert_eq!(pr.division, p);
        }
    }
}
