//! `area`: area-sensitive death and division (Table 1, "Area"; `X = A`).
//!
//! ```math
//! p_{death} = \frac{1}{1 + \left(\frac1p - 1\right)\left(\frac1p\right)^{\frac{A_i - A_m}{A_0}}}
//! \qquad
//! p_{division} = \frac{1}{1 + \left(\frac1p - 1\right)\left(\frac1p\right)^{-\frac{A_i - A_m}{A_0}}}
//! ```
//!
//! Small cells die more and large cells divide more; a cell of the mean area
//! `A_m` gets `p` for both. `A_0` is the reference area domain area / N
//! ([`FateContext::reference_area`], the `A_0` of Eq. 1). Areas in µm²; `p` is
//! dimensionless, per fate cycle.
//!
//! Death uses the logistic form 2 by default, as in the paper.
//! `death_form: exponential` selects `min(1, p^((A_i − A_0)/(A_m − A_0)))`; note that when
//! the relaxed cells tile the domain `A_m = A_0` up to rounding, the
//! denominator vanishes and the form degenerates into the documented step
//! fallback of [`common`](super::common) (death 1 below the mean, 0 above).
//! Edge cases (`NaN`, `p` at 0 or 1, zero areas) follow the conventions there.
//!
//! [`FateContext::reference_area`]: tessera_core::fate::FateContext::reference_area

use super::common::{bound_over, death_form_param, division, DeathForm, RuleInputs, P_PARAM};
use tessera_core::fate::{CycleExtremes, FateContext, FateProbabilities, FateRule, ReferenceMeans};
use tessera_core::registry::{Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "area",
    description: "Table 1 area rule: smaller cells die more, larger cells divide more",
    params: &[P_PARAM, death_form_param(DeathForm::Logistic)],
};

/// The rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaFate {
    /// Baseline probability per fate cycle, in `[0, 1]`.
    pub p: f64,
    /// Death form (default [`DeathForm::Logistic`]).
    pub death_form: DeathForm,
}

impl AreaFate {
    /// Probabilities for a cell with these inputs.
    pub fn probabilities_of(&self, x: &RuleInputs) -> FateProbabilities {
        let (a0, am) = (x.reference_area, x.means.area);
        FateProbabilities {
            death: self.death_form.death(self.p, x.area, a0, am),
            division: division(self.p, x.area, a0, am),
        }
    }
}

/// Factory: reads `p` and the `death_form` choice.
pub fn build(params: &Params) -> Result<Box<dyn FateRule>, Vec<String>> {
    let death_form = DeathForm::from_params(INFO.name, params).map_err(|e| vec![e])?;
    Ok(Box::new(AreaFate {
        p: params.get("p"),
        death_form,
    }))
}

