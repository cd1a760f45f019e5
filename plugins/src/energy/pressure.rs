//! Internal pressure, the third term of Eq. 1.
//!
//! ```math
//! e_i = -\lambda_i \log\frac{A_i}{A_0}, \qquad A_0 = \frac{\text{domain area}}{N}
//! ```
//!
//! With `λ > 0` a cell gains energy by growing; since the areas sum to the
//! domain area, the sum over cells is smallest when all areas equal `A_0`.
//! A dying cell gets `λ < 0` and shrinks. Units: `λ` in ε, areas in µm².
//! At `A = 0` the term is `+∞` for `λ > 0` (the move is rejected).

use tessera_core::energy::{EnergyContext, EnergyTerm};
use tessera_core::registry::PluginInfo;

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "pressure",
    description: "−λ log(A/A0) with A0 = domain area / N; λ is the cell-type field `pressure` (ε)",
    params: &[],
};

/// The term.
#[derive(Clone, Copy, Debug, Default)]
pub struct Pressure;

impl EnergyTerm for Pressure {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    fn cell_energy(&self, ctx: &EnergyContext<'_>) -> f64 {
        let lambda = ctx.mechanics.pressure;
        if lambda == 0.0 {
            return 0.0;
        }
        -lambda * (ctx.geometry.area / ctx.reference_area).ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::testutil::{mech, rect};
    use tessera_core::geometry::Neighbor::Wall;

    #[test]
    fn zero_at_reference_area_and_log_elsewhere() {
        let sides = [Wall(0), Wall(1), Wall(2), Wall(3)];
        let m = [mech(0.0, 0.0, 2.0)];
        let g = rect(10.0, 10.0, sides);
        assert_eq!(Pressure.cell_energy(&EnergyContext::new(0, &g, &m, 100.0)), 0.0);
        let e = Pressure.cell_energy(&EnergyContext::new(0, &g, &m, 100.0 * std::f64::consts::E));
        assert!((e - 2.0).abs() < 1e-14);
    }

    #[test]
    fn vanishing_cell_is_infinitely_costly_not_nan() {
        let g = rect(0.0, 1.0, [Wall(0), Wall(1), Wall(2), Wall(3)]);
        let m = [mech(0.0, 0.0, 1.0)];
        let e = Pressure.cell_energy(&EnergyContext::new(0, &g, &m, 100.0));
        assert_eq!(e, f64::INFINITY);
    }
}
