//! Test doubles for Tessera's own tests (feature `test-doubles`).

use super::parse_config;
use serde::Deserialize;
use std::sync::atomic::{AtomicU64, Ordering};
use tessera_abi::{
    EnergyInput, EnergyObject, FateInput, FateObject, FateOutput, ObserverInput, ObserverObject,
    UserEnergyTerm, UserFateRule, UserObserver,
};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct At {
    at: u64,
}

struct Panicking(u64);

impl UserFateRule for Panicking {
    fn probabilities(&self, cell: &FateInput) -> Result<FateOutput, String> {
        if cell.now >= self.0 {
            panic!("deliberate test panic at acceptance {}", cell.now);
        }
        Ok(FateOutput {
            death: 0.0,
            division: 0.0,
        })
    }
}

pub fn build_panicking(config: &str) -> Result<FateObject, String> {
    let c: At = parse_config(config)?;
    Ok(FateObject::new(Panicking(c.at)))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Invalid {
    death: f64,
    division: f64,
}

impl UserFateRule for Invalid {
    fn probabilities(&self, _cell: &FateInput) -> Result<FateOutput, String> {
        Ok(FateOutput {
            death: self.death,
            division: self.division,
        })
    }
}

pub fn build_invalid(config: &str) -> Result<FateObject, String> {
    // `NaN` is written `NaN` in RON.
    Ok(FateObject::new(parse_config::<Invalid>(config)?))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Calls {
    calls: u64,
}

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

pub fn build_panicking_energy(config: &str) -> Result<EnergyObject, String> {
    let c: Calls = parse_config(config)?;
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
    fn sample(&mut self, input: &ObserverInput<'_>) -> Result<Vec<f64>, String> {
        if input.acceptances >= self.0 {
            panic!("deliberate test panic in an observer");
        }
        Ok(vec![input.acceptances as f64])
    }
}

pub fn build_panicking_observer(config: &str) -> Result<ObserverObject, String> {
    let c: At = parse_config(config)?;
    Ok(ObserverObject::new(PanickingObserver(c.at)))
}
