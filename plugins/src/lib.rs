//! # tessera-plugins
//!
//! The built-in plugins: the three terms of the paper's Eq. 1, the box
//! walls, the `none` fate rule and the shape-statistics observer. Each lives
//! in its own file and registers under a stable name in [`register_builtins`].
//!
//! **May depend on:** `tessera-core` only (the traits it implements).
//!
//! **Architecture invariant:** plugins compute; they never mutate the tissue.
//! A parameter that selects one of several behaviours is a named choice
//! (`ParamSpec::choice`), never a number. No IO, no printing.

pub mod boundary;
mod checkpoint;
pub mod energy;
pub mod fate;
pub mod observer;

use tessera_core::boundary::Boundary;
use tessera_core::cell::{CellType, Mechanics};
use tessera_core::engine::{Engine, EngineError, EngineSetup, MonteCarloConfig};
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
    let walls = boundary::box_walls::BoxWalls::new(side, side).map_err(SetupError::Box)?;
    let mut rng = tessera_core::rng_from_seed(seed);
    let points = placement::uniform_random(&walls.initial_domain(), n, &mut rng)?;
    let setup = eq1_setup(Box::new(walls), points, mechanics, monte_carlo, rng);
    Ok(Engine::new(setup)?)
}

/// An engine with `n` cells of one type placed uniformly at random in the
/// initial domain of `boundary`, with the Eq. 1 energy.
pub fn random_engine(
    boundary: Box<dyn tessera_core::boundary::Boundary>,
    n: usize,
    mechanics: Mechanics,
    monte_carlo: MonteCarloConfig,
    seed: u64,
) -> Result<Engine, SetupError> {
    let mut rng = tessera_core::rng_from_seed(seed);
    let points = placement::uniform_random(&boundary.initial_domain(), n, &mut rng)?;
    engine_from_points(boundary, points, mechanics, monte_carlo, rng)
}

/// An engine with one cell of one type at each of `points`, with the Eq. 1
/// energy and the given (already seeded) random-number generator.
pub fn engine_from_points(
    boundary: Box<dyn tessera_core::boundary::Boundary>,
    points: Vec<tessera_core::geometry::Vec2>,
    mechanics: Mechanics,
    monte_carlo: MonteCarloConfig,
    rng: tessera_core::SimRng,
) -> Result<Engine, SetupError> {
    Ok(Engine::new(eq1_setup(
        boundary,
        points,
        mechanics,
        monte_carlo,
        rng,
    ))?)
}

/// One cell of one type at each of `points`, with the Eq. 1 energy.
fn eq1_setup(
    boundary: Box<dyn tessera_core::boundary::Boundary>,
    points: Vec<tessera_core::geometry::Vec2>,
    mechanics: Mechanics,
    monte_carlo: MonteCarloConfig,
    rng: tessera_core::SimRng,
) -> EngineSetup {
    EngineSetup {
        boundary,
        energy_terms: energy::eq1(),
        cell_types: vec![CellType::new("epithelial", mechanics)],
        cells: placement::initial_cells(points, 0),
        monte_carlo,
        rng,
        reference_area: tessera_core::engine::ReferenceArea::TracksDomain,
    }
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
