//! # tessera-fit
//!
//! Fits the five viscoelastic models of Reddy & Katira's Table 2 to an energy
//! trace `E(t)` recorded under a constant strain rate, by bounded nonlinear
//! least squares, and judges each fit the way the paper does (adjusted R²
//! and 95 % confidence intervals no wider than the coefficient's order of
//! magnitude). No file IO, no printing: the `tessera fit` command
//! (`tessera_report::fit_report`) reads CSV files and writes `fit.json`.
//!
//! **May depend on:** no other workspace crate (`nalgebra`, `serde`).
//!
//! **Architecture invariant:** a fit never returns NaN silently: a
//! non-finite interval is `±∞` with a reason.
//!
//! ```
//! use tessera_fit::{fit_all, FitOptions};
//! // A Maxwell trace: μ = 2 pN/nm, η = 400 pN·Iter/nm at ε̇ = 2 nm/Iter.
//! let (mu, eta, rate) = (2.0, 400.0, 2.0);
//! let t: Vec<f64> = (0..200).map(|i| 5.0 * i as f64).collect();
//! let e: Vec<f64> = t
//!     .iter()
//!     .map(|&t| 0.5 * mu * (rate * eta / mu * (1.0 - (-mu * t / eta).exp())).powi(2))
//!     .collect();
//! let fits = fit_all(&t, &e, rate, &FitOptions::default())?;
//! let maxwell = &fits[0];
//! assert_eq!(maxwell.model, 1);
//! assert!((maxwell.param("mu").unwrap().value() - mu).abs() < 1e-6 * mu);
//! assert!((maxwell.tau_r.value - eta / mu).abs() < 1e-6 * eta / mu);
//! // Models 2, 4 and 5 draw the same curve with one parameter too many.
//! assert!(!fits[1].accepted && fits[1].reason.as_deref().unwrap().contains("unidentifiable"));
//! # Ok::<(), tessera_fit::FitError>(())
//! ```
//!
//! ## Units
//!
//! `t` (the x column) is in Iter, `E` in pN·nm (scale the y column before
//! calling, e.g. by `--energy-unit-pn-nm` in the CLI), the strain rate in
//! nm/Iter. Parameters come out in pN/nm, pN·Iter/nm and pN, τ_r in Iter;
//! [`units::UnitSystem`] converts to Pa, Pa·min and hours.
//!
//! ## What a [`ModelFit`] says
//!
//! Every parameter with its 95 % interval `value ± t₀.₉₇₅,ν · se` (Student-t
//! with ν = n − p degrees of freedom; `se` from `s² (JᵀJ)⁻¹`,
//! `s² = SSE/ν`). Where `JᵀJ` is singular in a parameter's direction
//! (structural unidentifiability) the interval is `(−∞, +∞)`; a parameter on
//! its bound is "fixed at bound" and has no interval (`ci95 = None`), as in
//! the paper's Supplementary Tables. `accepted` is the paper's test and
//! `reason` explains every failure of it.

pub mod lm;
pub mod model;
pub mod student_t;
pub mod units;

use model::{ParamInfo, Quantity, ShapeGuess, ViscoelasticModel};
use nalgebra::DMatrix;
use std::fmt;
pub use units::UnitSystem;

/// Fewest data points accepted (twice the largest number of parameters, so
/// every model keeps at least 3 degrees of freedom).
pub const MIN_POINTS: usize = 6;

/// Condition number of the column-scaled Jacobian above which a direction of
/// parameter space counts as undetermined (its singular value is then below
/// the finite-difference noise of the Jacobian, ≈ 10⁻¹⁰ relative, times 10²).
pub const SINGULAR_CONDITION: f64 = 1e8;

/// Options of a fit.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FitOptions {
    /// Confidence level of the intervals (0.95).
    pub confidence: f64,
    /// Smallest adjusted R² the acceptance test calls "high" (0.5: the paper
    /// accepts its perimeter-rule Maxwell fit at R² = 0.575).
    pub min_adj_r2: f64,
    /// Cap on Levenberg–Marquardt iterations per start (200).
    pub max_iterations: usize,
    /// Conversion to Pa, Pa·min and hours.
    pub units: UnitSystem,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            confidence: 0.95,
            min_adj_r2: 0.5,
            max_iterations: 200,
            units: UnitSystem::default(),
        }
    }
}

