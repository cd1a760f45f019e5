//! The clock rule: death and division by age, not by geometry.
//!
//! The paper's future work: cells that divide with a probability rising with
//! their age since birth and die past a lifespan. With `τ = now − birth`
//! (acceptances), per fate cycle:
//!
//! ```math
//! p_{division}(τ) = p_{max} \frac{(τ/τ_d)^n}{1 + (τ/τ_d)^n}, \qquad
//! p_{death}(τ) = \begin{cases} q & τ \ge L \\ 0 & τ < L \end{cases}
//! ```
//!
//! This file has no dependencies: the `clock_fate` plugin library compiles
//! it, and so does `tessera-plugins` for the built-in `clock` rule, so the two
//! compute with the same code.

/// Parameters of the clock rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// `τ_d`: age at which the division probability reaches half of `max_division` (acceptances), > 0.
    pub division_age: f64,
    /// `p_max`: division probability per cycle of a very old cell (1), in `[0, 1]`.
    pub max_division: f64,
    /// `n`: steepness of the rise (1), > 0.
    pub steepness: f64,
    /// `L`: lifespan (acceptances), > 0.
    pub lifespan: f64,
    /// `q`: death probability per cycle past the lifespan (1), in `[0, 1]`.
    pub death_rate: f64,
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            division_age: 3000.0,
            max_division: 0.2,
            steepness: 4.0,
            lifespan: 6000.0,
            death_rate: 0.2,
        }
    }
}

impl Clock {
    /// Every problem with these values.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        let positive = |name: &str, v: f64, unit: &str, p: &mut Vec<String>| {
            if !(v > 0.0 && v.is_finite()) {
                p.push(format!("`{name}` must be > 0 and finite ({unit}), got {v}"));
            }
        };
        let unit_interval = |name: &str, v: f64, p: &mut Vec<String>| {
            if !(0.0..=1.0).contains(&v) {
                p.push(format!("`{name}` must be in [0, 1], got {v}"));
            }
        };
        positive("division_age", self.division_age, "acceptances", &mut p);
        unit_interval("max_division", self.max_division, &mut p);
        positive("steepness", self.steepness, "1", &mut p);
        positive("lifespan", self.lifespan, "acceptances", &mut p);
        unit_interval("death_rate", self.death_rate, &mut p);
        p
    }

    /// `(p_death, p_division)` of a cell born at `birth`, at time `now` (acceptances).
    pub fn probabilities(&self, birth: u64, now: u64) -> (f64, f64) {
        let age = now.saturating_sub(birth) as f64;
        let h = (age / self.division_age).powf(self.steepness);
        let division = self.max_division * h / (1.0 + h);
        let death = if age >= self.lifespan {
            self.death_rate
        } else {
            0.0
        };
        (death, division)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn division_is_half_max_at_division_age_and_death_starts_at_lifespan() {
        let c = Clock::default();
        // (τ_d/τ_d)^n = 1, so p = p_max · 1/2 exactly.
        assert_eq!(c.probabilities(1000, 4000), (0.0, 0.1));
        assert_eq!(c.probabilities(0, 0), (0.0, 0.0));
        assert_eq!(c.probabilities(0, 6000).0, 0.2);
        assert_eq!(c.probabilities(1, 6000).0, 0.0);
        let (a, b) = (c.probabilities(0, 2000).1, c.probabilities(0, 2500).1);
        assert!(a < b && b < 0.1, "{a} {b}");
        assert!(
            Clock {
                lifespan: -1.0,
                max_division: 2.0,
                ..c
            }
            .problems()
            .len()
                == 2
        );
    }
}
