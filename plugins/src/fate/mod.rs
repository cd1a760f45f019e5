//! Fate (death and division) rules.
//!
//! `none` switches fates off; `random`, `area`, `perimeter` and `shape` are the
//! four rules of Reddy & Katira, Table 1. The shared formulas, reference values
//! and numerical conventions are in [`common`].

pub mod area;
pub mod clock;
pub mod common;
pub mod none;
pub mod perimeter;
pub mod random;
pub mod shape;

use tessera_core::registry::{Registry, RegistryError};

/// Register the rules.
pub fn register(reg: &mut Registry) -> Result<(), RegistryError> {
    reg.register_fate(none::INFO, |_| Ok(Box::new(none::NoFate)))?;
    reg.register_fate(random::INFO, random::build)?;
    reg.register_fate(area::INFO, area::build)?;
    reg.register_fate(perimeter::INFO, perimeter::build)?;
    reg.register_fate(shape::INFO, shape::build)?;
    reg.register_fate(clock::INFO, clock::build)
}

#[cfg(test)]
mod tests {
    use tessera_core::registry::Params;

    #[test]
    fn all_table_1_rules_are_registered_and_build_with_defaults() {
        let reg = crate::builtin_registry();
        for name in ["none", "random", "area", "perimeter", "shape", "clock"] {
            let entry = reg.fate(name).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(entry.info.name, name);
            let params = Params::defaults(&entry.info).unwrap();
            assert!((entry.factory)(&params).is_ok(), "{name}");
        }
    }
}