/// One thing wrong with the input of a fit. `index` is the 0-based data
/// point (the CLI turns it into file:line).
#[derive(Clone, Debug, PartialEq)]
pub enum InputProblem {
    /// Fewer than [`MIN_POINTS`] points.
    TooFewPoints {
        /// Points given.
        n: usize,
    },
    /// x and y differ in length.
    LengthMismatch {
        /// Length of x.
        x: usize,
        /// Length of y.
        y: usize,
    },
    /// A NaN or infinite value.
    NotFinite {
        /// `"x"` or `"y"`.
        column: &'static str,
        /// Data point.
        index: usize,
        /// The value.
        value: f64,
    },
    /// `x[index] ≤ x[index − 1]`.
    NotIncreasing {
        /// Data point.
        index: usize,
        /// `x[index − 1]`.
        previous: f64,
        /// `x[index]`.
        value: f64,
    },
    /// The first time is negative (t is the time since the strain started).
    NegativeTime {
        /// `x[0]`.
        value: f64,
    },
    /// Every y is the same: there is nothing to fit.
    ConstantY {
        /// The value.
        value: f64,
    },
    /// The strain rate is not a finite positive number.
    StrainRate {
        /// The value.
        value: f64,
    },
    /// An option out of range.
    Option {
        /// Option name.
        name: &'static str,
        /// The value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
}

impl InputProblem {
    /// The data point concerned, if any.
    pub fn index(&self) -> Option<usize> {
        match self {
            InputProblem::NotFinite { index, .. } | InputProblem::NotIncreasing { index, .. } => Some(*index),
            InputProblem::NegativeTime { .. } => Some(0),
            _ => None,
        }
    }
}

impl InputProblem {
    /// The message without the point number (for callers that name the point
    /// themselves, e.g. by file:line).
    pub fn message(&self) -> String {
        match self {
            InputProblem::TooFewPoints { n } => {
                format!("{n} data point(s); a fit needs at least {MIN_POINTS}")
            }
            InputProblem::LengthMismatch { x, y } => format!("x has {x} values but y has {y}"),
            InputProblem::NotFinite { column, value, .. } => {
                format!("{column} is {value}; every value must be finite")
            }
            InputProblem::NotIncreasing { previous, value, .. } => {
                format!("time (x) must increase strictly: {value} after {previous}")
            }
            InputProblem::NegativeTime { value } => format!(
                "the first time (x) is {value} < 0; x is the time since the strain started (shift it, e.g. --zero-at-first-row)"
            ),
            InputProblem::ConstantY { value } => {
                format!("every y is {value}: a constant trace has nothing to fit")
            }
            InputProblem::StrainRate { value } => {
                format!("strain rate {value}: expected a finite number > 0 (nm/Iter)")
            }
            InputProblem::Option { name, value, expected } => {
                format!("{name} = {value}: expected {expected}")
            }
        }
    }
}

impl fmt::Display for InputProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index() {
            Some(i) => write!(f, "point {i}: {}", self.message()),
            None => f.write_str(&self.message()),
        }
    }
}

/// Why a fit could not start.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FitError {
    /// The input is invalid; every problem found is listed.
    #[error("invalid fit input ({} problem(s)):\n{}", .0.len(), list(.0))]
    Invalid(Vec<InputProblem>),
}

