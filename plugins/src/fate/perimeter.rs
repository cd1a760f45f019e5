//! `perimeter`: perimeter-sensitive death and division (Table 1, "Perimeter"; `X = P`).
//!
//! ```math
//! p_{death} = \min\!\left(1,\; p^{\frac{P_i - P_{0,i}}{P_m - P_{0,m}}}\right)
//! \qquad
//! p_{division} = \frac{1}{1 + \left(\frac1p - 1\right)\left(\frac1p\right)^{-\frac{P_i - P_m}{P_{0,m}}}}
//! \qquad
//! P_{0,i} = 2\sqrt{\pi A_i},\; P_{0,m} = 2\sqrt{\pi A_m}
//! ```
//!
//! Cells with a short perimeter die more, cells with a long one divide more; a
//! cell of the mean area and perimeter `(A_m, P_m)` gets `p` for both.
//!
//! **`P_0`.** Eq. 1 of the paper defines `P_0` as "the perimeter of a circle
//! with the same area as the cell", and we use exactly that in the death
//! exponent's numerator: `P_i − 2√(πA_i)` is the cell's excess perimeter,
//! never negative (isoperimetric inequality), so only a perfectly round cell
//! dies with certainty. The denominator and the division scale use the circle
//! of the mean cell, `2√(πA_m)`, so that the mean cell gets exactly `p`. A
//! fixed `P_0 = 2√(πA_0)` instead makes homeostasis impossible in our relaxed
//! tissue: 17 % of its cells have `P < 2√(πA_0)` and would die with certainty
//! at every cycle, whatever `p`. Perimeters in µm, areas in µm²; `p` is
//! dimensionless, per fate cycle.
//!
//! **`p0: mean_circle`** (reading R3 of the calibration). The paper's `X_0`
//! is "the cell property if the cell was a circle (the rest state of a free
//! cell suspended in solution)", which may also be read as one value for the
//! tissue, the circle of the mean area: the numerator becomes
//! `P_i − 2√(πA_m)`. A uniformly squeezed tissue then has shorter perimeters
//! against the same `P_0`, so the rule becomes a density feedback (with the
//! exponential form, cells with `P_i ≤ 2√(πA_m)` die with certainty); with
//! `own_circle` (the default) it acts on the excess perimeter, like a shape rule.
//! The division probability and the denominator are the same for both.
//!
//! Death uses the exponential form 1 by default, as in the paper;
//! `death_form: logistic` selects `1/(1 + (1/p − 1)(1/p)^((P_i − P_m)/P_0))`. Edge cases
//! (`NaN`, `p` at 0 or 1, `P_m ≤ P_0`) follow the conventions of
//! [`common`](super::common).

use super::common::{
    bound_over, circle_perimeter, death_form_param, division, DeathForm, RuleInputs, P_PARAM,
};
use tessera_core::fate::{CycleExtremes, FateContext, FateProbabilities, FateRule, ReferenceMeans};
use tessera_core::registry::{Choice, ParamSpec, Params, PluginInfo};

/// Which circle's perimeter is `P_0` in the death exponent's numerator (the
/// choice `p0`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PerimeterReference {
    /// `2√(πA_i)`, the circle of the cell's own area (the default).
    OwnCircle,
    /// `2√(πA_m)`, the circle of the mean area.
    MeanCircle,
}

impl PerimeterReference {
    /// Both choices.
    pub const ALL: [PerimeterReference; 2] = [PerimeterReference::OwnCircle, PerimeterReference::MeanCircle];
    /// The name a scenario writes.
    pub const fn name(self) -> &'static str {
        match self {
            PerimeterReference::OwnCircle => "own_circle",
            PerimeterReference::MeanCircle => "mean_circle",
        }
    }
}

