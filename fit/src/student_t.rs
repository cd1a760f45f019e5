//! Student-t quantiles for the confidence intervals.
//!
//! The CDF is `F(t; ν) = 1 − ½ I_{ν/(ν+t²)}(ν/2, ½)` for `t ≥ 0`, with the
//! regularized incomplete beta function `I_x(a, b)` evaluated by its
//! continued fraction (modified Lentz) and `ln Γ` by the Lanczos
//! approximation (g = 7, 9 terms, ≈ 1e-15 relative). The quantile inverts
//! the CDF by bisection on a bracket, so it cannot fail to converge; it is
//! checked against printed table values in the tests.

/// `ln Γ(x)` for `x > 0` (Lanczos, g = 7).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1−x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of the incomplete beta function (modified Lentz:
/// `h = ∏ (d c)` over the terms `1 + aₖ/(1 + aₖ₊₁/(…))`).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let nonzero = |v: f64| if v.abs() < TINY { TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / nonzero(1.0 - qab * x / qap);
    let mut h = d;
    // One Lentz step with coefficient `aa`; returns the factor applied to h.
    let step = |aa: f64, c: &mut f64, d: &mut f64| {
        *d = 1.0 / nonzero(1.0 + aa * *d);
        *c = nonzero(1.0 + aa / *c);
        *d * *c
    };
    for m in 1..=1000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        h *= step(m * (b - m) * x / ((qam + m2) * (a + m2)), &mut c, &mut d);
        let del = step(-(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)), &mut c, &mut d);
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Regularized incomplete beta function `I_x(a, b)`, `0 ≤ x ≤ 1`.
fn inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// Student-t CDF with `nu > 0` degrees of freedom.
pub fn cdf(t: f64, nu: f64) -> f64 {
    let tail = 0.5 * inc_beta(0.5 * nu, 0.5, nu / (nu + t * t));
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The `p` quantile (`0 < p < 1`) of Student's t with `nu > 0` degrees of
/// freedom, e.g. `quantile(0.975, ν)` for a two-sided 95 % interval.
/// Returns NaN for arguments outside those ranges.
pub fn quantile(p: f64, nu: f64) -> f64 {
    if !(p > 0.0 && p < 1.0 && nu > 0.0) {
        return f64::NAN;
    }
    if p < 0.5 {
        return -quantile(1.0 - p, nu);
    }
    // Bracket [0, hi] with cdf(hi) ≥ p, then bisect to the last bit.
    let mut hi = 1.0;
    while cdf(hi, nu) < p && hi < 1e300 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if cdf(mid, nu) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_printed_t_tables() {
        // Two-sided 95 % (p = 0.975) and 99 % (p = 0.995) critical values as
        // printed in standard t tables (3–4 significant digits).
        let table = [
            (1.0, 0.975, 12.706),
            (2.0, 0.975, 4.303),
            (3.0, 0.975, 3.182),
            (5.0, 0.975, 2.571),
            (10.0, 0.975, 2.228),
            (30.0, 0.975, 2.042),
            (100.0, 0.975, 1.984),
            (1.0, 0.995, 63.657),
            (10.0, 0.995, 3.169),
            (4.0, 0.95, 2.132),
        ];
        for (nu, p, want) in table {
            let got = quantile(p, nu);
            assert!((got - want).abs() < 6e-4, "t({p}, {nu}) = {got}, table {want}");
        }
        // Large ν tends to the normal quantile 1.959964.
        assert!((quantile(0.975, 1e7) - 1.959964).abs() < 1e-5);
        // Closed forms: ν = 1 is Cauchy (tan(π(p − ½))), ν = 2 is t = (2p−1)·√(2/(4p(1−p))).
        let p: f64 = 0.9;
        let cauchy = (std::f64::consts::PI * (p - 0.5)).tan();
        assert!((quantile(p, 1.0) - cauchy).abs() < 1e-10);
        let t2 = (2.0 * p - 1.0) * (2.0 / (4.0 * p * (1.0 - p))).sqrt();
        assert!((quantile(p, 2.0) - t2).abs() < 1e-10);
        assert!((quantile(0.1, 7.0) + quantile(0.9, 7.0)).abs() < 1e-12);
        assert!(quantile(1.5, 3.0).is_nan() && quantile(0.9, 0.0).is_nan());
    }
}
