//! Fate (death and division) rules.

pub mod none;

use tessera_core::registry::{Registry, RegistryError};

/// Register the rules.
pub fn register(reg: &mut Registry) -> Result<(), RegistryError> {
    reg.register_fate(none::INFO, |_| Ok(Box::new(none::NoFate)))
}