/// The options of the `p0` choice.
pub const P0_CHOICES: &[Choice] = &[
    Choice {
        name: PerimeterReference::OwnCircle.name(),
        description: "2√(πA_i), the circle of the cell's own area: death acts on the excess perimeter",
    },
    Choice {
        name: PerimeterReference::MeanCircle.name(),
        description:
            "2√(πA_m), the circle of the mean area: death acts on the perimeter itself (a density feedback)",
    },
];

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "perimeter",
    description: "Table 1 perimeter rule: short-perimeter cells die more, long-perimeter cells divide more",
    params: &[
        P_PARAM,
        death_form_param(DeathForm::Exponential),
        ParamSpec::choice(
            "p0",
            PerimeterReference::OwnCircle.name(),
            P0_CHOICES,
            "P_0 in the death exponent's numerator (reading R3)",
        ),
    ],
};

/// The rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerimeterFate {
    /// Baseline probability per fate cycle, in `[0, 1]`.
    pub p: f64,
    /// Death form (default [`DeathForm::Exponential`]).
    pub death_form: DeathForm,
    /// `P_0` of the death numerator (default [`PerimeterReference::OwnCircle`]).
    pub p0: PerimeterReference,
}

impl PerimeterFate {
    /// Probabilities for a cell with these inputs.
    pub fn probabilities_of(&self, x: &RuleInputs) -> FateProbabilities {
        let p0_mean = circle_perimeter(x.means.area);
        let pm = x.means.perimeter;
        // Shift the cell's perimeter so that `x − x0` is its excess over its
        // own circle; with the mean circle as P_0 there is nothing to shift.
        let shifted = match self.p0 {
            PerimeterReference::OwnCircle => x.perimeter - circle_perimeter(x.area) + p0_mean,
            PerimeterReference::MeanCircle => x.perimeter,
        };
        FateProbabilities {
            death: self.death_form.death(self.p, shifted, p0_mean, pm),
            division: division(self.p, x.perimeter, p0_mean, pm),
        }
    }
}

/// Factory: reads `p` and the `death_form` and `p0` choices.
pub fn build(params: &Params) -> Result<Box<dyn FateRule>, Vec<String>> {
    let death_form = DeathForm::from_params(INFO.name, params).map_err(|e| vec![e])?;
    let name = params.choice("p0");
    let p0 = PerimeterReference::ALL
        .into_iter()
        .find(|r| r.name() == name)
        .ok_or_else(|| vec![format!("`perimeter.p0`: no choice is called `{name}`")])?;
    Ok(Box::new(PerimeterFate {
        p: params.get("p"),
        death_form,
        p0,
    }))
}