impl FateRule for AreaFate {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
        self.probabilities_of(&RuleInputs::from_context(ctx))
    }

    /// Both forms are monotone in `A_i`: the rule at the smallest and the largest area.
    fn cycle_bound(&self, e: &CycleExtremes, means: &ReferenceMeans, a0: f64) -> Option<FateProbabilities> {
        let am = means.area;
        Some(bound_over(
            e.area.0,
            e.area.1,
            |a| self.death_form.death(self.p, a, a0, am),
            |a| division(self.p, a, a0, am),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fate::common::testutil::{
        any_p, bound_holds, cell, close, config, geq, is_prob, tissue, wide,
    };
    use proptest::prelude::*;
    use std::collections::BTreeMap;
    use tessera_core::fate::ReferenceMeans;
    use tessera_core::registry::ParamValue;

    const FORMS: [DeathForm; 2] = DeathForm::ALL;

    fn rule(p: f64, death_form: DeathForm) -> AreaFate {
        AreaFate { p, death_form }
    }

    #[test]
    fn mean_cell_gets_p() {
        for f in FORMS {
            for p in [0.0, 1e-8, 0.01, 0.5, 1.0] {
                let pr = rule(p, f).probabilities_of(&cell(105.7, 1.0));
                assert_eq!((pr.death, pr.division), (p, p), "{f:?} p={p}");
            }
        }
    }

    #[test]
    fn closed_form_points() {
        // A_0 = 100, A_m = 105.7, p = 0.1: A = 205.7 → e = 1: death 1/(1 + 9·10) = 1/91,
        // division 1/(1 + 9/10) = 10/19; A = 5.7 → e = −1, the other way round.
        let r = rule(0.1, DeathForm::Logistic);
        let big = r.probabilities_of(&cell(205.7, 1.0));
        assert!(close(big.death, 1.0 / 91.0, 1e-13) && close(big.division, 10.0 / 19.0, 1e-13));
        let small = r.probabilities_of(&cell(5.7, 1.0));
        assert!(close(small.death, 10.0 / 19.0, 1e-13) && close(small.division, 1.0 / 91.0, 1e-13));
        // Form 1: e = (A − 100)/5.7; at A = 111.4, e = 2 → p².
        let exponential = rule(0.1, DeathForm::Exponential).probabilities_of(&cell(111.4, 1.0));
        assert!(close(exponential.death, 0.01, 1e-12), "{}", exponential.death);
    }

    #[test]
    fn larger_cells_die_less_and_divide_more() {
        for f in FORMS {
            let r = rule(0.01, f);
            let pr: Vec<_> = [50.0, 100.0, 105.7, 120.0, 300.0]
                .iter()
                .map(|&a| r.probabilities_of(&cell(a, 1.0)))
                .collect();
            for w in pr.windows(2) {
                assert!(
                    w[0].death >= w[1].death && w[0].division < w[1].division,
                    "{f:?} {w:?}"
                );
            }
            assert!(pr[2].death > pr[3].death);
        }
    }

    #[test]
    fn division_at_mean_plus_d_is_death_at_mean_minus_d() {
        let means = ReferenceMeans {
            area: 128.0,
            perimeter: 40.0,
            shape: 4.0,
        };
        let r = rule(0.03, DeathForm::Logistic);
        for d in [1.0, 16.0, 64.0, 127.0] {
            let at = |a: f64| {
                r.probabilities_of(&RuleInputs {
                    area: a,
                    perimeter: 1.0,
                    means,
                    reference_area: 100.0,
                })
            };
            assert_eq!(at(128.0 + d).division, at(128.0 - d).death);
        }
    }

    #[test]
    fn exponential_form_with_mean_equal_to_reference_is_a_step() {
        let r = rule(0.01, DeathForm::Exponential);
        let inputs = |a| RuleInputs {
            area: a,
            perimeter: 1.0,
            means: ReferenceMeans {
                area: 100.0,
                perimeter: 40.0,
                shape: 4.0,
            },
            reference_area: 100.0,
        };
        assert_eq!(r.probabilities_of(&inputs(99.0)).death, 1.0);
        assert_eq!(r.probabilities_of(&inputs(100.0)).death, 0.01);
        assert_eq!(r.probabilities_of(&inputs(101.0)).death, 0.0);
    }

    #[test]
    fn factory_defaults_and_validation() {
        let params = Params::defaults(&INFO).unwrap();
        assert_eq!((params.get("p"), params.choice("death_form")), (0.01, "logistic"));
        assert!(build(&params).is_ok());
        let given = BTreeMap::from([("death_form".to_string(), ParamValue::from("exponential"))]);
        let params = Params::resolve(&INFO, &given).unwrap();
        assert!(build(&params).is_ok());
        for bad in [
            ParamValue::from(2.0),
            ParamValue::from(1.0),
            ParamValue::from("steep"),
        ] {
            let given = BTreeMap::from([("death_form".to_string(), bad.clone())]);
            let errs = Params::resolve(&INFO, &given).unwrap_err();
            assert!(
                errs.len() == 1
                    && errs[0]
                        .contains("`area.death_form` is a choice: write one of `exponential`, `logistic`")
                    && errs[0].contains("got"),
                "{bad}: {errs:?}"
            );
        }
        let given = BTreeMap::from([("p".to_string(), 1.5)]);
        let errs = Params::resolve(&INFO, &given).unwrap_err();
        assert!(
            errs.iter()
                .any(|e| e.contains("`area.p` = 1.5 is above its maximum 1")),
            "{errs:?}"
        );
    }

    fn inputs(a: f64, am: f64, a0: f64) -> RuleInputs {
        RuleInputs {
            area: a,
            perimeter: 1.0,
            means: ReferenceMeans {
                area: am,
                perimeter: 1.0,
                shape: 1.0,
            },
            reference_area: a0,
        }
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn no_cell_exceeds_the_cycle_bound(p in any_p(), cells in tissue()) {
            for f in FORMS {
                let r = rule(p, f);
                let held = bound_holds(&r, |x| r.probabilities_of(x), &cells);
                prop_assert!(held.is_ok(), "{f:?} p {p}: {held:?}");
            }
        }

        #[test]
        fn probabilities_in_unit_interval(p in any_p(), a in wide(1e6), am in wide(1e6), a0 in wide(1e6)) {
            for f in FORMS {
                let pr = rule(p, f).probabilities_of(&inputs(a, am, a0));
                prop_assert!(is_prob(pr.death) && is_prob(pr.division), "{f:?} {pr:?}");
            }
        }

        #[test]
        fn monotonic_in_area(p in any_p(), a in wide(1e6), b in wide(1e6), am in wide(1e6), a0 in wide(1e6)) {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            for f in FORMS {
                let r = rule(p, f);
                let (l, h) = (r.probabilities_of(&inputs(lo, am, a0)), r.probabilities_of(&inputs(hi, am, a0)));
                prop_assert!(geq(l.death, h.death) && geq(h.division, l.division), "{f:?} {l:?} {h:?}");
            }
        }
    }
}
