//! Model 4: the Maxwell model with a contractile/extensile element of
//! constant force F at the inner point.
//!
//! ```text
//! A ──/\/\/\── B ──[ η ]── C      μ (x₁ − x₂) = η dx₂/dt + F
//!      μ          └─( F )─┘
//! E(t) = μ/2 · ((η ε̇/μ + F/μ) (e^(−μ t/η) − 1))²  = μ/2 · ((ε̇ + F/η) g(μ/η, t))²
//! ```
//!
//! Three parameters for the two numbers of `A (1 − e^(−k t))²`
//! (`A = (η ε̇ + F)²/(2μ)`, `k = μ/η`): structurally unidentifiable.
//!
//! | field | unit |
//! |---|---|
//! | `mu` (μ) | pN/nm |
//! | `eta` (η) | pN·Iter/nm |
//! | `F` | pN |
//! | `t` | Iter |
//! | `ε̇` | nm/Iter |
//! | `E` | pN·nm |
//! | τ_r = η/μ | Iter |

use super::{force, relax, stiffness, viscosity, ModelInfo, ShapeGuess, ViscoelasticModel};

/// Model 4 (Maxwell with a constant force).
#[derive(Clone, Copy, Debug, Default)]
pub struct ActiveMaxwell;

const INFO: ModelInfo = ModelInfo {
    number: 4,
    name: "maxwell_constant_force",
    params: &[stiffness("mu"), viscosity("eta"), force("F")],
};

impl ViscoelasticModel for ActiveMaxwell {
    fn info(&self) -> &'static ModelInfo {
        &INFO
    }
    fn energy(&self, p: &[f64], t: f64, rate: f64) -> f64 {
        let (mu, eta, f) = (p[0], p[1], p[2]);
        let s = (rate + f / eta) * relax(mu / eta, t);
        0.5 * mu * s * s
    }
    fn tau_r(&self, p: &[f64]) -> f64 {
        p[1] / p[0]
    }
    fn starts(&self, guess: &ShapeGuess, rate: f64) -> Vec<Vec<f64>> {
        force_starts(guess, rate, 1.0)
    }
}

/// Starts for the force models: `F = c η ε̇` for a few `c`, with μ, η chosen
/// so that the curve is the guessed one. `sign` is +1 for model 4
/// (`ε̇ + F/η`) and −1 for model 5 (`ε̇ − F/η`).
pub(crate) fn force_starts(guess: &ShapeGuess, rate: f64, sign: f64) -> Vec<Vec<f64>> {
    let (mu_m, eta_m) = guess.maxwell(rate);
    [-0.5, 0.0, 0.5]
        .iter()
        .map(|&c| {
            // μ/2 ((1 + c) ε̇ g)² = Maxwell's μ_m/2 (ε̇ g)² at the same k = μ/η.
            let scale = 1.0 / ((1.0f64 + c) * (1.0 + c));
            let (mu, eta) = (mu_m * scale, eta_m * scale);
            vec![mu, eta, sign * c * eta * rate]
        })
        .collect()
}