impl FateRule for PerimeterFate {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
        self.probabilities_of(&RuleInputs::from_context(ctx))
    }

    /// With the mean circle as `P_0` both forms are monotone in `P_i`: the
    /// rule at the smallest and the largest perimeter. With each cell's own
    /// circle the death form reads `P_i − 2√(π A_i)`, which the extremes do
    /// not bound: no bound.
    fn cycle_bound(&self, e: &CycleExtremes, means: &ReferenceMeans, _a0: f64) -> Option<FateProbabilities> {
        if self.p0 != PerimeterReference::MeanCircle {
            return None;
        }
        let (p0_mean, pm) = (circle_perimeter(means.area), means.perimeter);
        Some(bound_over(
            e.perimeter.0,
            e.perimeter.1,
            |x| self.death_form.death(self.p, x, p0_mean, pm),
            |x| division(self.p, x, p0_mean, pm),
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
    use std::f64::consts::PI;
    use tessera_core::fate::ReferenceMeans;
    use tessera_core::registry::ParamValue;

    const FORMS: [DeathForm; 2] = DeathForm::ALL;

    fn rule(p: f64, death_form: DeathForm) -> PerimeterFate {
        PerimeterFate {
            p,
            death_form,
            p0: PerimeterReference::OwnCircle,
        }
    }

    /// A_i = A_m = 100/π so both circle perimeters are 20 µm exactly; P_m = 30 µm.
    fn round(perimeter: f64) -> RuleInputs {
        RuleInputs {
            area: 100.0 / PI,
            perimeter,
            means: ReferenceMeans {
                area: 100.0 / PI,
                perimeter: 30.0,
                shape: 4.0,
            },
            reference_area: 100.0 / PI,
        }
    }

    #[test]
    fn mean_cell_gets_p() {
        for f in FORMS {
            for p in [0.0, 1e-8, 0.01, 0.5, 1.0] {
                let pr = rule(p, f).probabilities_of(&cell(105.7, 44.11));
                assert_eq!((pr.death, pr.division), (p, p), "{f:?} p={p}");
            }
        }
    }

    #[test]
    fn closed_form_points() {
        assert!(close(circle_perimeter(100.0 / PI), 20.0, 1e-15));
        let r = rule(0.1, DeathForm::Exponential);
        // e = (P − 20)/10.
        assert!(close(r.probabilities_of(&round(40.0)).death, 0.01, 1e-13)); // e = 2
        assert!(close(
            r.probabilities_of(&round(25.0)).death,
            0.1f64.sqrt(),
            1e-13
        )); // e = 1/2
        assert_eq!(r.probabilities_of(&round(20.0)).death, 1.0); // e = 0
        assert_eq!(r.probabilities_of(&round(10.0)).death, 1.0); // e = −1, capped
                                                                 // Division, e = −(P − 30)/20: P = 50 → e = −1 → 1/(1 + 0.9) = 10/19; P = 10 → 1/91.
        assert!(close(
            r.probabilities_of(&round(50.0)).division,
            10.0 / 19.0,
            1e-13
        ));
        assert!(close(
            r.probabilities_of(&round(10.0)).division,
            1.0 / 91.0,
            1e-13
        ));
        // Form 2 at P = 50: e = +1 → 1/91.
        let r2 = rule(0.1, DeathForm::Logistic);
        assert!(close(r2.probabilities_of(&round(50.0)).death, 1.0 / 91.0, 1e-13));
    }

    #[test]
    fn longer_perimeters_die_less_and_divide_more() {
        for f in FORMS {
            let r = rule(0.01, f);
            let pr: Vec<_> = [30.0, 35.45, 40.0, 44.11, 50.0, 80.0]
                .iter()
                .map(|&per| r.probabilities_of(&cell(100.0, per)))
                .collect();
            for w in pr.windows(2) {
                assert!(
                    w[0].death >= w[1].death && w[0].division < w[1].division,
                    "{f:?} {w:?}"
                );
            }
            assert!(pr[2].death > pr[4].death);
        }
    }

    #[test]
    fn division_at_mean_plus_d_is_logistic_death_at_mean_minus_d() {
        let r = rule(0.02, DeathForm::Logistic);
        for d in [1.0, 4.0, 10.0, 29.0] {
            assert_eq!(
                r.probabilities_of(&round(30.0 + d)).division,
                r.probabilities_of(&round(30.0 - d)).death
            );
        }
    }

    #[test]
    fn mean_circle_reads_p0_of_the_mean_area() {
        // A cell of a quarter of the mean area (its circle 10 µm, the mean
        // circle 20 µm) with P = 25 µm, P_m = 30 µm, p = 0.1, exponential form:
        // own circle e = (25 − 10)/(30 − 20) = 1.5, mean circle e = (25 − 20)/10 = 0.5.
        let x = RuleInputs {
            area: 25.0 / PI,
            ..round(25.0)
        };
        let own = rule(0.1, DeathForm::Exponential);
        let mean = PerimeterFate {
            p0: PerimeterReference::MeanCircle,
            ..own
        };
        assert!(close(own.probabilities_of(&x).death, 0.1f64.powf(1.5), 1e-13));
        assert!(close(mean.probabilities_of(&x).death, 0.1f64.sqrt(), 1e-13));
        // At or below the mean circle's perimeter the cell dies with certainty.
        let short = RuleInputs {
            area: 25.0 / PI,
            ..round(20.0)
        };
        assert_eq!(mean.probabilities_of(&short).death, 1.0);
        // The logistic form with the mean circle: e = (P − P_m)/P_0 ignores A_i.
        let logistic = PerimeterFate {
            death_form: DeathForm::Logistic,
            ..mean
        };
        assert_eq!(
            logistic.probabilities_of(&x).death,
            logistic.probabilities_of(&round(25.0)).death
        );
        // Division does not depend on the choice; a cell of the mean area
        // (own circle = mean circle) gets the same death under both.
        assert_eq!(
            own.probabilities_of(&x).division,
            mean.probabilities_of(&x).division
        );
        assert_eq!(
            own.probabilities_of(&round(27.0)),
            mean.probabilities_of(&round(27.0))
        );
    }

    #[test]
    fn factory_defaults_and_validation() {
        let params = Params::defaults(&INFO).unwrap();
        assert_eq!(
            (params.get("p"), params.choice("death_form"), params.choice("p0")),
            (0.01, "exponential", "own_circle")
        );
        assert!(build(&params).is_ok());
        for name in ["own_circle", "mean_circle"] {
            let given = BTreeMap::from([("p0".to_string(), ParamValue::from(name))]);
            let params = Params::resolve(&INFO, &given).unwrap();
            assert!(build(&params).is_ok(), "{name}");
        }
        let given = BTreeMap::from([("p0".to_string(), ParamValue::from(1.0))]);
        let errs = Params::resolve(&INFO, &given).unwrap_err();
        assert!(
            errs[0].contains("`perimeter.p0` is a choice: write one of `own_circle`, `mean_circle`"),
            "{errs:?}"
        );
        let given = BTreeMap::from([("death_form".to_string(), 3.0)]);
        let errs = Params::resolve(&INFO, &given).unwrap_err();
        assert!(
            errs[0].contains("`perimeter.death_form` is a choice: write one of `exponential`, `logistic`; got the number 3"),
            "{errs:?}"
        );
        let given = BTreeMap::from([("p".to_string(), 1.5)]);
        let errs = Params::resolve(&INFO, &given).unwrap_err();
        assert!(
            errs.iter()
                .any(|e| e.contains("`perimeter.p` = 1.5 is above its maximum 1")),
            "{errs:?}"
        );
    }

    fn inputs(per: f64, pm: f64, a0: f64) -> RuleInputs {
        RuleInputs {
            area: 1.0,
            perimeter: per,
            means: ReferenceMeans {
                area: 1.0,
                perimeter: pm,
                shape: 1.0,
            },
            reference_area: a0,
        }
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn no_cell_exceeds_the_cycle_bound_with_the_mean_circle(p in any_p(), cells in tissue()) {
            for f in FORMS {
                let r = PerimeterFate { p0: PerimeterReference::MeanCircle, ..rule(p, f) };
                let held = bound_holds(&r, |x| r.probabilities_of(x), &cells);
                prop_assert!(held.is_ok(), "{f:?} p {p}: {held:?}");
                // Each cell's own circle: the extremes do not bound it.
                prop_assert!(rule(p, f).cycle_bound(&CycleExtremes::EMPTY, &crate::fate::common::testutil::PAPER_MEANS, 100.0).is_none());
            }
        }

        #[test]
        fn probabilities_in_unit_interval(p in any_p(), per in wide(1e4), pm in wide(1e4), a0 in wide(1e6)) {
            for f in FORMS {
                let pr = rule(p, f).probabilities_of(&inputs(per, pm, a0));
                prop_assert!(is_prob(pr.death) && is_prob(pr.division), "{f:?} {pr:?}");
            }
        }

        #[test]
        fn monotonic_in_perimeter(p in any_p(), a in wide(1e4), b in wide(1e4), pm in wide(1e4), a0 in wide(1e6)) {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            for f in FORMS {
                let r = rule(p, f);
                let (l, h) = (r.probabilities_of(&inputs(lo, pm, a0)), r.probabilities_of(&inputs(hi, pm, a0)));
                prop_assert!(geq(l.death, h.death) && geq(h.division, l.division), "{f:?} {l:?} {h:?}");
            }
        }
    }
}
