//! Shared pieces of the Table 1 rules: the two death forms, the division form,
//! the reference values `X_0`, and the numerically safe evaluation of all three.
//!
//! Notation of the paper: `X_i` the cell's value, `X_m` the relaxed mean
//! ([`ReferenceMeans`]), `X_0` the value of a circle, `p` the baseline
//! probability of a fate cycle.
//!
//! ```math
//! p_{death,1} = \min\!\left(1,\; p^{\frac{X_i - X_0}{X_m - X_0}}\right)
//! \qquad
//! p_{death,2} = \frac{1}{1 + \left(\frac1p - 1\right)\left(\frac1p\right)^{\frac{X_i - X_m}{X_0}}}
//! \qquad
//! p_{div} = \frac{1}{1 + \left(\frac1p - 1\right)\left(\frac1p\right)^{-\frac{X_i - X_m}{X_0}}}
//! ```
//!
//! These are the formulas of **Table 1** of the paper, not Eq. 2–4 of its
//! Methods text, which put the `1/p` into the exponent of `(1/p − 1)`; with that
//! reading a cell of mean size would not get `p`, which the text says it must.
//! At `X_i = X_m` every form gives exactly `p` (enforced, not left to rounding).
//! Larger `X_i` means lower death and higher division probability.
//!
//! # Reference values `X_0` (the cell property "if the cell was a circle")
//!
//! * area: `A_0` = [`FateContext::reference_area`] = domain area / N, the `A_0`
//!   of Eq. 1;
//! * perimeter: the circle of the cell's own area, `2√(π A_i)`, in the death
//!   exponent's numerator and the circle of the mean cell, `2√(π A_m)`, in its
//!   denominator and the division scale (see [`perimeter`](super::perimeter));
//! * shape: `S_0 = 2√π ≈ 3.545`, the shape index of any circle ([`S_0`]).
//!
//! # Numerics: every result is finite and in `[0, 1]`, for every input
//!
//! Every form is evaluated as a power `p^q` with `q` of a sign that keeps it
//! in `[0, 1]` (the logistic odds are `(1 − p)/p^(1 + e)`, see `logistic`), so
//! huge exponents, `p` near 0 or 1 and extreme ratios neither overflow nor
//! produce `NaN`. The conventions, in the order they are applied:
//!
//! 1. **Undefined input** — `NaN` in `p` or `X_i`, or a mean `X_m` or
//!    reference `X_0` that is not finite: probability **0**. A cell whose
//!    geometry cannot be evaluated is left alone.
//! 2. **`p = 0`** (or below): **0** — the rule is switched off. (Mathematically
//!    the `p → 0` limit of the logistic forms is 1 far below the mean; we do
//!    not follow it: a zero baseline means no fates.)
//! 3. **`p = 1`** (or above): **1**. Table 1 gives this directly:
//!    `1/p − 1 = 0` in the logistic forms and `1^e = 1` in the steep form.
//! 4. **`X_i = X_m`**: exactly **`p`**.
//! 5. **Degenerate scale** — the steep form with `X_m − X_0 ≤ 0` (or overflowing),
//!    or a logistic form with `X_0 ≤ 0`: the exponent's denominator is zero or
//!    of the wrong sign. We use the limit of a vanishing positive denominator,
//!    a step at the mean: death is 1 below `X_m` and 0 above it (division the
//!    other way round), and `p` at `X_m` (rule 4). This is continuous with
//!    tiny positive denominators, which give the same step numerically, and it
//!    keeps the monotonic direction of the rule.
//! 6. Infinite `X_i` (e.g. the shape index of a zero-area cell) follows the
//!    limits: the exponent is `±∞` and the probability 0 or 1.
//!
//! [`FateContext::reference_area`]: tessera_core::fate::FateContext::reference_area

use std::f64::consts::PI;
use tessera_core::fate::{FateContext, FateProbabilities, ReferenceMeans};
use tessera_core::registry::{Choice, ParamSpec, Params};

