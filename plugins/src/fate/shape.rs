//! `shape`: shape-sensitive death and division (Table 1, "Shape"; `X = S = P/√A`).
//!
//! ```math
//! p_{death} = \min\!\left(1,\; p^{\frac{S_i - S_0}{S_m - S_0}}\right),
//! \qquad
//! p_{division} = \frac{1}{1 + \left(\frac1p - 1\right)\left(\frac1p\right)^{-\frac{S_i - S_m}{S_0}}}
//! \qquad \text{for } S_i < s_{max};
//! \qquad p_{death} = p_{division} = 0 \text{ for } S_i \ge s_{max}
//! ```
//!
//! Round, compact cells die more and elongated cells divide more; a cell of the
//! mean shape index `S_m` gets `p` for both. `S_0 = 2√π ≈ 3.545` is the shape
//! index of a circle ([`S_0`]). Everything is dimensionless; `p` is per fate cycle.
//!
//! **Cut-off.** The paper applies the equations for `S_i < 6` only (Table 1;
//! its text says `≤ 6`, which differs on a set of measure zero): such elongated
//! cells "are not likely to divide anymore". At or above `s_max` (default 6)
//! both probabilities are 0. Zero is the natural value for division; for death,
//! form 1 there is already below `p^((6 − S_0)/(S_m − S_0))`, i.e. less than `p³`
//! for the paper's `S_m = 4.297`, which is negligible, so such cells are simply
//! left alone. A zero-area cell with a positive perimeter has `S = ∞` and falls
//! under the cut-off; a cell with `A = P = 0` has an undefined shape index and
//! also gets 0 (see [`common`](super::common)).
//!
//! Death uses the exponential form 1 by default, as in the paper;
//! `death_form: logistic` selects `1/(1 + (1/p − 1)(1/p)^((S_i − S_m)/S_0))`. The min(1, ·)
//! is not in Table 1 for this rule, but is a no-op there since `S_i ≥ S_0`
//! (isoperimetric inequality); it only guards inconsistent inputs.

use super::common::{bound_over, death_form_param, division, DeathForm, RuleInputs, NO_FATE, P_PARAM, S_0};
use tessera_core::fate::{CycleExtremes, FateContext, FateProbabilities, FateRule, ReferenceMeans};
use tessera_core::registry::{ParamSpec, Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "shape",
    description:
        "Table 1 shape rule (S = P/√A): round cells die more, elongated cells divide more; none for S ≥ s_max",
    params: &[
        P_PARAM,
        death_form_param(DeathForm::Exponential),
        ParamSpec::new(
            "s_max",
            6.0,
            "1",
            "shape index at and above which cells neither die nor divide",
        )
        .at_least(S_0),
    ],
};

/// The rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeFate {
    /// Baseline probability per fate cycle, in `[0, 1]`.
    pub p: f64,
    /// Death form (default [`DeathForm::Exponential`]).
    pub death_form: DeathForm,
    /// Cut-off shape index (default 6).
    pub s_max: f64,
}

impl ShapeFate {
    /// Probabilities for a cell with these inputs.
    pub fn probabilities_of(&self, x: &RuleInputs) -> FateProbabilities {
        let s = x.shape();
        // An undefined (NaN) shape index is left alone, too.
        if s.is_nan() || s >= self.s_max {
            return NO_FATE;
        }
        let sm = x.means.shape;
        FateProbabilities {
            death: self.death_form.death(self.p, s, S_0, sm),
            division: division(self.p, s, S_0, sm),
        }
    }
}

/// Factory: reads `p`, `death_form` (which must be exactly 1 or 2) and `s_max`.
pub fn build(params: &Params) -> Result<Box<dyn FateRule>, Vec<String>> {
    let death_form = DeathForm::from_params(INFO.name, params).map_err(|e| vec![e])?;
    Ok(Box::new(ShapeFate {
        p: params.get("p"),
        death_form,
        s_max: params.get("s_max"),
    }))
}

