//! Intercellular adhesion, the second term of Eq. 1.
//!
//! ```math
//! e_i = -\tfrac12 \sum_{j \in \text{neighbours}(i)} \min(\gamma_i, \gamma_j)\, l_{ij}
//! ```
//!
//! Edges against the domain wall have `γ = 0`. Summed over cells every
//! cell–cell interface counts once in full: `E_adh = −Σ_edges γ_ij l_ij`.
//! Units: `γ` in ε/µm, `l` in µm.

use tessera_core::energy::{EnergyContext, EnergyTerm};
use tessera_core::geometry::Neighbor;
use tessera_core::registry::PluginInfo;

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "adhesion",
    description: "−½Σ γ_ij l_ij with γ_ij the lower of the two cells' `adhesion` (ε/µm); 0 at walls",
    params: &[],
};

/// The term.
#[derive(Clone, Copy, Debug, Default)]
pub struct Adhesion;

impl EnergyTerm for Adhesion {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    fn cell_energy(&self, ctx: &EnergyContext<'_>) -> f64 {
        let gi = ctx.mechanics.adhesion;
        let mut sum = 0.0;
        for (across, length) in ctx.geometry.sides() {
            if let Neighbor::Cell(j) = across {
                sum += gi.min(ctx.mechanics_of(j).adhesion) * length;
            }
        }
        -0.5 * sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::testutil::{mech, rect};
    use tessera_core::geometry::Neighbor::{Cell, Wall};

    #[test]
    fn uses_lower_coefficient_and_ignores_walls() {
        // 2 × 1 rectangle: bottom (len 2) faces cell 1 (γ=1), right (len 1) faces cell 2 (γ=5),
        // top (len 2) faces the wall, left (len 1) faces cell 1. Cell 0 has γ = 3.
        let g = rect(2.0, 1.0, [Cell(1), Cell(2), Wall(0), Cell(1)]);
        let m = [mech(0.0, 3.0, 0.0), mech(0.0, 1.0, 0.0), mech(0.0, 5.0, 0.0)];
        let ctx = EnergyContext::new(0, &g, &m, 1.0);
        let expect = -0.5 * (1.0 * 2.0 + 3.0 * 1.0 + 1.0 * 1.0);
        assert!((Adhesion.cell_energy(&ctx) - expect).abs() < 1e-15);
    }
}