/// `S_0 = 2√π`, the shape index `P/√A` of a circle (the smallest possible).
pub const S_0: f64 = 3.544_907_701_811_031_8;

/// The baseline probability parameter `p` shared by every rule. The default 0.01 per
/// cycle keeps every rule within ±10 % of N_start in the homeostasis runs (book,
/// "Homeostasis").
pub const P_PARAM: ParamSpec = ParamSpec::new(
    "p",
    0.01,
    "1",
    "baseline probability per fate cycle (that of a cell at the mean, X_i = X_m)",
)
.range(0.0, 1.0);

/// No death and no division.
pub const NO_FATE: FateProbabilities = FateProbabilities {
    death: 0.0,
    division: 0.0,
};

/// What the Table 1 rules read about one cell: a plain, constructible copy of
/// the relevant parts of a [`FateContext`], so the rules are pure functions of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RuleInputs {
    /// Cell area `A_i` (µm²).
    pub area: f64,
    /// Cell perimeter `P_i` (µm).
    pub perimeter: f64,
    /// `X_m`: means of the relaxed initial tissue.
    pub means: ReferenceMeans,
    /// `A_0` = domain area / N (µm²).
    pub reference_area: f64,
}

impl RuleInputs {
    /// Copy the inputs out of an engine context.
    pub fn from_context(ctx: &FateContext<'_>) -> Self {
        RuleInputs {
            area: ctx.geometry.area,
            perimeter: ctx.geometry.perimeter,
            means: *ctx.means,
            reference_area: ctx.reference_area,
        }
    }

    /// The cell's shape index `S_i = P_i/√A_i` (see [`shape_index`]).
    pub fn shape(&self) -> f64 {
        shape_index(self.area, self.perimeter)
    }
}

/// Shape index `P/√A`. `A = 0` with `P > 0` gives `+∞`; `A = P = 0` or `A < 0` gives `NaN`.
pub fn shape_index(area: f64, perimeter: f64) -> f64 {
    perimeter / area.sqrt()
}

/// `2√(π a)`, the perimeter of a circle of area `a` (µm for µm²).
pub fn circle_perimeter(a0: f64) -> f64 {
    2.0 * (PI * a0).sqrt()
}

/// Which of the two death forms of Table 1 a rule uses (the choice
/// `death_form`, [`DEATH_FORMS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeathForm {
    /// Form 1, `min(1, p^((X_i − X_0)/(X_m − X_0)))`: exponential in `X_i`,
    /// capped at 1 — the paper's "steeper of the two equations".
    Exponential,
    /// Form 2, the logistic `1/(1 + (1/p − 1)(1/p)^((X_i − X_m)/X_0))`.
    Logistic,
}

/// The options of the `death_form` choice, in Table 1's order.
pub const DEATH_FORMS: &[Choice] = &[
    Choice {
        name: DeathForm::Exponential.name(),
        description: "Table 1's form 1, min(1, p^((X−X0)/(Xm−X0))), an exponential in X capped at 1 (the paper's steeper form)",
    },
    Choice {
        name: DeathForm::Logistic.name(),
        description: "Table 1's form 2, 1/(1 + (1/p − 1)(1/p)^((X−Xm)/X0)), a logistic in (X−Xm)/X0",
    },
];

impl DeathForm {
    /// Both forms, in Table 1's order.
    pub const ALL: [DeathForm; 2] = [DeathForm::Exponential, DeathForm::Logistic];

    /// The name a scenario writes for this form.
    pub const fn name(self) -> &'static str {
        match self {
            DeathForm::Exponential => "exponential",
            DeathForm::Logistic => "logistic",
        }
    }

    /// The form of a rule's resolved `death_form` choice. `Params` only lets
    /// the names of [`DEATH_FORMS`] through; any other is an error, not a panic.
    pub fn from_params(rule: &str, params: &Params) -> Result<Self, String> {
        let name = params.choice("death_form");
        DeathForm::ALL
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| format!("`{rule}.death_form`: no death form is called `{name}`"))
    }

    /// Death probability of a cell with value `x`, circle value `x0`, mean `xm`.
    pub fn death(self, p: f64, x: f64, x0: f64, xm: f64) -> f64 {
        match self {
            DeathForm::Exponential => death_exponential(p, x, x0, xm),
            DeathForm::Logistic => death_logistic(p, x, x0, xm),
        }
    }
}

