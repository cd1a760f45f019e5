//! Test doubles for Tessera's own tests (feature `test-doubles`).

use super::{AREA_SPRING, CLOCK, MEAN_AGE};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use tessera_abi::config::{parse, Config};
use tessera_abi::{
    CellView, EnergyInput, EnergyObject, Entry, FateObject, FateOutput, Needs, ObserverObject, ObserverView,
    Plugin, Tissue, UserEnergyTerm, UserFateRule, UserObserver,
};

/// The example's models plus the test doubles.
pub struct WithDoubles;

impl Plugin for WithDoubles {
    const FATE_RULES: &'static [Entry<FateObject>] = &[
        CLOCK,
        Entry::raw(
            "panicking",
            "test double: panics once now ≥ config.at",
            build_panicking,
        ),
        Entry::raw(
            "invalid",
            "test double: returns config.death, config.division",
            build_invalid,
        ),
    ];
    const ENERGY_TERMS: &'static [Entry<EnergyObject>] = &[
        AREA_SPRING,
        Entry::raw(
            "panicking",
            "test double: panics after config.calls calls",
            build_panicking_energy,
        ),
    ];
    const OBSERVERS: &'static [Entry<ObserverObject>] = &[
        MEAN_AGE,
        Entry::raw(
            "panicking",
            "test double: panics at the sample with acceptances ≥ config.at",
            build_panicking_observer,
        ),
        Entry::raw(
            "term_energy_sum",
            "test double: the sum of every cell's term_energies (declares TERM_ENERGIES if config.declare)",
            build_term_energy_sum,
        ),
    ];
}

/// The root module of the test build.
#[abi_stable::export_root_module]
pub fn tessera_plugin_root() -> tessera_abi::TesseraPlugin_Ref {
    tessera_abi::root_module::<WithDoubles>()
}

#[derive(Serialize, Deserialize, Default)]
struct At {
    at: u64,
}
impl Config for At {}

struct Panicking(u64);

impl UserFateRule for Panicking {
    fn probabilities(&self, _cell: &CellView<'_>, tissue: &Tissue) -> Result<FateOutput, String> {
        // The `doubles-fixed` build is the same rule "fixed": it never panics.
        if tissue.now >= self.0 && !cfg!(feature = "doubles-fixed") {
            panic!("deliberate test panic at acceptance {}", tissue.now);
        }
        Ok(FateOutput {
            death: 0.0,
            division: 0.0,
        })
    }
}

fn build_panicking(config: &str) -> Result<FateObject, String> {
    let c: At = parse(config)?;
    Ok(FateObject::new(Panicking(c.at)))
}

#[derive(Serialize, Deserialize, Default)]
struct Invalid {
    death: f64,
    division: f64,
}
impl Config for Invalid {}

impl UserFateRule for Invalid {
    fn probabilities(&self, _cell: &CellView<'_>, _tissue: &Tissue) -> Result<FateOutput, String> {
        Ok(FateOutput {
            death: self.death,
            division: self.division,
        })
    }
}

fn build_invalid(config: &str) -> Result<FateObject, String> {
    // `NaN` is written `NaN` in RON.
    Ok(FateObject::new(parse::<Invalid>(config)?))
}

#[derive(Serialize, Deserialize, Default)]
struct Calls {
    calls: u64,
}
impl Config for Calls {}

struct PanickingEnergy {
    after: u64,
    calls: AtomicU64,
}

impl UserEnergyTerm for PanickingEnergy {
    fn cell_energy(&self, _cell: &EnergyInput) -> Result<f64, String> {
        if self.calls.fetch_add(1, Ordering::Relaxed) >= self.after {
            panic!("deliberate test panic in an energy term");
        }
        Ok(0.0)
    }
}

fn build_panicking_energy(config: &str) -> Result<EnergyObject, String> {
    let c: Calls = parse(config)?;
    Ok(EnergyObject::new(PanickingEnergy {
        after: c.calls,
        calls: AtomicU64::new(0),
    }))
}

struct PanickingObserver(u64);

impl UserObserver for PanickingObserver {
    fn columns(&self) -> Vec<String> {
        vec!["doomed".to_string()]
    }
    fn save_state(&self) -> Result<Option<Vec<u8>>, String> {
        Ok(None)
    }
    fn sample(&mut self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        if input.acceptances >= self.0 {
            panic!("deliberate test panic in an observer");
        }
        Ok(vec![input.acceptances as f64])
    }
}

fn build_panicking_observer(config: &str) -> Result<ObserverObject, String> {
    let c: At = parse(config)?;
    Ok(ObserverObject::new(PanickingObserver(c.at)))
}

#[derive(Serialize, Deserialize, Default)]
struct Declare {
    declare: bool,
}
impl Config for Declare {}

/// Column `term_energy_sum`: Σ over cells of Σ `term_energies` (0 when
/// the engine maintains none, i.e. without the declaration).
struct TermEnergySum(bool);

impl UserObserver for TermEnergySum {
    fn columns(&self) -> Vec<String> {
        vec!["term_energy_sum".to_string()]
    }
    fn needs(&self) -> Needs {
        if self.0 {
            Needs::TERM_ENERGIES
        } else {
            Needs::NONE
        }
    }
    fn save_state(&self) -> Result<Option<Vec<u8>>, String> {
        Ok(None)
    }
    fn sample(&mut self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        Ok(vec![input
            .cells
            .iter()
            .map(|c| c.term_energies.iter().sum::<f64>())
            .sum()])
    }
}

fn build_term_energy_sum(config: &str) -> Result<ObserverObject, String> {
    let c: Declare = parse(config)?;
    Ok(ObserverObject::new(TermEnergySum(c.declare)))
}
