//! The five viscoelastic models of the paper's Table 2 (derivations in its
//! Supplementary Table 3), one per file.
//!
//! Every model is a network of springs (stiffness μ, pN/nm), dashpots
//! (viscosity η, pN·Iter/nm) and, in models 4 and 5, a contractile element
//! exerting a constant force F (pN). Point A is pulled at the constant strain
//! rate ε̇ (nm/Iter), so `x₁ = ε̇ t`; point C is fixed; the force balance at
//! the inner point B gives `x₂(t)` with `x₁ = x₂ = 0` at `t = 0`, and the
//! energy is what the springs store, `E(t)` in pN·nm, with `t` in Iter.
//!
//! All five are written with the two helper functions
//!
//! ```text
//! g(k, t) = (1 − e^(−k t)) / k          (Iter; → t as k → 0, → 0 as k → ∞)
//! h(k, t) = t − g(k, t)                  (Iter; → k t²/2 as k → 0)
//! ```
//!
//! evaluated without cancellation (`expm1` and a series for small `k t`), so
//! that a parameter on its bound (μ₂ = 0, say) evaluates cleanly. Models 1,
//! 2, 4 and 5 all predict the same family of curves `E = A (1 − e^(−k t))²`:
//! 1 determines its two parameters from `A` and `k`; 2, 4 and 5 have three
//! parameters for the same two numbers and are therefore structurally
//! unidentifiable, which the fitter detects and reports.

mod active_maxwell;
mod dashpot_voigt;
mod inverted_active_maxwell;
mod maxwell;
mod standard_linear_solid;

pub use active_maxwell::ActiveMaxwell;
pub use dashpot_voigt::DashpotVoigt;
pub use inverted_active_maxwell::InvertedActiveMaxwell;
pub use maxwell::Maxwell;
pub use standard_linear_solid::StandardLinearSolid;

/// The physical kind of a parameter: decides its unit and its conversion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// A spring stiffness, pN/nm.
    Stiffness,
    /// A dashpot damping coefficient, pN·Iter/nm.
    Viscosity,
    /// A constant contractile/extensile force, pN.
    Force,
}

impl Quantity {
    /// The unit the fit works in (with `x` in Iter, `y` in pN·nm and ε̇ in nm/Iter).
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Stiffness => "pN/nm",
            Quantity::Viscosity => "pN·Iter/nm",
            Quantity::Force => "pN",
        }
    }
}

/// One parameter of a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamInfo {
    /// Name as written in fit.json (`mu`, `eta1`, `F`, …).
    pub name: &'static str,
    /// Its kind and unit.
    pub quantity: Quantity,
    /// Lower bound (0 for stiffnesses and viscosities, −∞ for a force); the
    /// upper bound is always +∞.
    pub lower: f64,
}

/// A stiffness (μ ≥ 0, pN/nm).
pub(crate) const fn stiffness(name: &'static str) -> ParamInfo {
    ParamInfo {
        name,
        quantity: Quantity::Stiffness,
        lower: 0.0,
    }
}

/// A viscosity (η ≥ 0, pN·Iter/nm).
pub(crate) const fn viscosity(name: &'static str) -> ParamInfo {
    ParamInfo {
        name,
        quantity: Quantity::Viscosity,
        lower: 0.0,
    }
}

/// A force of either sign (pN).
pub(crate) const fn force(name: &'static str) -> ParamInfo {
    ParamInfo {
        name,
        quantity: Quantity::Force,
        lower: f64::NEG_INFINITY,
    }
}

/// A data-driven first guess: the best `E ≈ A (1 − e^(−k t))²` over a grid of `k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeGuess {
    /// Plateau energy `A`, pN·nm.
    pub amplitude: f64,
    /// Rate constant `k = 1/τ`, 1/Iter.
    pub rate_constant: f64,
}

impl ShapeGuess {
    /// The Maxwell parameters (μ, η) that give exactly this curve at strain
    /// rate `rate`: `A = μ ε̇² / (2 k²)` and `k = μ/η`.
    pub fn maxwell(&self, rate: f64) -> (f64, f64) {
        let k = self.rate_constant;
        let mu = 2.0 * self.amplitude * k * k / (rate * rate);
        (mu, mu / k)
    }
}