/// The `death_form` parameter spec with the given default form.
pub const fn death_form_param(default: DeathForm) -> ParamSpec {
    ParamSpec::choice(
        "death_form",
        default.name(),
        DEATH_FORMS,
        "the death probability form of Table 1",
    )
}

/// Rules 1–3 of the module docs: `Some(result)` if `p` or an undefined input decides it.
fn decided_by_p(p: f64, x: f64, x0: f64, xm: f64) -> Option<f64> {
    let undefined = p.is_nan() || x.is_nan() || !x0.is_finite() || !xm.is_finite();
    if undefined || p <= 0.0 {
        Some(0.0)
    } else if p >= 1.0 {
        Some(1.0)
    } else {
        None
    }
}

/// Step at the mean (rule 5): 1 below `xm`, 0 above (`x != xm` here).
fn step_below(x: f64, xm: f64) -> f64 {
    if x < xm {
        1.0
    } else {
        0.0
    }
}

/// Form 1, exponential: `min(1, p^((x − x0)/(xm − x0)))`, with the conventions of the module docs.
pub fn death_exponential(p: f64, x: f64, x0: f64, xm: f64) -> f64 {
    if let Some(v) = decided_by_p(p, x, x0, xm) {
        return v;
    }
    if x == xm {
        return p;
    }
    let denom = xm - x0;
    if !(denom > 0.0 && denom.is_finite()) {
        return step_below(x, xm);
    }
    // Never NaN: x is not NaN, x0 and denom are finite and denom > 0.
    let e = (x - x0) / denom;
    // p in (0, 1): p^e is in (0, 1] for e ≥ 0, 0 for e = +∞, > 1 (capped) for e < 0.
    p.powf(e).min(1.0)
}

/// The larger of the two rule probabilities at the ends of `[lo, hi]`, for
/// each of death and division: a bound over the interval for forms that are
/// monotone in `x` (both death forms, division, the step), whichever way
/// they run ([`tessera_core::fate::FateRule::cycle_bound`]).
pub fn bound_over(
    lo: f64,
    hi: f64,
    death: impl Fn(f64) -> f64,
    division: impl Fn(f64) -> f64,
) -> FateProbabilities {
    FateProbabilities {
        death: death(lo).max(death(hi)),
        division: division(lo).max(division(hi)),
    }
}

/// Form 2: `1/(1 + (1/p − 1)(1/p)^((x − xm)/x0))`.
pub fn death_logistic(p: f64, x: f64, x0: f64, xm: f64) -> f64 {
    if let Some(v) = decided_by_p(p, x, x0, xm) {
        return v;
    }
    logistic(p, x - xm, x0)
}

/// Division: `1/(1 + (1/p − 1)(1/p)^(−(x − xm)/x0))`, the mirror image of form 2.
pub fn division(p: f64, x: f64, x0: f64, xm: f64) -> f64 {
    if let Some(v) = decided_by_p(p, x, x0, xm) {
        return v;
    }
    logistic(p, xm - x, x0)
}

