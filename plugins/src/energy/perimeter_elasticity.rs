//! Cortical (perimeter) elasticity, the first term of Eq. 1.
//!
//! ```math
//! e_i = \tfrac12 k_i \left(P_i - 2\sqrt{\pi A_i}\right)^2
//! ```
//!
//! `P_0 = 2√(πA)` is the perimeter of a circle of the cell's area, so the term
//! vanishes for a circle and penalises elongation. Units: `k` in ε/µm², `P` in µm.

use tessera_core::energy::{EnergyContext, EnergyTerm};
use tessera_core::registry::PluginInfo;

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "perimeter_elasticity",
    description: "½k(P − 2√(πA))²: cortex stiffness k (cell-type field `stiffness`, ε/µm²)",
    params: &[],
};

/// The term.
#[derive(Clone, Copy, Debug, Default)]
pub struct PerimeterElasticity;

impl EnergyTerm for PerimeterElasticity {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    fn cell_energy(&self, ctx: &EnergyContext<'_>) -> f64 {
        let g = ctx.geometry;
        let p0 = 2.0 * (std::f64::consts::PI * g.area.max(0.0)).sqrt();
        let d = g.perimeter - p0;
        0.5 * ctx.mechanics.stiffness * d * d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::testutil::{mech, rect};
    use tessera_core::geometry::Neighbor::Wall;

    #[test]
    fn unit_square_matches_closed_form() {
        // Square of side 1: P = 4, P0 = 2√π; e = ½k(4 − 2√π)².
        let g = rect(1.0, 1.0, [Wall(0), Wall(1), Wall(2), Wall(3)]);
        let m = [mech(2.0, 0.0, 0.0)];
        let ctx = EnergyContext::new(0, &g, &m, 1.0);
        let expect = 0.5 * 2.0 * (4.0 - 2.0 * std::f64::consts::PI.sqrt()).powi(2);
        assert!((PerimeterElasticity.cell_energy(&ctx) - expect).abs() < 1e-14);
    }

    #[test]
    fn elongation_costs_more() {
        let sides = [Wall(0), Wall(1), Wall(2), Wall(3)];
        let m = [mech(1.0, 0.0, 0.0)];
        let sq = rect(10.0, 10.0, sides);
        let long = rect(40.0, 2.5, sides);
        let e = |g| PerimeterElasticity.cell_energy(&EnergyContext::new(0, g, &m, 100.0));
        assert!(e(&long) > e(&sq));
    }
}
