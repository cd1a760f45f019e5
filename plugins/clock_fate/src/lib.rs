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
//! Each model's `config` is read and checked by `tessera_abi::config`
//! (every default filled in, every bad field reported at once).
//!
//! **May depend on:** `tessera-abi` only, like every user plugin (plus
//! `abi_stable` for the export attribute and `serde` for its config); never
//! on Tessera's other crates.

// ANCHOR: imports
pub mod clock;

use clock::Clock;
use serde::{Deserialize, Serialize};
use tessera_abi::config::{Config, Problems};
use tessera_abi::{
    CellView, Configured, EnergyInput, EnergyObject, Entry, FateObject, FateOutput, ObserverObject,
    ObserverView, Plugin, Tissue, UserEnergyTerm, UserFateRule, UserObserver,
};
// ANCHOR_END: imports

// ANCHOR: config
/// The `config` of the `clock` rule; a field left out takes its default.
#[derive(Serialize, Deserialize)]
pub struct ClockConfig {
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

impl ClockConfig {
    fn clock(&self) -> Clock {
        Clock {
            division_age: self.division_age,
            max_division: self.max_division,
            steepness: self.steepness,
            lifespan: self.lifespan,
            death_rate: self.death_rate,
        }
    }
}

impl Config for ClockConfig {
    /// The rule's own checks (shared with the built-in `clock`), each with its field.
    fn check(&self, p: &mut Problems) {
        for message in self.clock().problems() {
            // Each message is "`field` what is wrong".
            let mut parts = message.splitn(3, '`');
            let (_, field, rest) = (parts.next(), parts.next(), parts.next());
            p.push(field.unwrap_or(""), rest.unwrap_or(&message).trim_start());
        }
    }
    fn docs() -> &'static [(&'static str, &'static str, &'static str)] {
        &[
            (
                "division_age",
                "acceptances",
                "age τ_d at which p_division reaches half its maximum",
            ),
            (
                "max_division",
                "1",
                "p_max, the largest division probability per cycle",
            ),
            ("steepness", "1", "Hill exponent n of the division curve"),
            ("lifespan", "acceptances", "L: from this age on a cell may die"),
            (
                "death_rate",
                "1",
                "q, the death probability per cycle past the lifespan",
            ),
        ]
    }
}
// ANCHOR_END: config

// ANCHOR: rule
/// The `clock` rule behind the interface.
pub struct ClockRule(pub Clock);

impl UserFateRule for ClockRule {
    fn probabilities(&self, cell: &CellView<'_>, tissue: &Tissue) -> Result<FateOutput, String> {
        let (death, division) = self.0.probabilities(cell.birth, tissue.now);
        Ok(FateOutput { death, division })
    }
}

impl Configured for ClockRule {
    type Config = ClockConfig;
    fn new(c: ClockConfig) -> Self {
        ClockRule(c.clock())
    }
}
// ANCHOR_END: rule

// ANCHOR: others
/// `area_spring`: `e = ½ κ (A − A_0)²` with `κ` (ε/µm⁴) and `A_0 = domain area / N` (µm²).
#[derive(Serialize, Deserialize, Default)]
pub struct AreaSpringConfig {
    /// `κ` (ε/µm⁴), ≥ 0.
    kappa: f64,
}

impl Config for AreaSpringConfig {
    fn check(&self, p: &mut Problems) {
        p.non_negative("kappa", self.kappa, "ε/µm⁴");
    }
    fn docs() -> &'static [(&'static str, &'static str, &'static str)] {
        &[("kappa", "ε/µm⁴", "spring constant κ")]
    }
}

/// The `area_spring` term.
pub struct AreaSpring(AreaSpringConfig);

impl UserEnergyTerm for AreaSpring {
    fn cell_energy(&self, cell: &EnergyInput) -> Result<f64, String> {
        let d = cell.area - cell.reference_area;
        Ok(0.5 * self.0.kappa * d * d)
    }
}

impl Configured for AreaSpring {
    type Config = AreaSpringConfig;
    fn new(c: AreaSpringConfig) -> Self {
        AreaSpring(c)
    }
}

/// `mean_age`: column `mean_age` = mean of `now − birth` over live cells
/// (acceptances); summary `max_mean_age`, the largest sampled value; per
/// cell, `age` (to colour pictures by). Its state (the maximum so far) is
/// saved in checkpoints.
#[derive(Default, Serialize, Deserialize)]
pub struct MeanAge {
    max: f64,
}

impl UserObserver for MeanAge {
    fn columns(&self) -> Vec<String> {
        vec!["mean_age".to_string()]
    }
    fn sample(&mut self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        let cells = input.cells.as_slice();
        let sum: f64 = cells.iter().map(|c| c.age as f64).sum();
        let mean = sum / cells.len().max(1) as f64;
        self.max = self.max.max(mean);
        Ok(vec![mean])
    }
    fn summary(&self, _input: &ObserverView<'_>) -> Result<Vec<(String, f64)>, String> {
        Ok(vec![("max_mean_age".to_string(), self.max)])
    }
    fn cell_columns(&self) -> Vec<String> {
        vec!["age".to_string()]
    }
    fn cell_values(&self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        Ok(input.cells.iter().map(|c| c.age as f64).collect())
    }
    fn save_state(&self) -> Result<Option<Vec<u8>>, String> {
        tessera_abi::state::encode(self).map(Some)
    }
    fn restore_state(&mut self, state: &[u8]) -> Result<(), String> {
        *self = tessera_abi::state::decode(state)?;
        Ok(())
    }
}

impl Configured for MeanAge {
    type Config = ();
    fn new(_: ()) -> Self {
        MeanAge::default()
    }
}
// ANCHOR_END: others

// ANCHOR: plugin
/// The `clock` rule's catalogue entry.
pub const CLOCK: Entry<FateObject> = Entry::fate::<ClockRule>(
    "clock",
    "division probability rising with age, death past a lifespan",
);
/// The `area_spring` term's entry.
pub const AREA_SPRING: Entry<EnergyObject> = Entry::energy::<AreaSpring>("area_spring", "½ κ (A − A_0)²");
/// The `mean_age` observer's entry.
pub const MEAN_AGE: Entry<ObserverObject> =
    Entry::observer::<MeanAge>("mean_age", "mean age of the live cells (acceptances)");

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