fn list(problems: &[InputProblem]) -> String {
    problems
        .iter()
        .map(|p| format!("  - {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// A fitted value with its confidence interval.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// Best-fit value.
    pub value: f64,
    /// `(low, high)`; `±∞` where undetermined; `None` when the parameter is
    /// fixed at its bound.
    pub ci95: Option<(f64, f64)>,
    /// Unit.
    pub unit: &'static str,
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ParamFit {
    /// Name (`mu`, `eta`, `eta1`, `eta2`, `mu1`, `mu2`, `F`).
    pub name: &'static str,
    /// Its kind (decides its unit and conversions).
    pub quantity: Quantity,
    /// Value, interval and unit (pN/nm, pN·Iter/nm or pN).
    pub estimate: Estimate,
    /// On its lower bound at the optimum ("fixed at bound").
    pub at_bound: bool,
    /// The same in the converted units (Pa, Pa·min, µN·Iter/nm, …).
    pub converted: Vec<Estimate>,
}

impl ParamFit {
    /// Best-fit value in the fit unit.
    pub fn value(&self) -> f64 {
        self.estimate.value
    }
}

/// The fit of one model.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ModelFit {
    /// Table 2 number, 1–5.
    pub model: u8,
    /// snake_case name.
    pub name: &'static str,
    /// Parameters in the paper's order.
    pub params: Vec<ParamFit>,
    /// τ_r (Iter) with its interval (delta method; finite whenever τ_r is
    /// determined by the data, even if the parameters are not).
    pub tau_r: Estimate,
    /// τ_r in hours.
    pub tau_r_hours: Estimate,
    /// Adjusted R², `1 − (SSE/(n − p)) / (SST/(n − 1))`.
    pub adj_r2: f64,
    /// R², `1 − SSE/SST`.
    pub r2: f64,
    /// Sum of squared residuals, (pN·nm)².
    pub sse: f64,
    /// Data points.
    pub n: usize,
    /// Condition number of the column-scaled Jacobian of all parameters
    /// at the optimum (∞ if singular); above [`SINGULAR_CONDITION`] the
    /// model is unidentifiable on these data.
    pub condition_number: f64,
    /// LM iterations of the best start.
    pub iterations: usize,
    /// Whether the best start met a convergence test.
    pub converged: bool,
    /// The paper's acceptance test passed.
    pub accepted: bool,
    /// Why not accepted (every failed check, `; `-separated); `None` if accepted.
    pub reason: Option<String>,
    /// Strain rate, nm/Iter.
    pub strain_rate: f64,
}

impl ModelFit {
    /// The parameter called `name`.
    pub fn param(&self, name: &str) -> Option<&ParamFit> {
        self.params.iter().find(|p| p.name == name)
    }

    /// The model of Table 2 this is a fit of.
    pub fn model_def(&self) -> &'static dyn ViscoelasticModel {
        model::all()[usize::from(self.model - 1)]
    }

    /// The fitted `E(t)` (pN·nm) at `t` (Iter).
    pub fn predict(&self, t: f64) -> f64 {
        let p: Vec<f64> = self.params.iter().map(ParamFit::value).collect();
        self.model_def().energy(&p, t, self.strain_rate)
    }
}

/// Check the input; every problem is reported at once.
pub fn validate(x: &[f64], y: &[f64], strain_rate: f64, opts: &FitOptions) -> Result<(), FitError> {
    let mut problems = Vec::new();
    if x.len() != y.len() {
        problems.push(InputProblem::LengthMismatch {
            x: x.len(),
            y: y.len(),
        });
    }
    if x.len().min(y.len()) < MIN_POINTS {
        problems.push(InputProblem::TooFewPoints {
            n: x.len().min(y.len()),
        });
    }
    for (column, values) in [("x", x), ("y", y)] {
        for (index, &value) in values.iter().enumerate() {
            if !value.is_finite() {
                problems.push(InputProblem::NotFinite { column, index, value });
            }
        }
    }
    for index in 1..x.len() {
        let (previous, value) = (x[index - 1], x[index]);
        if previous.is_finite() && value.is_finite() && value <= previous {
            problems.push(InputProblem::NotIncreasing {
                index,
                previous,
                value,
            });
        }
    }
    if let Some(&x0) = x.first() {
        if x0 < 0.0 {
            problems.push(InputProblem::NegativeTime { value: x0 });
        }
    }
    if let Some(&y0) = y.first() {
        if y.len() >= 2 && y.iter().all(|&v| v == y0) {
            problems.push(InputProblem::ConstantY { value: y0 });
        }
    }
    if !(strain_rate.is_finite() && strain_rate > 0.0) {
        problems.push(InputProblem::StrainRate { value: strain_rate });
    }
    let options = [
        (
            "confidence",
            opts.confidence,
            opts.confidence > 0.0 && opts.confidence < 1.0,
            "0 < confidence < 1",
        ),
        (
            "min_adj_r2",
            opts.min_adj_r2,
            opts.min_adj_r2.is_finite(),
            "a finite number",
        ),
        (
            "max_iterations",
            opts.max_iterations as f64,
            opts.max_iterations >= 1,
            "at least 1",
        ),
        (
            "length_um",
            opts.units.length_um,
            opts.units.length_um.is_finite() && opts.units.length_um > 0.0,
            "a finite length > 0 (µm)",
        ),
        (
            "minutes_per_iter",
            opts.units.minutes_per_iter,
            opts.units.minutes_per_iter.is_finite() && opts.units.minutes_per_iter > 0.0,
            "a finite duration > 0 (minutes)",
        ),
    ];
    for (name, value, ok, expected) in options {
        if !ok {
            problems.push(InputProblem::Option {
                name,
                value,
                expected,
            });
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(FitError::Invalid(problems))
    }
}

/// Fit all five models of Table 2 to `y` (energy, pN·nm) against `x` (time,
/// Iter, strictly increasing, ≥ 0) at `strain_rate` (nm/Iter). Returns them
/// in Table 2 order. Never panics on bad data: invalid input is an
/// [`FitError::Invalid`] listing every problem; a model the data cannot
/// determine comes back with `accepted = false` and a reason.
pub fn fit_all(x: &[f64], y: &[f64], strain_rate: f64, opts: &FitOptions) -> Result<Vec<ModelFit>, FitError> {
    validate(x, y, strain_rate, opts)?;
    Ok(fit_scaled(&model::all(), x, y, strain_rate, opts))
}

/// Fit one model (see [`fit_all`]).
pub fn fit_model(
    model: &dyn ViscoelasticModel,
    x: &[f64],
    y: &[f64],
    strain_rate: f64,
    opts: &FitOptions,
) -> Result<ModelFit, FitError> {
    validate(x, y, strain_rate, opts)?;
    let mut fits = fit_scaled(&[model], x, y, strain_rate, opts);
    Ok(fits.remove(0))
}

/// Fit validated data in units of its largest |y|, so that energies near
/// the ends of the f64 range neither overflow nor underflow, then scale
/// back. Exact: at fixed τ_r every model's E is homogeneous of degree one
/// in its parameters (μ, η, F all scale with E), so fitting `y/Y` and
/// multiplying the parameters by `Y` is the same fit.
fn fit_scaled(
    models: &[&dyn ViscoelasticModel],
    x: &[f64],
    y: &[f64],
    rate: f64,
    opts: &FitOptions,
) -> Vec<ModelFit> {
    let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let yn: Vec<f64> = y.iter().map(|v| v / scale).collect();
    let guess = shape_guess(x, &yn);
    models
        .iter()
        .map(|m| fit_validated(*m, x, &yn, rate, opts, &guess, scale))
        .collect()
}

/// The best `y ≈ A (1 − e^(−k t))²` over 241 log-spaced `k` in
/// `[10⁻³, 10³] / t_max`, with `A` by linear least squares for each `k`.
pub fn shape_guess(x: &[f64], y: &[f64]) -> ShapeGuess {
    let t_max = x.last().copied().unwrap_or(1.0).max(f64::MIN_POSITIVE);
    let y_scale = y
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let mut best = ShapeGuess {
        amplitude: y_scale,
        rate_constant: 1.0 / t_max,
    };
    let mut best_sse = f64::INFINITY;
    for i in 0..=240 {
        let k = 10f64.powf(-3.0 + 6.0 * i as f64 / 240.0) / t_max;
        let f: Vec<f64> = x.iter().map(|&t| (-(-k * t).exp_m1()).powi(2)).collect();
        let (fy, ff) = f
            .iter()
            .zip(y)
            .fold((0.0, 0.0), |(a, b), (fi, yi)| (a + fi * yi, b + fi * fi));
        if !(ff > 0.0 && fy > 0.0) {
            continue;
        }
        let a = fy / ff;
        let sse: f64 = f.iter().zip(y).map(|(fi, yi)| (a * fi - yi).powi(2)).sum();
        if sse < best_sse {
            best_sse = sse;
            best = ShapeGuess {
                amplitude: a,
                rate_constant: k,
            };
        }
    }
    best
}

fn residual_fn<'a>(
    model: &'a dyn ViscoelasticModel,
    x: &'a [f64],
    y: &'a [f64],
    rate: f64,
) -> impl Fn(&[f64], &mut [f64]) + 'a {
    move |p: &[f64], out: &mut [f64]| {
        for ((o, &t), &yi) in out.iter_mut().zip(x).zip(y) {
            *o = model.energy(p, t, rate) - yi;
        }
    }
}

