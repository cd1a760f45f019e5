//! Model 5: springs and dashpots of model 4 interchanged — a dashpot η in
//! series with a spring μ, with a constant force F at the inner point.
//!
//! ```text
//! A ──[ η ]── B ──/\/\/\── C      η (dx₁/dt − dx₂/dt) = μ x₂ + F
//!                └─( F )─┘
//! E(t) = μ/2 · ((η ε̇/μ − F/μ) (1 − e^(−μ t/η)))²  = μ/2 · ((ε̇ − F/η) g(μ/η, t))²
//! ```
//!
//! Three parameters for the two numbers of `A (1 − e^(−k t))²`
//! (`A = (η ε̇ − F)²/(2μ)`, `k = μ/η`): structurally unidentifiable.
//!
//! | field | unit |
//! |---|---|
//! | `eta` (η) | pN·Iter/nm |
//! | `mu` (μ) | pN/nm |
//! | `F` | pN |
//! | `t` | Iter |
//! | `ε̇` | nm/Iter |
//! | `E` | pN·nm |
//! | τ_r = η/μ | Iter |

use super::active_maxwell::force_starts;
use super::{force, relax, stiffness, viscosity, ModelInfo, ShapeGuess, ViscoelasticModel};

/// Model 5 (dashpot–spring with a constant force).
#[derive(Clone, Copy, Debug, Default)]
pub struct InvertedActiveMaxwell;

const INFO: ModelInfo = ModelInfo {
    number: 5,
    name: "dashpot_spring_constant_force",
    params: &[viscosity("eta"), stiffness("mu"), force("F")],
};

impl ViscoelasticModel for InvertedActiveMaxwell {
    fn info(&self) -> &'static ModelInfo {
        &INFO
    }
    fn energy(&self, p: &[f64], t: f64, rate: f64) -> f64 {
        let (eta, mu, f) = (p[0], p[1], p[2]);
        let s = (rate - f / eta) * relax(mu / eta, t);
        0.5 * mu * s * s
    }
    fn tau_r(&self, p: &[f64]) -> f64 {
        p[0] / p[1]
    }
    fn starts(&self, guess: &ShapeGuess, rate: f64) -> Vec<Vec<f64>> {
        // force_starts orders (μ, η, F); this model orders (η, μ, F).
        force_starts(guess, rate, -1.0)
            .into_iter()
            .map(|p| vec![p[1], p[0], p[2]])
            .collect()
    }
}
