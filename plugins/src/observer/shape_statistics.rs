//! Distributions of cell area, perimeter and shape index `S = P/√A`.
//!
//! Reported for all cells and for *interior* cells (no edge on the wall),
//! since the paper's relaxed means (area 105.7 µm² with 900 cells in
//! 90 000 µm²) cannot be all-cell means. Kurtosis is the plain fourth
//! standardised moment (normal = 3), see [`Moments`].

use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::registry::PluginInfo;
use tessera_core::stats::Moments;

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "shape_statistics",
    description:
        "mean, sd and kurtosis of area (µm²), perimeter (µm) and shape index P/√A, all and interior cells",
    params: &[],
};

/// The observer.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShapeStatistics;

/// Area, perimeter and shape samples of one cell population.
#[derive(Clone, Debug, Default)]
pub struct Distributions {
    /// Areas (µm²).
    pub area: Vec<f64>,
    /// Perimeters (µm).
    pub perimeter: Vec<f64>,
    /// Shape indices (1).
    pub shape: Vec<f64>,
}

/// (all cells, interior cells).
pub fn distributions(ctx: &ObserverContext<'_>) -> (Distributions, Distributions) {
    let tess = ctx.tessellation();
    let mut all = Distributions::default();
    let mut interior = Distributions::default();
    for &id in tess.ids() {
        let g = tess.geometry(id);
        let s = g.perimeter / g.area.sqrt();
        for d in [&mut all]
            .into_iter()
            .chain((!g.touches_wall()).then_some(&mut interior))
        {
            d.area.push(g.area);
            d.perimeter.push(g.perimeter);
            d.shape.push(s);
        }
    }
    (all, interior)
}

impl Observer for ShapeStatistics {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    fn columns(&self) -> Vec<String> {
        [
            "interior_mean_area",
            "interior_mean_perimeter",
            "interior_mean_shape",
        ]
        .map(String::from)
        .to_vec()
    }

    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        let (_, interior) = distributions(ctx);
        row.push(Moments::of(&interior.area).mean);
        row.push(Moments::of(&interior.perimeter).mean);
        row.push(Moments::of(&interior.shape).mean);
    }

    fn summary(&self, ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        let (all, interior) = distributions(ctx);
        let mut out = Vec::new();
        for (set, d) in [("all", &all), ("interior", &interior)] {
            out.push((format!("{set}.count"), d.area.len() as f64));
            for (q, xs) in [
                ("area", &d.area),
                ("perimeter", &d.perimeter),
                ("shape", &d.shape),
            ] {
                let m = Moments::of(xs);
                out.push((format!("{set}.{q}.mean"), m.mean));
                out.push((format!("{set}.{q}.sd"), m.sd));
                out.push((format!("{set}.{q}.kurtosis"), m.kurtosis));
            }
        }
        out
    }
}