/// `1/(1 + (1/p − 1)(1/p)^(d/x0))` for `p` in `(0, 1)`, finite `x0` and non-`NaN` `d`.
///
/// With `q = 1 + d/x0` the odds are `(1/p − 1)(1/p)^(q − 1) = (1 − p)/p^q`, so
///
/// ```text
/// q ≥ 0:  p^q / (p^q + (1 − p))       with p^q      in [0, 1]
/// q < 0:  1 / (1 + (1 − p)·p^(−q))    with p^(−q)   in [0, 1]
/// ```
///
/// Neither branch can overflow or divide by zero, `q = ±∞` gives 0 or 1, and
/// the result is monotonic in `q` up to rounding; near the mean `q` rounds to
/// exactly 1 and the value to `p`, with no jump at the `d = 0` short cut.
fn logistic(p: f64, d: f64, x0: f64) -> f64 {
    if d == 0.0 {
        return p;
    }
    let e = if x0 > 0.0 {
        d / x0
    } else if d > 0.0 {
        f64::INFINITY
    } else {
        f64::NEG_INFINITY
    };
    let q = 1.0 + e;
    if q >= 0.0 {
        let t = p.powf(q);
        t / (t + (1.0 - p))
    } else {
        1.0 / (1.0 + (1.0 - p) * p.powf(-q))
    }
}

#[cfg(test)]
pub(crate) mod testutil {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    /// The relaxed means of the paper (§ Results): A_m = 105.7 µm², P_m = 44.11 µm, S_m = 4.297.
    pub const PAPER_MEANS: ReferenceMeans = ReferenceMeans {
        area: 105.7,
        perimeter: 44.11,
        shape: 4.297,
    };

    /// Inputs of a cell with the given area and perimeter in the paper's tissue (A_0 = 100 µm²).
    pub fn cell(area: f64, perimeter: f64) -> RuleInputs {
        RuleInputs {
            area,
            perimeter,
            means: PAPER_MEANS,
            reference_area: 100.0,
        }
    }

    /// Whether `x` is a valid probability.
    pub fn is_prob(x: f64) -> bool {
        (0.0..=1.0).contains(&x)
    }

    /// `a ≥ b` up to a few ulps (the exact-`p` value at the mean may sit an ulp off the curve).
    pub fn geq(a: f64, b: f64) -> bool {
        a >= b || b - a <= 8.0 * f64::EPSILON * b.abs()
    }

    /// `p` over `[0, 1]`, with the endpoints, subnormals and both log-scale tails.
    pub fn any_p() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(0.0),
            Just(1.0),
            Just(f64::MIN_POSITIVE),
            Just(5e-324),
            Just(1.0 - f64::EPSILON),
            0.0..=1.0f64,
            (-320.0..0.0f64).prop_map(|e| 10f64.powf(e)),
            (-16.0..0.0f64).prop_map(|e| 1.0 - 10f64.powf(e)),
        ]
    }

    /// Non-negative values up to `max`, log-distributed, with 0 and `max`.
    pub fn wide(max: f64) -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(0.0),
            Just(max),
            0.0..=max,
            (-300.0..max.log10()).prop_map(|e| 10f64.powf(e)),
        ]
    }

    /// Cells of a tissue for [`bound_holds`]: 1–12 cells, areas up to 10⁴ µm²
    /// (zero included) and perimeters up to 10³ µm, log-spread.
    pub fn tissue() -> impl Strategy<Value = Vec<(f64, f64)>> {
        proptest::collection::vec((wide(1e4), wide(1e3)), 1..12)
    }

    /// Whether every cell's probabilities lie at or below `rule`'s inflated
    /// cycle bound for these cells (the engine's use of it), with the
    /// paper's means and `A_0 = 100 µm²`; the first offending cell if not.
    pub fn bound_holds(
        rule: &dyn tessera_core::fate::FateRule,
        probs: impl Fn(&RuleInputs) -> FateProbabilities,
        cells: &[(f64, f64)],
    ) -> Result<(), String> {
        let ext = cells
            .iter()
            .fold(tessera_core::fate::CycleExtremes::EMPTY, |e, &(a, p)| {
                e.with(a, p, shape_index(a, p))
            });
        let Some(b) = rule.cycle_bound(&ext, &PAPER_MEANS, 100.0) else {
            return Err("no bound".into());
        };
        let b = b.inflated();
        for &(a, p) in cells {
            let x = probs(&cell(a, p));
            if !(x.death <= b.death && x.division <= b.division) {
                return Err(format!(
                    "cell (A {a}, P {p}): {x:?} above the bound {b:?} of {ext:?}"
                ));
            }
        }
        Ok(())
    }

    /// Fixed proptest configuration: 2000 cases, fixed seed, no regression files written.
    pub fn config() -> ProptestConfig {
        ProptestConfig {
            cases: 2000,
            failure_persistence: None,
            rng_seed: RngSeed::Fixed(0x7e55_e7a0),
            ..ProptestConfig::default()
        }
    }

    /// Relative closeness.
    pub fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs()) || a == b
    }
}

