//! The three terms of the paper's Eq. 1, one file each.
//!
//! ```math
//! E_i = \tfrac12 k (P_i - P_0)^2 - \tfrac12 \sum_j \gamma_{ij} l_{ij} - \lambda \log\frac{A_i}{A_0},
//! \qquad P_0 = 2\sqrt{\pi A_i}
//! ```
//!
//! Each term reads its coefficient from the cell's [`Mechanics`](tessera_core::cell::Mechanics)
//! (set per cell type in the scenario), so the terms themselves take no parameters.

pub mod adhesion;
pub mod perimeter_elasticity;
pub mod pressure;

use tessera_core::energy::EnergyTerm;
use tessera_core::registry::{Registry, RegistryError};

/// The three terms of Eq. 1, in the paper's order.
pub fn eq1() -> Vec<Box<dyn EnergyTerm>> {
    vec![
        Box::new(perimeter_elasticity::PerimeterElasticity),
        Box::new(adhesion::Adhesion),
        Box::new(pressure::Pressure),
    ]
}

/// Register the three energy terms.
pub fn register(reg: &mut Registry) -> Result<(), RegistryError> {
    reg.register_energy(perimeter_elasticity::INFO, |_| {
        Ok(Box::new(perimeter_elasticity::PerimeterElasticity))
    })?;
    reg.register_energy(adhesion::INFO, |_| Ok(Box::new(adhesion::Adhesion)))?;
    reg.register_energy(pressure::INFO, |_| Ok(Box::new(pressure::Pressure)))?;
    Ok(())
}

#[cfg(test)]
pub(crate) mod testutil {
    use tessera_core::cell::Mechanics;
    use tessera_core::geometry::{CellGeometry, Edge, Neighbor, Vec2};

    /// An axis-aligned `w × h` rectangle cell whose four edges face the given neighbours.
    pub fn rect(w: f64, h: f64, sides: [Neighbor; 4]) -> CellGeometry {
        let p = [
            Vec2::new(0.0, 0.0),
            Vec2::new(w, 0.0),
            Vec2::new(w, h),
            Vec2::new(0.0, h),
        ];
        let edges = (0..4).map(|k| Edge {
            neighbor: sides[k],
            a: p[k],
            b: p[(k + 1) % 4],
            length: (p[(k + 1) % 4] - p[k]).norm(),
        });
        CellGeometry::from_edges(w * h, 2.0 * (w + h), edges)
    }

    pub fn mech(k: f64, g: f64, l: f64) -> Mechanics {
        Mechanics {
            stiffness: k,
            adhesion: g,
            pressure: l,
        }
    }
}
