//! Boundary plugins.

pub mod box_walls;

use tessera_core::registry::{Registry, RegistryError};

/// Register the boundaries.
pub fn register(reg: &mut Registry) -> Result<(), RegistryError> {
    reg.register_boundary(box_walls::INFO, box_walls::build)
}