#[cfg(test)]
mod tests {
    use super::testutil::*;
    use super::*;
    use proptest::prelude::*;

    /// `(p, x, x0, xm) -> probability`.
    type Form = fn(f64, f64, f64, f64) -> f64;
    const FORMS: [Form; 3] = [death_exponential, death_logistic, division];

    #[test]
    fn s0_is_the_circle_shape_index() {
        assert_eq!(S_0, 2.0 * PI.sqrt());
        // A circle of radius r: P/√A = 2πr/(r√π) = 2√π.
        let r = 3.7;
        assert!(close(shape_index(PI * r * r, 2.0 * PI * r), S_0, 1e-15));
        assert!(close(circle_perimeter(PI * r * r), 2.0 * PI * r, 1e-15));
    }

    #[test]
    fn every_form_gives_p_at_the_mean() {
        for p in [1e-300, 1e-6, 0.01, 0.3, 0.5, 0.9, 1.0 - 1e-12] {
            for (x0, xm) in [
                (100.0, 105.7),
                (35.449, 44.11),
                (S_0, 4.297),
                (1.0, 1.0),
                (0.0, 5.0),
            ] {
                for f in FORMS {
                    assert_eq!(f(p, xm, x0, xm), p, "p={p} x0={x0} xm={xm}");
                }
            }
        }
    }

    #[test]
    fn closed_form_values() {
        // Logistic with p = 1/2: 1/(1 + 2^e). e = (x − xm)/x0 = ±1 → 1/3, 2/3.
        assert!(close(death_logistic(0.5, 200.0, 100.0, 100.0), 1.0 / 3.0, 1e-15));
        assert!(close(death_logistic(0.5, 0.0, 100.0, 100.0), 2.0 / 3.0, 1e-15));
        // p = 0.1: 1/p − 1 = 9, 1/p = 10; e = 1 → 1/91, e = −1 → 1/1.9.
        assert!(close(death_logistic(0.1, 150.0, 50.0, 100.0), 1.0 / 91.0, 1e-14));
        assert!(close(death_logistic(0.1, 50.0, 50.0, 100.0), 1.0 / 1.9, 1e-14));
        assert!(close(division(0.1, 150.0, 50.0, 100.0), 1.0 / 1.9, 1e-14));
        assert!(close(division(0.1, 50.0, 50.0, 100.0), 1.0 / 91.0, 1e-14));
        // e = −1 exactly: (1/p − 1)·p = 1 − p, so 1/(2 − p).
        assert!(close(death_logistic(0.2, 0.0, 10.0, 10.0), 1.0 / 1.8, 1e-15));
        // Steep, x0 = 20, xm = 30, p = 0.1: e = (x − 20)/10.
        assert!(close(death_exponential(0.1, 40.0, 20.0, 30.0), 0.01, 1e-14)); // e = 2
        assert!(close(
            death_exponential(0.1, 25.0, 20.0, 30.0),
            0.1f64.sqrt(),
            1e-14
        )); // e = 1/2
        assert_eq!(death_exponential(0.1, 20.0, 20.0, 30.0), 1.0); // e = 0
        assert_eq!(death_exponential(0.1, 10.0, 20.0, 30.0), 1.0); // e = −1: 10, capped
    }

