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

use tessera_core::cell::{CellType, Mechanics};
use tessera_core::engine::{Engine, EngineError, EngineSetup, MonteCarloConfig};
use tessera_core::geometry::Polygon;
use tessera_core::placement::{self, PlacementError};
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

/// Errors of [`random_box_engine`].
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The box is invalid.
    #[error("invalid box: {}", .0.join("; "))]
    Box(Vec<String>),
    /// The cells could not be placed.
    #[error(transparent)]
    Placement(#[from] PlacementError),
    /// The engine refused the setup.
    #[error(transparent)]
    Engine(#[from] EngineError),
}

/// An engine with `n` cells of one type placed uniformly at random in a
/// `side × side` µm box with fixed walls and the Eq. 1 energy — the set-up of
/// the paper's initial optimisation, for benchmarks, sweeps and tests.
pub fn random_box_engine(
    n: usize,
    side: f64,
    mechanics: Mechanics,
    monte_carlo: MonteCarloConfig,
    seed: u64,
) -> Result<Engine, SetupError> {
    let mut rng = tessera_core::rng_from_seed(seed);
    let domain =
        Polygon::rectangle(0.0, 0.0, side, side).map_err(|e| SetupError::Box(vec![e.to_string()]))?;
    let points = placement::uniform_random(&domain, n, &mut rng)?;
    Ok(Engine::new(EngineSetup {
        boundary: Box::new(boundary::box_walls::BoxWalls::new(side, side).map_err(SetupError::Box)?),
        energy_terms: energy::eq1(),
        cell_types: vec![CellType::new("epithelial", mechanics)],
        cells: placement::initial_cells(points, 0),
        monte_carlo,
        rng,
    })?)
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