/// Fit `model` to `y` (in units of `scale`, see [`fit_scaled`]).
fn fit_validated(
    model: &dyn ViscoelasticModel,
    x: &[f64],
    y: &[f64],
    rate: f64,
    opts: &FitOptions,
    guess: &ShapeGuess,
    scale: f64,
) -> ModelFit {
    let infos = model.params();
    let lower: Vec<f64> = infos.iter().map(|p| p.lower).collect();
    // Starts from the guess and from guesses 5× slower and faster.
    let mut starts = Vec::new();
    for factor in [1.0, 0.2, 5.0] {
        let g = ShapeGuess {
            amplitude: guess.amplitude,
            rate_constant: guess.rate_constant * factor,
        };
        starts.extend(model.starts(&g, rate));
    }
    let typical = typical_magnitudes(infos, &starts, guess, rate);
    let res = residual_fn(model, x, y, rate);
    let lm_opts = lm::LmOptions {
        max_iterations: opts.max_iterations,
        ..lm::LmOptions::default()
    };
    let mut best: Option<lm::LmResult> = None;
    for s in &starts {
        if let Some(r) = lm::minimize(&res, x.len(), s, &lower, &typical, &lm_opts) {
            if best.as_ref().is_none_or(|b| r.sse < b.sse) {
                best = Some(r);
            }
        }
    }
    tracing::debug!(model = model.number(), starts = starts.len(), "fitted");
    let best = best.unwrap_or_else(|| lm::LmResult {
        params: starts
            .first()
            .cloned()
            .unwrap_or_else(|| vec![f64::NAN; infos.len()]),
        sse: f64::INFINITY,
        iterations: 0,
        converged: false,
    });
    analyse(model, x, y, rate, opts, &best, &lower, &typical, scale)
}

