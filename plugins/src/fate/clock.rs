//! `clock`: death and division by age since birth — the paper's future work.
//!
//! With `τ = now − birth` (acceptances), per fate cycle:
//!
//! ```math
//! p_{division}(τ) = p_{max} \frac{(τ/τ_d)^n}{1 + (τ/τ_d)^n}, \qquad
//! p_{death}(τ) = \begin{cases} q & τ \ge L \\ 0 & τ < L \end{cases}
//! ```
//!
//! `division_age` `τ_d` (acceptances), `max_division` `p_max` (1),
//! `steepness` `n` (1), `lifespan` `L` (acceptances), `death_rate` `q` (1).
//!
//! This is the built-in twin of the `clock` rule of the example plugin
//! library `plugins/clock_fate`: the formula is that crate's
//! `src/clock.rs`, compiled into this crate as well (the file has no
//! dependencies), so the built-in and the dynamic-library rule compute with
//! the same code and give bit-identical runs.

#[path = "../../clock_fate/src/clock.rs"]
mod formula;

pub use formula::Clock;
use tessera_core::fate::{FateContext, FateProbabilities, FateRule};
use tessera_core::registry::{ParamSpec, Params, PluginInfo};

const D: Clock = Clock {
    division_age: 3000.0,
    max_division: 0.2,
    steepness: 4.0,
    lifespan: 6000.0,
    death_rate: 0.2,
};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "clock",
    description: "division probability rising with age since birth, death past a lifespan",
    params: &[
        ParamSpec::new(
            "division_age",
            D.division_age,
            "acceptances",
            "age at which the division probability is half its maximum",
        ),
        ParamSpec::new(
            "max_division",
            D.max_division,
            "1",
            "division probability of old cells per cycle",
        )
        .range(0.0, 1.0),
        ParamSpec::new(
            "steepness",
            D.steepness,
            "1",
            "Hill exponent of the rise with age",
        ),
        ParamSpec::new(
            "lifespan",
            D.lifespan,
            "acceptances",
            "age from which cells may die",
        ),
        ParamSpec::new(
            "death_rate",
            D.death_rate,
            "1",
            "death probability per cycle past the lifespan",
        )
        .range(0.0, 1.0),
    ],
};

/// Factory: reads the five parameters and reports every problem.
pub fn build(params: &Params) -> Result<Box<dyn FateRule>, Vec<String>> {
    let clock = Clock {
        division_age: params.get("division_age"),
        max_division: params.get("max_division"),
        steepness: params.get("steepness"),
        lifespan: params.get("lifespan"),
        death_rate: params.get("death_rate"),
    };
    let problems = clock.problems();
    if problems.is_empty() {
        Ok(Box::new(ClockFate(clock)))
    } else {
        Err(problems)
    }
}

/// The rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClockFate(pub Clock);

impl FateRule for ClockFate {
    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
        let (death, division) = self.0.probabilities(ctx.cell.birth, ctx.now);
        FateProbabilities { death, division }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_match_the_plugin_library_defaults() {
        assert_eq!(D, Clock::default());
    }
}
