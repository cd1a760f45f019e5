//! Model 1, the Maxwell model: a spring μ in series with a dashpot η.
//!
//! ```text
//! A ──/\/\/\── B ──[ η ]── C        μ (x₁ − x₂) = η dx₂/dt
//!      μ
//! E(t) = μ/2 · (η ε̇/μ · (e^(−μ t/η) − 1))²  = μ/2 · (ε̇ g(μ/η, t))²
//! ```
//!
//! | field | unit |
//! |---|---|
//! | `mu` (μ) | pN/nm |
//! | `eta` (η) | pN·Iter/nm |
//! | `t` | Iter |
//! | `ε̇` | nm/Iter |
//! | `E` | pN·nm |
//! | τ_r = η/μ | Iter |

use super::{relax, stiffness, viscosity, ModelInfo, ShapeGuess, ViscoelasticModel};

/// Model 1 (Maxwell).
#[derive(Clone, Copy, Debug, Default)]
pub struct Maxwell;

const INFO: ModelInfo = ModelInfo {
    number: 1,
    name: "maxwell",
    params: &[stiffness("mu"), viscosity("eta")],
};

impl ViscoelasticModel for Maxwell {
    fn info(&self) -> &'static ModelInfo {
        &INFO
    }
    fn energy(&self, p: &[f64], t: f64, rate: f64) -> f64 {
        let (mu, eta) = (p[0], p[1]);
        let s = rate * relax(mu / eta, t);
        0.5 * mu * s * s
    }
    fn tau_r(&self, p: &[f64]) -> f64 {
        p[1] / p[0]
    }
    fn starts(&self, guess: &ShapeGuess, rate: f64) -> Vec<Vec<f64>> {
        let (mu, eta) = guess.maxwell(rate);
        vec![vec![mu, eta]]
    }
}