/// Magnitude of each parameter for finite-difference steps: the largest
/// start value, and `η ε̇` (the force scale) for a force.
fn typical_magnitudes(infos: &[ParamInfo], starts: &[Vec<f64>], guess: &ShapeGuess, rate: f64) -> Vec<f64> {
    let (_, eta) = guess.maxwell(rate);
    infos
        .iter()
        .enumerate()
        .map(|(j, info)| {
            let m = starts.iter().map(|s| s[j].abs()).fold(0.0, f64::max);
            let m = if info.quantity == Quantity::Force {
                m.max(eta * rate)
            } else {
                m
            };
            if m.is_finite() && m > 0.0 {
                m
            } else {
                1.0
            }
        })
        .collect()
}

/// Covariance analysis and the acceptance test at the optimum. The fit ran
/// on `y` in units of `scale`; parameters, intervals and SSE are reported
/// (and judged) in the caller's units.
#[allow(clippy::too_many_arguments)]
fn analyse(
    model: &dyn ViscoelasticModel,
    x: &[f64],
    y: &[f64],
    rate: f64,
    opts: &FitOptions,
    best: &lm::LmResult,
    lower: &[f64],
    typical: &[f64],
    scale: f64,
) -> ModelFit {
    let infos = model.params();
    let (n, m) = (x.len(), infos.len());
    let p = &best.params;
    let mut reasons: Vec<String> = Vec::new();
    let mean = y.iter().sum::<f64>() / n as f64;
    let sst: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let dof = n - m;
    let r2 = 1.0 - best.sse / sst;
    let adj_r2 = 1.0 - (best.sse / dof as f64) / (sst / (n - 1) as f64);
    if !best.converged {
        reasons.push(format!(
            "the least-squares search did not converge within {} iterations",
            opts.max_iterations
        ));
    }

    let res = residual_fn(model, x, y, rate);
    let mut r0 = vec![0.0; n];
    res(p, &mut r0);
    let jac = if best.sse.is_finite() {
        lm::jacobian(&res, p, &r0, lower, typical, true)
    } else {
        None
    };
    let at_bound: Vec<bool> = (0..m).map(|j| p[j] <= lower[j]).collect();
    let free: Vec<usize> = (0..m).filter(|&j| !at_bound[j]).collect();
    let tq = student_t::quantile(0.5 + 0.5 * opts.confidence, dof as f64);
    let s2 = best.sse / dof as f64;
    let cov = jac
        .as_ref()
        .map(|j| Covariance::new(&j.select_columns(free.iter())));
    // Identifiability of the full model: all parameters free, bounds ignored.
    let cov_all = jac.as_ref().map(Covariance::new);
    let condition_number = cov_all.as_ref().map_or(f64::INFINITY, |c| c.condition);
    let free_condition = cov.as_ref().map_or(f64::INFINITY, |c| c.condition);
    if condition_number > SINGULAR_CONDITION {
        let names: Vec<&str> = match &cov_all {
            Some(c) => c.null_columns().iter().map(|&j| infos[j].name).collect(),
            None => infos.iter().map(|i| i.name).collect(),
        };
        reasons.push(format!(
            "unidentifiable: JᵀJ is singular (condition number of the scaled Jacobian {}); the data determine only combinations of {}",
            fmt_cond(condition_number),
            names.join(", ")
        ));
    }

    // Half-width of the interval of a linear combination `grad · δp` of the free parameters.
    let half_width = |grad: &[f64]| -> f64 {
        match &cov {
            Some(c) => c.std_err(grad, s2).map_or(f64::INFINITY, |se| tq * se),
            None => f64::INFINITY,
        }
    };

    let mut params = Vec::with_capacity(m);
    let mut undetermined = Vec::new();
    for (j, info) in infos.iter().enumerate() {
        let ci = if at_bound[j] {
            reasons.push(format!(
                "{} is fixed at its bound {}: the model reduces to one with fewer elements",
                info.name, info.lower
            ));
            None
        } else {
            let grad: Vec<f64> = free.iter().map(|&k| if k == j { 1.0 } else { 0.0 }).collect();
            let hw = half_width(&grad);
            if !hw.is_finite() {
                undetermined.push(info.name);
            }
            Some((scale * (p[j] - hw), scale * (p[j] + hw)))
        };
        params.push(param_fit(info, scale * p[j], ci, at_bound[j], &opts.units));
    }
    if !undetermined.is_empty() {
        reasons.push(format!(
            "the 95 % interval of {} is infinite (not determined by the data)",
            undetermined.join(", ")
        ));
    } else if free_condition > 1e6 {
        reasons.push(format!(
            "ill-conditioned: condition number of the scaled Jacobian {}",
            fmt_cond(free_condition)
        ));
    }
    for pf in &params {
        if let Some((lo, hi)) = pf.estimate.ci95 {
            let width = hi - lo;
            let order = order_of_magnitude(pf.value());
            if width.is_finite() && width > order {
                reasons.push(format!(
                    "the 95 % interval of {} is {} wide, more than its order of magnitude {}",
                    pf.name,
                    fmt_cond(width),
                    fmt_cond(order)
                ));
            }
        }
    }
    if adj_r2.is_nan() || adj_r2 < opts.min_adj_r2 {
        reasons.push(format!("adjusted R² {adj_r2:.4} is below {}", opts.min_adj_r2));
    }

    // τ_r and its interval by the delta method (central differences of τ_r(p)).
    let tau = model.tau_r(p);
    let tau_grad: Vec<f64> = free
        .iter()
        .map(|&j| {
            let h = 1e-6 * p[j].abs().max(1e-3 * typical[j]);
            let (mut a, mut b) = (p.clone(), p.clone());
            a[j] += h;
            b[j] = (b[j] - h).max(lower[j]);
            (model.tau_r(&a) - model.tau_r(&b)) / (a[j] - b[j])
        })
        .collect();
    let tau_hw = if tau_grad.iter().all(|g| g.is_finite()) {
        half_width(&tau_grad)
    } else {
        f64::INFINITY
    };
    let tau_ci = tau.is_finite().then_some((tau - tau_hw, tau + tau_hw));
    let hours = opts.units.hours_per_iter();
    let accepted = reasons.is_empty();
    ModelFit {
        model: model.number(),
        name: model.name(),
        params,
        tau_r: Estimate {
            value: tau,
            ci95: tau_ci,
            unit: "Iter",
        },
        tau_r_hours: Estimate {
            value: tau * hours,
            ci95: tau_ci.map(|(a, b)| (a * hours, b * hours)),
            unit: "hours",
        },
        adj_r2,
        r2,
        sse: best.sse * scale * scale,
        n,
        condition_number,
        iterations: best.iterations,
        converged: best.converged,
        accepted,
        reason: (!accepted).then(|| reasons.join("; ")),
        strain_rate: rate,
    }
}

