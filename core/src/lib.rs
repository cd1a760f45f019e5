//! # tessera-core
//!
//! The engine of Tessera: the clipped Voronoi tessellation, the extension
//! traits (energy terms, fate rules, boundaries, observers), the plugin
//! registry and the Metropolis Monte Carlo engine.
//!
//! **May depend on:** no other workspace crate; it is the base every other
//! one builds on (`spade`, `rand`, `serde`, `postcard`).
//!
//! **Architecture invariant:** this crate never does file IO and never prints;
//! it returns typed errors and logs through `tracing`.
//!
//! Units used throughout: length µm, area µm², energy in the energy unit `ε`
//! (see the book, "Units"), time in accepted configurations ("acceptances").

pub mod boundary;
pub mod cell;
pub mod checkpoint;
pub mod energy;
pub mod engine;
pub mod fate;
pub mod geometry;
pub mod observer;
pub mod placement;
pub mod quantity;
pub mod registry;
pub mod run;
pub mod saved;
pub mod state;
pub mod stats;
pub mod status;

/// The one random-number generator type used everywhere. It is seeded from
/// the scenario and passed explicitly; there is no global RNG.
pub type SimRng = rand_chacha::ChaCha8Rng;

/// Build the simulation RNG from a seed.
pub fn rng_from_seed(seed: u64) -> SimRng {
    use rand::SeedableRng;
    SimRng::seed_from_u64(seed)
}
