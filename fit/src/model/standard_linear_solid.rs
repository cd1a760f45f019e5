//! Model 3, the standard linear solid in its Kelvin representation: a
//! spring μ₁ in series with a Kelvin–Voigt element (dashpot η parallel to
//! spring μ₂).
//!
//! ```text
//! A ──/\/\/\── B ──┬──[ η ]───┬── C     μ₁ (x₁ − x₂) = η dx₂/dt + μ₂ x₂
//!      μ₁          └──/\/\/\──┘
//!                      μ₂
//! x₂(t) = η μ₁ ε̇/(μ₁+μ₂)² · (e^(−(μ₁+μ₂) t/η) − 1) + μ₁ ε̇ t/(μ₁+μ₂)
//!       = μ₁ ε̇/(μ₁+μ₂) · h((μ₁+μ₂)/η, t)
//! E(t)  = μ₁/2 · (ε̇ t − x₂)² + μ₂/2 · x₂²
//! ```
//!
//! With μ₂ = 0 it is the Maxwell model (μ₁ = μ).
//!
//! | field | unit |
//! |---|---|
//! | `mu1` (μ₁), `mu2` (μ₂) | pN/nm |
//! | `eta` (η) | pN·Iter/nm |
//! | `t` | Iter |
//! | `ε̇` | nm/Iter |
//! | `x₂` | nm |
//! | `E` | pN·nm |
//! | τ_r = η/(μ₁+μ₂) | Iter |

use super::{lag, stiffness, viscosity, ModelInfo, ShapeGuess, ViscoelasticModel};

/// Model 3 (standard linear solid, Kelvin form).
#[derive(Clone, Copy, Debug, Default)]
pub struct StandardLinearSolid;

const INFO: ModelInfo = ModelInfo {
    number: 3,
    name: "standard_linear_solid",
    params: &[stiffness("mu1"), stiffness("mu2"), viscosity("eta")],
};

impl ViscoelasticModel for StandardLinearSolid {
    fn info(&self) -> &'static ModelInfo {
        &INFO
    }
    fn energy(&self, p: &[f64], t: f64, rate: f64) -> f64 {
        let (mu1, mu2, eta) = (p[0], p[1], p[2]);
        let s = mu1 + mu2;
        let x2 = mu1 * rate / s * lag(s / eta, t);
        let d = rate * t - x2;
        0.5 * mu1 * d * d + 0.5 * mu2 * x2 * x2
    }
    fn tau_r(&self, p: &[f64]) -> f64 {
        p[2] / (p[0] + p[1])
    }
    fn starts(&self, guess: &ShapeGuess, rate: f64) -> Vec<Vec<f64>> {
        // From the Maxwell curve (μ₂ = 0) towards a growing long-time branch
        // (E ≈ ε̇² t² μ₁μ₂/(2(μ₁+μ₂))): μ₂ = f μ₁ at the same time constant.
        let (mu, eta) = guess.maxwell(rate);
        [1e-3, 0.1, 1.0, 10.0]
            .iter()
            .map(|&f| vec![mu, f * mu, eta * (1.0 + f)])
            .collect()
    }
}