impl FateRule for ShapeFate {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
        self.probabilities_of(&RuleInputs::from_context(ctx))
    }

    /// Both forms are monotone in `S_i` below `s_max` (above it nothing
    /// happens): the formulas at the smallest shape index and at the largest
    /// one capped at `s_max`.
    fn cycle_bound(&self, e: &CycleExtremes, means: &ReferenceMeans, _a0: f64) -> Option<FateProbabilities> {
        let sm = means.shape;
        Some(bound_over(
            e.shape.0,
            e.shape.1.min(self.s_max),
            |s| self.death_form.death(self.p, s, S_0, sm),
            |s| division(self.p, s, S_0, sm),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fate::common::testutil::{
        any_p, bound_holds, cell, close, config, geq, is_prob, tissue, wide, PAPER_MEANS,
    };
    use proptest::prelude::*;
    use std::collections::BTreeMap;
    use tessera_core::fate::ReferenceMeans;

    const FORMS: [DeathForm; 2] = DeathForm::ALL;

    fn rule(p: f64, death_form: DeathForm) -> ShapeFate {
        ShapeFate {
            p,
            death_form,
            s_max: 6.0,
        }
    }

    /// A cell of area 1 has S = P.
    fn with_shape(s: f64, sm: f64) -> RuleInputs {
        RuleInputs {
            area: 1.0,
            perimeter: s,
            means: ReferenceMeans {
                area: 1.0,
                perimeter: 4.0,
                shape: sm,
            },
            reference_area: 1.0,
        }
    }

    #[test]
    fn mean_cell_gets_p() {
        for f in FORMS {
            for p in [0.0, 1e-8, 0.01, 0.5, 1.0] {
                let pr = rule(p, f).probabilities_of(&with_shape(4.297, 4.297));
                assert_eq!((pr.death, pr.division), (p, p), "{f:?} p={p}");
            }
        }
        // Through area and perimeter: A = 100, P = 42.97 → S = 4.297 up to rounding.
        let pr = rule(0.01, DeathForm::Exponential).probabilities_of(&cell(100.0, 42.97));
        assert!(
            close(pr.death, 0.01, 1e-12) && close(pr.division, 0.01, 1e-12),
            "{pr:?}"
        );
    }

    #[test]
    fn closed_form_points() {
        let (sm, p) = (PAPER_MEANS.shape, 0.25);
        let r = rule(p, DeathForm::Exponential);
        // Form 1 with e = 2 at S = S_0 + 2(S_m − S_0): p² = 1/16.
        let s = S_0 + 2.0 * (sm - S_0);
        assert!(s < 6.0);
        assert!(close(
            r.probabilities_of(&with_shape(s, sm)).death,
            1.0 / 16.0,
            1e-12
        ));
        // A circle (S = S_0): e = 0 → 1.
        assert_eq!(r.probabilities_of(&with_shape(S_0, sm)).death, 1.0);
        // Division at S = S_m + S_0 (e = −1): 1/(1 + 3·1/4) = 4/7; logistic death there 1/(1 + 3·4) = 1/13.
        let s = sm + S_0;
        assert!(s < 8.0);
        let wide_cut = ShapeFate { s_max: 8.0, ..r };
        assert!(close(
            wide_cut.probabilities_of(&with_shape(s, sm)).division,
            4.0 / 7.0,
            1e-12
        ));
        let logistic = ShapeFate {
            death_form: DeathForm::Logistic,
            ..wide_cut
        };
        assert!(close(
            logistic.probabilities_of(&with_shape(s, sm)).death,
            1.0 / 13.0,
            1e-12
        ));
    }

    #[test]
    fn cut_off_at_s_max() {
        for f in FORMS {
            let r = rule(0.01, f);
            let below = r.probabilities_of(&with_shape(5.999, 4.297));
            assert!(below.death > 0.0 && below.division > 0.01, "{below:?}");
            for s in [6.0, 6.001, 50.0, f64::INFINITY] {
                assert_eq!(r.probabilities_of(&with_shape(s, 4.297)), NO_FATE, "S = {s}");
            }
            // Just below the cut-off, form-1 death is already below p³ (see the module docs).
            if f == DeathForm::Exponential {
                assert!(below.death < 0.01f64.powi(3));
            }
            // A custom cut-off.
            let r7 = ShapeFate { s_max: 7.0, ..r };
            assert!(r7.probabilities_of(&with_shape(6.5, 4.297)).division > 0.0);
            assert_eq!(r7.probabilities_of(&with_shape(7.0, 4.297)), NO_FATE);
        }
    }

    #[test]
    fn degenerate_cells_are_left_alone() {
        let r = rule(0.5, DeathForm::Exponential);
        for (a, per) in [
            (0.0, 10.0),
            (0.0, 0.0),
            (-1.0, 4.0),
            (f64::NAN, 4.0),
            (1.0, f64::NAN),
        ] {
            assert_eq!(r.probabilities_of(&cell(a, per)), NO_FATE, "A = {a}, P = {per}");
        }
    }

    #[test]
    fn more_elongated_cells_die_less_and_divide_more() {
        for f in FORMS {
            let r = rule(0.01, f);
            let pr: Vec<_> = [S_0, 3.8, 4.0, 4.297, 4.6, 5.5]
                .iter()
                .map(|&s| r.probabilities_of(&with_shape(s, 4.297)))
                .collect();
            for w in pr.windows(2) {
                assert!(
                    w[0].death > w[1].death && w[0].division < w[1].division,
                    "{f:?} {w:?}"
                );
            }
        }
    }

    #[test]
    fn division_at_mean_plus_d_is_logistic_death_at_mean_minus_d() {
        let r = ShapeFate {
            s_max: 100.0,
            ..rule(0.05, DeathForm::Logistic)
        };
        for d in [0.25, 0.5, 1.0] {
            assert_eq!(
                r.probabilities_of(&with_shape(5.0 + d, 5.0)).division,
                r.probabilities_of(&with_shape(5.0 - d, 5.0)).death
            );
        }
    }

    #[test]
    fn factory_defaults_and_validation() {
        let params = Params::defaults(&INFO).unwrap();
        assert_eq!(
            (params.get("p"), params.choice("death_form"), params.get("s_max")),
            (0.01, "exponential", 6.0)
        );
        assert!(build(&params).is_ok());
        let given = BTreeMap::from([("death_form".to_string(), 3.0)]);
        let errs = Params::resolve(&INFO, &given).unwrap_err();
        assert!(
            errs[0].contains(
                "`shape.death_form` is a choice: write one of `exponential`, `logistic`; got the number 3"
            ),
            "{errs:?}"
        );
        let given = BTreeMap::from([("p".to_string(), 1.5), ("s_max".to_string(), 3.0)]);
        let errs = Params::resolve(&INFO, &given).unwrap_err();
        assert_eq!(errs.len(), 2, "{errs:?}");
        assert!(
            errs.iter()
                .any(|e| e.contains("`shape.p` = 1.5 is above its maximum 1")),
            "{errs:?}"
        );
        assert!(
            errs.iter()
                .any(|e| e.contains("`shape.s_max` = 3 is below its minimum")),
            "{errs:?}"
        );
    }

    fn inputs(a: f64, per: f64, sm: f64) -> RuleInputs {
        RuleInputs {
            area: a,
            perimeter: per,
            means: ReferenceMeans {
                area: 1.0,
                perimeter: 1.0,
                shape: sm,
            },
            reference_area: 1.0,
        }
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn no_cell_exceeds_the_cycle_bound(p in any_p(), s_max in 3.0..9.0f64, cells in tissue()) {
            for f in FORMS {
                let r = ShapeFate { s_max, ..rule(p, f) };
                let held = bound_holds(&r, |x| r.probabilities_of(x), &cells);
                prop_assert!(held.is_ok(), "{f:?} p {p} s_max {s_max}: {held:?}");
            }
        }

        #[test]
        fn probabilities_in_unit_interval(
            p in any_p(),
            a in wide(1e6),
            per in wide(1e4),
            sm in wide(1e3),
            s_max in S_0..1e4f64,
        ) {
            for f in FORMS {
                let r = ShapeFate { p, death_form: f, s_max };
                let pr = r.probabilities_of(&inputs(a, per, sm));
                prop_assert!(is_prob(pr.death) && is_prob(pr.division), "{f:?} {pr:?}");
            }
        }

        #[test]
        fn monotonic_in_shape_below_the_cut_off(
            p in any_p(),
            a in wide(1e6),
            x in wide(1e4),
            y in wide(1e4),
            sm in wide(1e3),
        ) {
            // S ∝ P at fixed area; a huge s_max keeps both cells below the cut-off.
            let (lo, hi) = if x <= y { (x, y) } else { (y, x) };
            for f in FORMS {
                let r = ShapeFate { p, death_form: f, s_max: f64::MAX };
                let (l, h) = (r.probabilities_of(&inputs(a, lo, sm)), r.probabilities_of(&inputs(a, hi, sm)));
                prop_assert!(geq(l.death, h.death) && geq(h.division, l.division), "{f:?} {l:?} {h:?}");
            }
        }
    }
}
