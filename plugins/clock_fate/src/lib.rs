//! `clock_fate`: an example Tessera plugin, built as a `cdylib`.
//!
//! It offers the `clock` fate rule (death and division by age; the formula is
//! in [`clock`]), the `area_spring` energy term and the `mean_age` observer.
//! A scenario loads it with
//!
//! ```ron
//! fate: plugin(path: "target/release/libclock_fate.so", name: "clock", config: (lifespan: 6000)),
//! ```
//!
//! Each model gets its `config` as RON text and validates it itself.
//!
//! **May depend on:** `tessera-abi` only, like every user plugin (plus
//! `abi_stable`, `serde` and `ron` for its config); never on Tessera's
//! other crates.

// ANCHOR: imports
pub mod clock;

use clock::Clock;
use serde::Deserialize;
use tessera_abi::{
    EnergyInput, EnergyObject, Entry, FateInput, FateObject, FateOutput, ObserverInput, ObserverObject,
    Plugin, UserEnergyTerm, UserFateRule, UserObserver,
};
// ANCHOR_END: imports

// ANCHOR: config
/// Parse RON `config` into `T`, or say where it is wrong.
pub fn parse_config<T: for<'de> Deserialize<'de>>(config: &str) -> Result<T, String> {
    ron::from_str(config)
        .map_err(|e| format!("config {}:{}: {}", e.span.start.line, e.span.start.col, e.code))
}

/// The `config` of the `clock` rule; every field is optional.
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
struct ClockConfig {
    division_age: f64,
    max_division: f64,
    steepness: f64,
    lifespan: f64,
    death_rate: f64,
}

impl Default for ClockConfig {
    fn default() -> Self {
        let c = Clock::default();
        ClockConfig {
            division_age: c.division_age,
            max_division: c.max_division,
            steepness: c.steepness,
            lifespan: c.lifespan,
            death_rate: c.death_rate,
        }
    }
}

// ANCHOR_END: config

// ANCHOR: rule
/// The `clock` rule behind the interface.
pub struct ClockRule(pub Clock);

impl UserFateRule for ClockRule {
    fn probabilities(&self, cell: &FateInput) -> Result<FateOutput, String> {
        let (death, division) = self.0.probabilities(cell.birth, cell.now);
        Ok(FateOutput { death, division })
    }
}

fn build_clock(config: &str) -> Result<FateObject, String> {
    let c: ClockConfig = parse_config(config)?;
    let clock = Clock {
        division_age: c.division_age,
        max_division: c.max_division,
        steepness: c.steepness,
        lifespan: c.lifespan,
        death_rate: c.death_rate,
    };
    let problems = clock.problems();
    if problems.is_empty() {
        Ok(FateObject::new(ClockRule(clock)))
    } else {
        Err(problems.join("; "))
    }
}

// ANCHOR_END: rule

// ANCHOR: others
/// `area_spring`: `e = ½ κ (A − A_0)²` with `κ` (ε/µm⁴) and `A_0 = domain area / N` (µm²).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AreaSpring {
    /// `κ` (ε/µm⁴), ≥ 0.
    kappa: f64,
}

impl UserEnergyTerm for AreaSpring {
    fn cell_energy(&self, cell: &EnergyInput) -> Result<f64, String> {
        let d = cell.area - cell.reference_area;
        Ok(0.5 * self.kappa * d * d)
    }
}

fn build_area_spring(config: &str) -> Result<EnergyObject, String> {
    let t: AreaSpring = parse_config(config)?;
    if !(t.kappa >= 0.0 && t.kappa.is_finite()) {
        return Err(format!("`kappa` must be ≥ 0 and finite (ε/µm⁴), got {}", t.kappa));
    }
    Ok(EnergyObject::new(t))
}

/// `mean_age`: column `mean_age` = mean of `now − birth` over live cells (acceptances);
/// summary `max_mean_age`, the largest sampled value.
#[derive(Default)]
struct MeanAge {
    max: f64,
}

impl UserObserver for MeanAge {
    fn columns(&self) -> Vec<String> {
        vec!["mean_age".to_string()]
    }
    fn sample(&mut self, input: &ObserverInput<'_>) -> Result<Vec<f64>, String> {
        let cells = input.cells.as_slice();
        let sum: f64 = cells
            .iter()
            .map(|c| input.acceptances.saturating_sub(c.birth) as f64)
            .sum();
        let mean = sum / cells.len().max(1) as f64;
        self.max = self.max.max(mean);
        Ok(vec![mean])
    }
    fn summary(&self, _input: &ObserverInput<'_>) -> Result<Vec<(String, f64)>, String> {
        Ok(vec![("max_mean_age".to_string(), self.max)])
    }
}

fn build_mean_age(config: &str) -> Result<ObserverObject, String> {
    let () = parse_config(config)?;
    Ok(ObserverObject::new(MeanAge::default()))
}
// ANCHOR_END: others

// ANCHOR: plugin
/// The `clock` rule's catalogue entry.
pub const CLOCK: Entry<FateObject> = Entry {
    name: "clock",
    description: "division probability rising with age, death past a lifespan",
    build: build_clock,
};
/// The `area_spring` term's entry.
pub const AREA_SPRING: Entry<EnergyObject> = Entry {
    name: "area_spring",
    description: "½ κ (A − A_0)²",
    build: build_area_spring,
};
/// The `mean_age` observer's entry.
pub const MEAN_AGE: Entry<ObserverObject> = Entry {
    name: "mean_age",
    description: "mean age of the live cells (acceptances)",
    build: build_mean_age,
};

/// The models of this library.
pub struct ClockPlugin;

impl Plugin for ClockPlugin {
    const FATE_RULES: &'static [Entry<FateObject>] = &[CLOCK];
    const ENERGY_TERMS: &'static [Entry<EnergyObject>] = &[AREA_SPRING];
    const OBSERVERS: &'static [Entry<ObserverObject>] = &[MEAN_AGE];
}
// ANCHOR_END: plugin

#[cfg(not(any(feature = "test-doubles", feature = "wrong-version", feature = "wrong-layout")))]
// ANCHOR: export
/// The root module Tessera loads.
#[abi_stable::export_root_module]
pub fn tessera_plugin_root() -> tessera_abi::TesseraPlugin_Ref {
    tessera_abi::root_module::<ClockPlugin>()
}
// ANCHOR_END: export

#[cfg(feature = "wrong-version")]
/// Test: a root module claiming the next interface version.
#[abi_stable::export_root_module]
pub fn tessera_plugin_root() -> tessera_abi::TesseraPlugin_Ref {
    tessera_abi::root_module_with_version::<ClockPlugin>(tessera_abi::INTERFACE_VERSION + 1)
}

#[cfg(feature = "test-doubles")]
mod doubles;

#[cfg(feature = "wrong-layout")]
mod wrong_layout;
