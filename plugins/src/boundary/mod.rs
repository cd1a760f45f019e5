//! Boundary plugins.

pub mod box_walls;
pub mod channel;
pub mod compressing_wall;

use tessera_core::registry::{Registry, RegistryError};

/// Register the boundaries.
pub fn register(reg: &mut Registry) -> Result<(), RegistryError> {
    reg.register_boundary(box_walls::INFO, box_walls::build)?;
    reg.register_boundary(compressing_wall::INFO, compressing_wall::build)?;
    reg.register_boundary(channel::INFO, channel::build)
}