    #[test]
    fn division_mirrors_the_logistic_death() {
        for p in [1e-9, 0.01, 0.5, 0.97] {
            for d in [0.5, 1.0, 25.0, 400.0] {
                let (x0, xm) = (100.0, 200.0);
                assert_eq!(division(p, xm + d, x0, xm), death_logistic(p, xm - d, x0, xm));
                assert_eq!(division(p, xm - d, x0, xm), death_logistic(p, xm + d, x0, xm));
            }
        }
    }

    #[test]
    fn monotonic_directions() {
        let xs = [0.0, 10.0, 50.0, 99.0, 100.0, 101.0, 150.0, 400.0, 1e5];
        for p in [1e-6, 0.01, 0.5, 0.9] {
            for w in xs.windows(2) {
                let (a, b) = (w[0], w[1]);
                // Non-increasing death and non-decreasing division everywhere ...
                assert!(death_logistic(p, a, 50.0, 100.0) >= death_logistic(p, b, 50.0, 100.0));
                assert!(death_exponential(p, a, 20.0, 100.0) >= death_exponential(p, b, 20.0, 100.0));
                assert!(division(p, a, 50.0, 100.0) <= division(p, b, 50.0, 100.0));
            }
            // ... and strict where the curves are not saturated.
            assert!(death_logistic(p, 90.0, 50.0, 100.0) > death_logistic(p, 110.0, 50.0, 100.0));
            assert!(death_exponential(p, 90.0, 20.0, 100.0) > death_exponential(p, 110.0, 20.0, 100.0));
            assert!(division(p, 90.0, 50.0, 100.0) < division(p, 110.0, 50.0, 100.0));
        }
    }

    #[test]
    fn endpoints_of_p() {
        for f in FORMS {
            for x in [0.0, 1.0, 100.0, 1e9, f64::INFINITY, f64::NEG_INFINITY] {
                assert_eq!(f(0.0, x, 20.0, 100.0), 0.0);
                assert_eq!(f(1.0, x, 20.0, 100.0), 1.0);
            }
        }
    }

    #[test]
    fn nan_inputs_give_zero() {
        let n = f64::NAN;
        for f in FORMS {
            for args in [
                [n, 1.0, 2.0, 3.0],
                [0.5, n, 2.0, 3.0],
                [0.5, 1.0, n, 3.0],
                [0.5, 1.0, 2.0, n],
                [1.0, n, 2.0, 3.0],
            ] {
                assert_eq!(f(args[0], args[1], args[2], args[3]), 0.0, "{args:?}");
            }
            // So are infinite means and reference values, whatever X_i is.
            for inf in [f64::INFINITY, f64::NEG_INFINITY] {
                assert_eq!(f(0.5, inf, 2.0, inf), 0.0);
                assert_eq!(f(0.5, 3.0, 2.0, inf), 0.0);
                assert_eq!(f(0.5, 3.0, inf, 4.0), 0.0);
                assert_eq!(f(0.5, 4.0, inf, 4.0), 0.0);
            }
        }
    }

    #[test]
    fn degenerate_scales_fall_back_to_a_step_at_the_mean() {
        let p = 0.01;
        // Steep form with xm = x0 (zero denominator), xm < x0, and an overflowing denominator.
        for (x0, xm) in [(100.0, 100.0), (120.0, 100.0), (-f64::MAX, f64::MAX / 2.0)] {
            assert_eq!(death_exponential(p, xm * 0.99, x0, xm), 1.0);
            assert_eq!(death_exponential(p, xm, x0, xm), p);
            assert_eq!(death_exponential(p, xm * 1.01, x0, xm), 0.0);
        }
        // ... which is the limit of a vanishing positive denominator.
        assert!(death_exponential(p, 99.0, 100.0 - 1e-9, 100.0) == 1.0);
        assert!(death_exponential(p, 101.0, 100.0 - 1e-9, 100.0) < 1e-300);
        // Logistic forms with x0 = 0 or x0 < 0.
        for x0 in [0.0, -5.0] {
            assert_eq!(death_logistic(p, 99.0, x0, 100.0), 1.0);
            assert_eq!(death_logistic(p, 100.0, x0, 100.0), p);
            assert_eq!(death_logistic(p, 101.0, x0, 100.0), 0.0);
            assert_eq!(division(p, 99.0, x0, 100.0), 0.0);
            assert_eq!(division(p, 101.0, x0, 100.0), 1.0);
        }
        // ... the limit of x0 → 0+.
        assert_eq!(death_logistic(p, 101.0, 1e-300, 100.0), 0.0);
        assert_eq!(death_logistic(p, 99.0, 1e-300, 100.0), 1.0);
    }