/// What identifies a model: its number, name and parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelInfo {
    /// The model's number in Table 2 (1–5).
    pub number: u8,
    /// A short snake_case name.
    pub name: &'static str,
    /// The parameters, in the paper's order.
    pub params: &'static [ParamInfo],
}

/// One viscoelastic model of Table 2.
pub trait ViscoelasticModel: Sync {
    /// Number, name and parameters.
    fn info(&self) -> &'static ModelInfo;
    /// The model's number in Table 2 (1–5).
    fn number(&self) -> u8 {
        self.info().number
    }
    /// A short snake_case name.
    fn name(&self) -> &'static str {
        self.info().name
    }
    /// The parameters, in the paper's order.
    fn params(&self) -> &'static [ParamInfo] {
        self.info().params
    }
    /// `E(t)`, pN·nm, at time `t` (Iter) under strain rate `rate` (nm/Iter).
    fn energy(&self, p: &[f64], t: f64, rate: f64) -> f64;
    /// Relaxation time τ_r (Iter): the time constant of the exponential in
    /// the model's `x₂(t)` (the paper's Eq. 6, `η/μ`, for the one-dashpot,
    /// one-spring models).
    fn tau_r(&self, p: &[f64]) -> f64;
    /// Starting points for the least-squares search, built from the
    /// data-driven guess (several where the model is not determined by it).
    fn starts(&self, guess: &ShapeGuess, rate: f64) -> Vec<Vec<f64>>;
}

/// The five models, in Table 2 order.
pub fn all() -> [&'static dyn ViscoelasticModel; 5] {
    [
        &Maxwell,
        &DashpotVoigt,
        &StandardLinearSolid,
        &ActiveMaxwell,
        &InvertedActiveMaxwell,
    ]
}

/// `g(k, t) = (1 − e^(−k t)) / k` (Iter), with its limits at `k = 0` and `k = ∞`.
pub fn relax(k: f64, t: f64) -> f64 {
    if k == 0.0 {
        t
    } else {
        -(-k * t).exp_m1() / k
    }
}

/// `h(k, t) = t − g(k, t)` (Iter), without cancellation for small `k t`.
pub fn lag(k: f64, t: f64) -> f64 {
    let u = k * t;
    if k == 0.0 {
        0.0
    } else if k.is_infinite() {
        t
    } else if u.abs() < 1e-3 {
        // t − (1 − e^(−u))/k = t (u/2 − u²/6 + u³/24 − …); the next term is below 1e-13 relative.
        t * u * (0.5 - u / 6.0 + u * u / 24.0)
    } else {
        (u + (-u).exp_m1()) / k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers_match_their_definitions_and_limits() {
        for &(k, t) in &[(0.3f64, 2.0f64), (1e-2, 50.0), (5.0, 0.1), (2e-4, 3.0)] {
            let g = (1.0 - (-k * t).exp()) / k;
            assert!((relax(k, t) - g).abs() <= 1e-12 * g, "g({k},{t})");
            assert!((lag(k, t) - (t - g)).abs() <= 1e-8 * (t - g), "h({k},{t})");
        }
        assert_eq!(relax(0.0, 3.0), 3.0);
        assert_eq!(relax(f64::INFINITY, 3.0), 0.0);
        assert_eq!(lag(0.0, 3.0), 0.0);
        assert_eq!(lag(f64::INFINITY, 3.0), 3.0);
        // Series branch vs. the exact value k t²/2 − k² t³/6 + k³ t⁴/24 at k t = 1e-4.
        let (k, t) = (1e-6f64, 100.0f64);
        let exact = k * t * t / 2.0 - k * k * t.powi(3) / 6.0 + k.powi(3) * t.powi(4) / 24.0;
        assert!((lag(k, t) - exact).abs() <= 1e-14 * exact);
    }

    #[test]
    fn maxwell_guess_reproduces_the_shape() {
        let g = ShapeGuess {
            amplitude: 7.0,
            rate_constant: 0.02,
        };
        let (mu, eta) = g.maxwell(2.0);
        for t in [1.0, 30.0, 400.0] {
            let want = 7.0 * (1.0 - (-0.02f64 * t).exp()).powi(2);
            let got = Maxwell.energy(&[mu, eta], t, 2.0);
            assert!((got - want).abs() <= 1e-12 * want, "t = {t}: {got} vs {want}");
        }
    }
}
