//! Helpers shared by the integration tests: engine set-ups.

use tessera_core::engine::Engine;
use tessera_core::fate::{FateConfig, FateSetup, ReferenceMeans};
use tessera_plugins::fate::random::RandomFate;

/// Attaches the `random` fate rule (probability `p` of death and of
/// division per cycle) with the reference means of the current tissue.
pub fn attach_random_fate(e: &mut Engine, p: f64, config: FateConfig) {
    let means = ReferenceMeans::of(e.tessellation());
    e.set_fate(FateSetup {
        rule: Box::new(RandomFate::new(p)),
        config,
        means,
    })
    .unwrap();
}
