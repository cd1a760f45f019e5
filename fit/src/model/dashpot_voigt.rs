//! Model 2: a dashpot η₁ in series with a Kelvin–Voigt element (spring μ
//! parallel to dashpot η₂).
//!
//! ```text
//! A ──[ η₁ ]── B ──┬──/\/\/\──┬── C     η₁ (dx₁/dt − dx₂/dt) = η₂ dx₂/dt + μ x₂
//!                  └──[ η₂ ]──┘
//! E(t) = μ/2 · (η₁ ε̇/μ · (1 − e^(−μ t/(η₁+η₂))))²  = μ/2 · (η₁ ε̇/(η₁+η₂) · g(μ/(η₁+η₂), t))²
//! ```
//!
//! Three parameters, but the curve is `A (1 − e^(−k t))²` with only
//! `A = η₁² ε̇²/(2μ)` and `k = μ/(η₁+η₂)` determined: structurally unidentifiable.
//!
//! | field | unit |
//! |---|---|
//! | `eta1` (η₁), `eta2` (η₂) | pN·Iter/nm |
//! | `mu` (μ) | pN/nm |
//! | `t` | Iter |
//! | `ε̇` | nm/Iter |
//! | `E` | pN·nm |
//! | τ_r = (η₁+η₂)/μ | Iter |

use super::{relax, stiffness, viscosity, ModelInfo, ShapeGuess, ViscoelasticModel};

/// Model 2 (dashpot + Kelvin–Voigt).
#[derive(Clone, Copy, Debug, Default)]
pub struct DashpotVoigt;

const INFO: ModelInfo = ModelInfo {
    number: 2,
    name: "dashpot_kelvin_voigt",
    params: &[viscosity("eta1"), viscosity("eta2"), stiffness("mu")],
};

impl ViscoelasticModel for DashpotVoigt {
    fn info(&self) -> &'static ModelInfo {
        &INFO
    }
    fn energy(&self, p: &[f64], t: f64, rate: f64) -> f64 {
        let (eta1, eta2, mu) = (p[0], p[1], p[2]);
        let eta = eta1 + eta2;
        let x2 = eta1 * rate / eta * relax(mu / eta, t);
        0.5 * mu * x2 * x2
    }
    fn tau_r(&self, p: &[f64]) -> f64 {
        (p[0] + p[1]) / p[2]
    }
    fn starts(&self, guess: &ShapeGuess, rate: f64) -> Vec<Vec<f64>> {
        // A = η₁ ε̇²/(2 k (1+f)) with η₂ = f η₁ and μ = k η₁ (1+f): one start per split f.
        let (a, k) = (guess.amplitude, guess.rate_constant);
        [0.1, 1.0, 10.0]
            .iter()
            .map(|&f| {
                let eta1 = 2.0 * a * k * (1.0 + f) / (rate * rate);
                vec![eta1, f * eta1, k * eta1 * (1.0 + f)]
            })
            .collect()
    }
}