    #[test]
    fn huge_exponents_saturate_without_nan() {
        for p in [f64::MIN_POSITIVE, 1e-300, 0.5, 1.0 - f64::EPSILON] {
            assert_eq!(death_logistic(p, 1e300, 1e-300, 0.0), 0.0);
            assert_eq!(death_logistic(p, -1e300, 1e-300, 0.0), 1.0);
            assert_eq!(division(p, 1e300, 1e-300, 0.0), 1.0);
            assert_eq!(division(p, -1e300, 1e-300, 0.0), 0.0);
            assert_eq!(death_exponential(p, 1e300, 0.0, 1e-300), 0.0);
            assert_eq!(death_exponential(p, -1e300, 0.0, 1e-300), 1.0);
            assert_eq!(death_exponential(p, f64::INFINITY, 0.0, 1.0), 0.0);
            assert_eq!(death_exponential(p, f64::NEG_INFINITY, 0.0, 1.0), 1.0);
        }
    }

    #[test]
    fn death_form_is_a_choice_of_the_two_forms_by_name() {
        use std::collections::BTreeMap;
        use tessera_core::registry::{ParamValue, PluginInfo};
        const INFO: PluginInfo = PluginInfo {
            name: "area",
            description: "",
            params: &[death_form_param(DeathForm::Logistic)],
        };
        assert_eq!(DEATH_FORMS.len(), DeathForm::ALL.len());
        for (f, c) in DeathForm::ALL.into_iter().zip(DEATH_FORMS) {
            assert_eq!(f.name(), c.name);
            let given = BTreeMap::from([("death_form".to_string(), ParamValue::from(c.name))]);
            let params = Params::resolve(&INFO, &given).unwrap();
            assert_eq!(DeathForm::from_params("area", &params), Ok(f));
        }
        let default = Params::defaults(&INFO).unwrap();
        assert_eq!(DeathForm::from_params("area", &default), Ok(DeathForm::Logistic));
        for bad in [ParamValue::from(2.0), ParamValue::from("steep")] {
            let given = BTreeMap::from([("death_form".to_string(), bad)]);
            let errs = Params::resolve(&INFO, &given).unwrap_err();
            assert!(
                errs.len() == 1
                    && errs[0]
                        .contains("`area.death_form` is a choice: write one of `exponential`, `logistic`"),
                "{errs:?}"
            );
        }
    }

    /// The paper's form 1 for death with the logistic division can give a
    /// cell less than `2p` in all, which the logistic pair cannot
    /// (`logistic_pair_gives_every_cell_at_least_2p`): for small `p` the
    /// sum is about `p(e^{−b u} + e^{a u})` with `u = S − S_m`,
    /// `a = ln(1/p)/S_0` and `b = ln(1/p)/(S_m − S_0)`, smallest at
    /// `u* = ln(b/a)/(a + b)`. At the adopted `p = 3.3 × 10⁻⁷` and the
    /// paper's `S_m = 4.297` that is `u* ≈ 0.0645` and a sum of about
    /// `0.795 × 2p` (the numbers worked by hand: `a = 4.210`, `b = 19.84`,
    /// `e^{−1.279} + e^{0.2714} = 0.2783 + 1.3118`). The bounds 0.78–0.81
    /// allow for the logistic's small-`p` approximation.
    #[test]
    fn form_one_with_division_can_fall_below_2p() {
        let (p, sm) = (3.3e-7, 4.297);
        let s = sm + 0.0645;
        let sum = death_exponential(p, s, S_0, sm) + division(p, s, S_0, sm);
        let ratio = sum / (2.0 * p);
        assert!((0.78..0.81).contains(&ratio), "{ratio}");
    }

