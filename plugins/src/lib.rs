//! # tessera-plugins
//!
//! The built-in plugins: the three terms of the paper's Eq. 1, the box
//! walls, the `none` fate rule and the shape-statistics observer. Each lives
//! in its own file and registers under a stable name in [`register_builtins`].
//!
//! **Architecture invariant:** plugins compute; they never mutate the tissue.

pub mod boundary;
pub mod energy;
pub mod fate;
pub mod observer;

use tessera_core::registry::{Registry, RegistryError};

/// Register every built-in plugin.
pub fn register_builtins(reg: &mut Registry) -> Result<(), RegistryError> {
    energy::register(reg)?;
    boundary::register(reg)?;
    fate::register(reg)?;
    observer::register(reg)?;
    Ok(())
}

/// A registry holding exactly the built-in plugins.
pub fn builtin_registry() -> Registry {
    let mut reg = Registry::new();
    register_builtins(&mut reg).expect("built-in plugin names are unique");
    reg
}

#[cfg(test)]
mod tests {
    #[test]
    fn builtins_register_once_and_twice_fails() {
        let mut reg = super::builtin_registry();
        assert!(super::register_builtins(&mut reg).is_err());
        assert!(reg.energy("adhesion").is_ok());
        assert!(reg.boundary("box_walls").is_ok());
        assert!(reg.fate("none").is_ok());
        assert!(reg.observer("shape_statistics").is_ok());
    }
}
