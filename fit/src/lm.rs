//! Bounded Levenberg–Marquardt least squares.
//!
//! Minimises `S(p) = Σᵢ rᵢ(p)²` subject to `p ≥ lower` (upper bounds are
//! +∞ for every parameter of the models). Each iteration:
//!
//! 1. the Jacobian `J` is taken by forward differences (steps into the
//!    feasible side);
//! 2. a parameter on its bound whose gradient `g = Jᵀr` pushes it outward is
//!    *pegged* (held fixed this iteration); the others are free;
//! 3. the damped normal equations `(J_fᵀJ_f + λ diag(J_fᵀJ_f)) δ = −g_f` are
//!    solved by Cholesky (Marquardt's scaling makes the step invariant to the
//!    units of each parameter);
//! 4. `p + δ` is projected onto the box; the step is accepted when the actual
//!    decrease of `S` is at least 10⁻⁴ of the decrease the linear model
//!    predicts for the projected step, and `λ` is updated by Nielsen's rule.
//!
//! It stops when the relative decrease of `S`, both actual and predicted, is
//! below `ftol`, when the scaled step is below `xtol`, when the projected
//! gradient vanishes, when `λ` grows past 10¹⁶ (no descent left at working
//! precision), or after `max_iterations` Jacobians — it cannot hang. A
//! residual vector with a non-finite entry counts as a failed step.
//!
//! This is the projected ("pegged-parameter") bounded LM of MINPACK's
//! descendants such as MPFIT; see the book page *Fitting* for why it was
//! chosen over a trust-region-reflective solver.

use nalgebra::{DMatrix, DVector};

/// Stopping tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmOptions {
    /// Cap on Jacobian evaluations (iterations).
    pub max_iterations: usize,
    /// Relative decrease of `S` (actual and predicted) below which it stops.
    pub ftol: f64,
    /// Scaled step `max |δⱼ| / max(|pⱼ|, typⱼ)` below which it stops.
    pub xtol: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iterations: 200,
            ftol: 1e-12,
            xtol: 1e-12,
        }
    }
}

/// The outcome of one minimisation.
#[derive(Clone, Debug, PartialEq)]
pub struct LmResult {
    /// The parameters found.
    pub params: Vec<f64>,
    /// `S` at `params`.
    pub sse: f64,
    /// Jacobian evaluations used.
    pub iterations: usize,
    /// Whether a stopping test other than the iteration cap ended it.
    pub converged: bool,
}

/// A residual function: fills `out` with `r(p)`; the caller checks finiteness.
pub type Residuals<'a> = dyn Fn(&[f64], &mut [f64]) + 'a;

fn sum_sq(r: &[f64]) -> Option<f64> {
    let s: f64 = r.iter().map(|v| v * v).sum();
    s.is_finite().then_some(s)
}

/// Step for a finite difference in parameter `j`.
fn fd_step(p: f64, typ: f64, rel: f64) -> f64 {
    rel * p.abs().max(1e-3 * typ).max(f64::MIN_POSITIVE.sqrt())
}

/// The Jacobian `∂rᵢ/∂pⱼ` by finite differences. With `precise`, central
/// differences where the box allows and the one-sided second-order formula
/// `(−3 r(p) + 4 r(p+h) − r(p+2h)) / 2h` at a bound (both O(h²), ≈ 10⁻¹⁰
/// relative); otherwise forward differences into the box (≈ 10⁻⁸, enough
/// for the search). `None` if a perturbed residual is not finite.
pub fn jacobian(
    res: &Residuals<'_>,
    p: &[f64],
    r0: &[f64],
    lower: &[f64],
    typical: &[f64],
    precise: bool,
) -> Option<DMatrix<f64>> {
    let (n, m) = (r0.len(), p.len());
    let mut jac = DMatrix::zeros(n, m);
    let mut q = p.to_vec();
    let mut r1 = vec![0.0; n];
    let mut r2 = vec![0.0; n];
    for j in 0..m {
        let h = fd_step(p[j], typical[j], if precise { 6e-6 } else { 1.5e-8 });
        let central = precise && p[j] - h >= lower[j];
        q[j] = p[j] + h;
        res(&q, &mut r1);
        if central {
            q[j] = p[j] - h;
            res(&q, &mut r2);
        } else if precise {
            q[j] = p[j] + 2.0 * h;
            res(&q, &mut r2);
        }
        q[j] = p[j];
        for i in 0..n {
            let d = if central {
                (r1[i] - r2[i]) / (2.0 * h)
            } else if precise {
                (4.0 * r1[i] - 3.0 * r0[i] - r2[i]) / (2.0 * h)
            } else {
                (r1[i] - r0[i]) / h
            };
            if !d.is_finite() {
                return None;
            }
            jac[(i, j)] = d;
        }
    }
    Some(jac)
}