/// `10^⌊log₁₀|v|⌋` (0 for v = 0).
pub fn order_of_magnitude(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        0.0
    } else {
        10f64.powf(v.abs().log10().floor())
    }
}

fn fmt_cond(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3e}")
    } else {
        "∞".to_string()
    }
}

fn param_fit(
    info: &ParamInfo,
    value: f64,
    ci: Option<(f64, f64)>,
    at_bound: bool,
    units: &UnitSystem,
) -> ParamFit {
    let converted = units
        .factors(info.quantity)
        .into_iter()
        .map(|(unit, f)| Estimate {
            value: value * f,
            ci95: ci.map(|(a, b)| (a * f, b * f)),
            unit,
        })
        .collect();
    ParamFit {
        name: info.name,
        quantity: info.quantity,
        estimate: Estimate {
            value,
            ci95: ci,
            unit: info.quantity.unit(),
        },
        at_bound,
        converted,
    }
}

/// `(JᵀJ)⁺` through the SVD of the column-scaled Jacobian `J D⁻¹`
/// (`D = diag(‖columns‖)`), with the directions whose singular value is
/// below `σ_max / SINGULAR_CONDITION` treated as undetermined.
struct Covariance {
    /// Column norms `D`.
    scale: Vec<f64>,
    /// Right singular vectors (columns) with their singular values.
    vectors: Vec<(f64, Vec<f64>)>,
    /// σ_max / σ_min (∞ if a column is zero or σ_min = 0).
    condition: f64,
}