    proptest! {
        #![proptest_config(config())]

        /// Claim H3 of the paper (book, Calibration, "Every claim that
        /// fails under the adopted set") asks for the random rule to turn
        /// over more cells than the shape rule. Under the logistic pair no
        /// cell gets less than the random rule's `p + p`, whatever its `X`:
        /// with `c = 1/p − 1` and `y = (1/p)^{(X − X_m)/X_0}` the sum is
        /// `1/(1 + c y) + 1/(1 + c/y)`, unchanged by `y → 1/y`, with its one
        /// critical point at `y = 1` (value `2/(1 + c) = 2p`), a minimum for
        /// `c > 1`, that is `p < 1/2`. The tolerance, 1e-12 relative, is
        /// rounding in `powf` near `y = 1`.
        #[test]
        fn logistic_pair_gives_every_cell_at_least_2p(
            p in prop_oneof![Just(0.5), Just(3.3e-7), Just(1e-300), (-300.0..-0.302f64).prop_map(|e| 10f64.powf(e))],
            x in wide(1e6),
            x0 in wide(1e6),
            xm in wide(1e6),
        ) {
            let (d, v) = (death_logistic(p, x, x0, xm), division(p, x, x0, xm));
            prop_assert!(d + v >= 2.0 * p * (1.0 - 1e-12), "p {p}: {d} + {v}");
            // With the sequential draw a cell's chance of an event is
            // d + v − dv, and dv = 1/(1 + c(y + 1/y) + c²) ≤ p² since
            // y + 1/y ≥ 2: the random rule's 2p − p² bounds it too.
            let random = 2.0 * p - p * p;
            prop_assert!(d + v - d * v >= random * (1.0 - 1e-12), "p {p}: {d}, {v}");
        }

        #[test]
        fn forms_are_probabilities_for_wide_inputs(p in any_p(), x in wide(1e6), x0 in wide(1e6), xm in wide(1e6)) {
            for f in FORMS {
                let v = f(p, x, x0, xm);
                prop_assert!(is_prob(v), "{v}");
            }
        }

        #[test]
        fn forms_are_probabilities_for_any_f64(
            p in proptest::num::f64::ANY,
            x in proptest::num::f64::ANY,
            x0 in proptest::num::f64::ANY,
            xm in proptest::num::f64::ANY,
        ) {
            for f in FORMS {
                let v = f(p, x, x0, xm);
                prop_assert!(is_prob(v), "{v}");
            }
        }

        #[test]
        fn forms_are_monotonic(p in any_p(), a in wide(1e6), b in wide(1e6), x0 in wide(1e6), xm in wide(1e6)) {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            prop_assert!(geq(death_exponential(p, lo, x0, xm), death_exponential(p, hi, x0, xm)));
            prop_assert!(geq(death_logistic(p, lo, x0, xm), death_logistic(p, hi, x0, xm)));
            prop_assert!(geq(division(p, hi, x0, xm), division(p, lo, x0, xm)));
        }

        #[test]
        fn division_is_the_mirror_of_logistic_death(
            p in any_p(),
            m in 0u32..(1 << 20),
            d in 0u32..(1 << 20),
            k in -60i32..20,
            x0 in wide(1e6),
        ) {
            // Dyadic xm and d, so xm ± d are exact and the exponents are exact negatives.
            let scale = 2f64.powi(k);
            let (xm, d) = (f64::from(m) * scale, f64::from(d) * scale);
            prop_assert_eq!(division(p, xm + d, x0, xm), death_logistic(p, xm - d, x0, xm));
            prop_assert_eq!(division(p, xm - d, x0, xm), death_logistic(p, xm + d, x0, xm));
        }
    }
}
