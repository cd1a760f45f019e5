//! Observers (measurements).

pub mod shape_statistics;

use tessera_core::registry::{Registry, RegistryError};

/// Register the observers.
pub fn register(reg: &mut Registry) -> Result<(), RegistryError> {
    reg.register_observer(shape_statistics::INFO, |_| {
        Ok(Box::new(shape_statistics::ShapeStatistics))
    })
}