impl Covariance {
    fn new(jac: &DMatrix<f64>) -> Covariance {
        let q = jac.ncols();
        let scale: Vec<f64> = (0..q).map(|j| jac.column(j).norm()).collect();
        let mut scaled = jac.clone();
        for (j, &c) in scale.iter().enumerate() {
            if c > 0.0 {
                scaled.column_mut(j).scale_mut(1.0 / c);
            }
        }
        if q == 0 {
            return Covariance {
                scale,
                vectors: Vec::new(),
                condition: 1.0,
            };
        }
        // nalgebra's SVD wants rows ≥ cols for a thin U; we only need V.
        let svd = scaled.svd(false, true);
        let vt = svd.v_t.unwrap_or_else(|| DMatrix::identity(q, q));
        let vectors: Vec<(f64, Vec<f64>)> = (0..svd.singular_values.len())
            .map(|i| (svd.singular_values[i], vt.row(i).iter().copied().collect()))
            .collect();
        let smax = vectors.iter().map(|v| v.0).fold(0.0, f64::max);
        let smin = vectors.iter().map(|v| v.0).fold(f64::INFINITY, f64::min);
        let condition = if scale.contains(&0.0) || smin <= 0.0 || vectors.len() < q {
            f64::INFINITY
        } else {
            smax / smin
        };
        Covariance {
            scale,
            vectors,
            condition,
        }
    }

    /// Columns with a weight above 1 % in an undetermined direction.
    fn null_columns(&self) -> Vec<usize> {
        let smax = self.vectors.iter().map(|v| v.0).fold(0.0, f64::max);
        let mut cols: Vec<usize> = (0..self.scale.len()).filter(|&j| self.scale[j] == 0.0).collect();
        for (s, v) in &self.vectors {
            if *s * SINGULAR_CONDITION <= smax {
                cols.extend((0..v.len()).filter(|&j| v[j].abs() > 0.01));
            }
        }
        cols.sort_unstable();
        cols.dedup();
        cols
    }

    /// Standard error of `grad · δp` (`grad` over the free parameters, in
    /// their units), or `None` if it lies partly in an undetermined
    /// direction (relative weight > 10⁻⁶ there).
    fn std_err(&self, grad: &[f64], s2: f64) -> Option<f64> {
        if self.scale.iter().zip(grad).any(|(&c, &g)| c == 0.0 && g != 0.0) {
            return None;
        }
        let gs: Vec<f64> = grad
            .iter()
            .zip(&self.scale)
            .map(|(&g, &c)| if c > 0.0 { g / c } else { 0.0 })
            .collect();
        let norm2: f64 = gs.iter().map(|v| v * v).sum();
        let smax = self.vectors.iter().map(|v| v.0).fold(0.0, f64::max);
        let (mut var, mut null) = (0.0, 0.0);
        for (s, v) in &self.vectors {
            let proj: f64 = v.iter().zip(&gs).map(|(a, b)| a * b).sum();
            if *s * SINGULAR_CONDITION > smax {
                var += (proj / s).powi(2);
            } else {
                null += proj * proj;
            }
        }
        (null <= 1e-6 * norm2 && var.is_finite()).then(|| (s2 * var).sqrt())
    }
}