/// Minimise `Σ r(p)²` over `p ≥ lower` from `start`. `typical` gives each
/// parameter's magnitude (for finite-difference steps and the step test).
/// `n` is the number of residuals. Returns `None` if `r(start)` is not finite.
pub fn minimize(
    res: &Residuals<'_>,
    n: usize,
    start: &[f64],
    lower: &[f64],
    typical: &[f64],
    opts: &LmOptions,
) -> Option<LmResult> {
    let m = start.len();
    let mut p: Vec<f64> = start.iter().zip(lower).map(|(&v, &lo)| v.max(lo)).collect();
    let mut r = vec![0.0; n];
    res(&p, &mut r);
    let mut sse = sum_sq(&r)?;
    let mut lambda = 1e-3;
    let mut nu = 2.0;
    let mut r_new = vec![0.0; n];
    let mut iterations = 0;
    let mut converged = false;
    'outer: while iterations < opts.max_iterations {
        iterations += 1;
        if sse == 0.0 {
            converged = true;
            break;
        }
        let Some(jac) = jacobian(res, &p, &r, lower, typical, false) else {
            break;
        };
        let rv = DVector::from_column_slice(&r);
        let g = jac.tr_mul(&rv);
        let free: Vec<usize> = (0..m).filter(|&j| !(p[j] <= lower[j] && g[j] > 0.0)).collect();
        // Projected-gradient test, scale-free: |gⱼ| · max(|pⱼ|, typⱼ) relative to S.
        let pg = free
            .iter()
            .map(|&j| g[j].abs() * p[j].abs().max(typical[j]))
            .fold(0.0, f64::max);
        if free.is_empty() || pg <= 1e-14 * sse {
            converged = true;
            break;
        }
        let jf = jac.select_columns(free.iter());
        let a = jf.tr_mul(&jf);
        let gf = DVector::from_iterator(free.len(), free.iter().map(|&j| g[j]));
        let dmax = a.diagonal().max();
        loop {
            let mut damped = a.clone();
            for k in 0..free.len() {
                damped[(k, k)] += lambda * a[(k, k)].max(1e-12 * dmax).max(f64::MIN_POSITIVE);
            }
            let Some(chol) = damped.cholesky() else {
                lambda *= nu;
                nu *= 2.0;
                if lambda > 1e16 {
                    converged = true;
                    break 'outer;
                }
                continue;
            };
            let delta = chol.solve(&(-&gf));
            let mut trial = p.clone();
            for (k, &j) in free.iter().enumerate() {
                trial[j] = (p[j] + delta[k]).max(lower[j]);
            }
            let step = DVector::from_iterator(m, (0..m).map(|j| trial[j] - p[j]));
            res(&trial, &mut r_new);
            let new_sse = sum_sq(&r_new);
            let predicted_r = &rv + &jac * &step;
            let pred = sse - predicted_r.norm_squared();
            let accepted = match new_sse {
                Some(s) if pred > 0.0 => (sse - s) / pred > 1e-4,
                _ => false,
            };
            if accepted {
                let s = new_sse.unwrap_or(sse);
                let rho = (sse - s) / pred;
                let scaled_step = (0..m)
                    .map(|j| step[j].abs() / p[j].abs().max(typical[j]))
                    .fold(0.0, f64::max);
                let small_f = (sse - s) <= opts.ftol * sse && pred <= opts.ftol * sse;
                p = trial;
                std::mem::swap(&mut r, &mut r_new);
                sse = s;
                lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                if small_f || scaled_step <= opts.xtol {
                    converged = true;
                    break 'outer;
                }
                break;
            }
            lambda *= nu;
            nu *= 2.0;
            if lambda > 1e16 {
                converged = true;
                break 'outer;
            }
        }
    }
    Some(LmResult {
        params: p,
        sse,
        iterations,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_rosenbrock_and_respects_a_bound() {
        // Rosenbrock as least squares: r = (10 (p₁ − p₀²), 1 − p₀); minimum at (1, 1).
        let res = |p: &[f64], out: &mut [f64]| {
            out[0] = 10.0 * (p[1] - p[0] * p[0]);
            out[1] = 1.0 - p[0];
        };
        let r = minimize(
            &res,
            2,
            &[-1.2, 1.0],
            &[f64::NEG_INFINITY; 2],
            &[1.0, 1.0],
            &LmOptions::default(),
        )
        .unwrap();
        assert!(r.converged);
        assert!(
            (r.params[0] - 1.0).abs() < 1e-6 && (r.params[1] - 1.0).abs() < 1e-6,
            "{r:?}"
        );
        // With p₀ ≥ 1.5 the constrained minimum of (p₁ − p₀²)² and (1 − p₀)² is p₀ = 1.5, p₁ = 2.25.
        let r = minimize(
            &res,
            2,
            &[3.0, 1.0],
            &[1.5, f64::NEG_INFINITY],
            &[1.0, 1.0],
            &LmOptions::default(),
        )
        .unwrap();
        assert_eq!(r.params[0], 1.5, "{r:?}");
        assert!((r.params[1] - 2.25).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn stops_at_the_iteration_cap() {
        let res = |p: &[f64], out: &mut [f64]| {
            out[0] = 10.0 * (p[1] - p[0] * p[0]);
            out[1] = 1.0 - p[0];
        };
        let opts = LmOptions {
            max_iterations: 3,
            ..LmOptions::default()
        };
        let r = minimize(&res, 2, &[-1.2, 1.0], &[f64::NEG_INFINITY; 2], &[1.0, 1.0], &opts).unwrap();
        assert_eq!(r.iterations, 3);
        assert!(!r.converged);
        // A start where the residual is not finite is refused, not iterated.
        let nan = |_: &[f64], out: &mut [f64]| out[0] = f64::NAN;
        assert!(minimize(&nan, 1, &[1.0], &[0.0], &[1.0], &LmOptions::default()).is_none());
    }
}
