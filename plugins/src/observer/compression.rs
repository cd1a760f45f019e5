//! What a compression run is fitted against (paper, "Tissue Mechanical
//! Properties", Figure 3 A–B): the energy trace, the cell density and the
//! wall position.
//!
//! ```math
//! x_w = \min_{v \in \text{domain}} v_x, \qquad
//! s = 1 - \frac{w}{w_0}, \qquad
//! \rho = \frac{N}{A_\text{domain}} \cdot 10^6, \qquad
//! \Delta E = E - E_0
//! ```
//!
//! Columns: `wall_x` (µm, the left edge of the domain), `strain` `s` (1, from
//! the domain's width `w` against its width `w_0` at the first sample),
//! `domain_area` (µm²), `density` ρ (cells per mm²) and `energy_change` ΔE
//! (ε, the total energy against its value at the first sample — the run's
//! start, since the run loop samples before the first iteration). ΔE is the
//! `y` that `tessera fit` takes; its `x` is the `acceptances` column.
//!
//! Summary: `initial_density`, `final_density`, `final_strain`,
//! `final_energy_change`, `max_energy_change`.
//!
//! The observer reads the domain, so it works with any boundary.

use tessera_core::geometry::Polygon;
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::registry::PluginInfo;

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "compression",
    description: "wall position, strain, domain area, cell density (1/mm²) and energy change E − E0 (ε)",
    params: &[],
};

/// Cells per mm² for `n` cells in `area` µm².
pub fn density_per_mm2(n: usize, area: f64) -> f64 {
    if area > 0.0 {
        n as f64 / area * 1e6
    } else {
        f64::NAN
    }
}

fn width(domain: &Polygon) -> f64 {
    let (lo, hi) = domain.bounding_box();
    hi.x - lo.x
}

/// The observer.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Compression {
    start: Option<(f64, f64, f64)>,
    max_change: f64,
}

impl Observer for Compression {
    crate::checkpoint::whole_struct_state!();
    fn columns(&self) -> Vec<String> {
        ["wall_x", "strain", "domain_area", "density", "energy_change"]
            .map(String::from)
            .to_vec()
    }

    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        let tess = ctx.tessellation();
        let domain = tess.domain();
        let (w, e) = (width(domain), ctx.total_energy());
        let density = density_per_mm2(tess.len(), domain.area());
        let (w0, e0, _) = *self.start.get_or_insert((w, e, density));
        let change = e - e0;
        self.max_change = self.max_change.max(change);
        row.extend([
            domain.bounding_box().0.x,
            1.0 - w / w0,
            domain.area(),
            density,
            change,
        ]);
    }

    fn summary(&self, ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        let tess = ctx.tessellation();
        let domain = tess.domain();
        let (w0, e0, rho0) = self
            .start
            .unwrap_or((width(domain), ctx.total_energy(), f64::NAN));
        vec![
            ("initial_density".into(), rho0),
            ("final_density".into(), density_per_mm2(tess.len(), domain.area())),
            ("final_strain".into(), 1.0 - width(domain) / w0),
            ("final_energy_change".into(), ctx.total_energy() - e0),
            (
                "max_energy_change".into(),
                self.max_change.max(ctx.total_energy() - e0),
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_is_cells_per_square_millimetre() {
        // 900 cells in 300 × 300 µm = 0.09 mm² → 10 000 per mm².
        assert!((density_per_mm2(900, 90_000.0) - 10_000.0).abs() < 1e-9);
        assert!(density_per_mm2(3, 0.0).is_nan());
    }
}
