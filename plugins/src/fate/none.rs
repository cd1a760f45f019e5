//! `none`: cells never die or divide.

use tessera_core::fate::{FateContext, FateProbabilities, FateRule};
use tessera_core::registry::PluginInfo;

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "none",
    description: "no death and no division",
    params: &[],
};

/// The rule.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoFate;

impl FateRule for NoFate {
    fn probabilities(&self, _ctx: &FateContext<'_>) -> FateProbabilities {
        FateProbabilities {
            death: 0.0,
            division: 0.0,
        }
    }
}
