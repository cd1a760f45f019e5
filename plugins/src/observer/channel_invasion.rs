//! Invasion of a channel by real cells (paper, Results "Expansion
//! Propensity", Table 4, Figure 4).
//!
//! The channel lies beyond the mouth line `x = x_m` (`mouth_x`, µm; the
//! `channel` boundary's `width`). Phantom cells are ignored. With `R` the
//! live real cells, `r_i` a generator and `Ω_i` a clipped polygon:
//!
//! ```math
//! d_\text{lead} = \max\left(0, \max_{i \in R} (x_i - x_m)\right), \qquad
//! A_\text{inv} = \sum_{i \in R} \left|\Omega_i \cap \{x > x_m\}\right| .
//! ```
//!
//! Columns: `lead_distance` (µm, generator of the leading real cell),
//! `invaded_area` (µm², real-cell area beyond the mouth) and `invading_cells`
//! (real cells whose generator is beyond the mouth). Summary: the same three
//! at the end (`final_*`) and `max_lead_distance`, `max_invaded_area` over the
//! samples and the end state.

use tessera_core::geometry::{CellGeometry, Vec2};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::registry::{ParamSpec, Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "channel_invasion",
    description:
        "distance of the leading real cell beyond x = mouth_x (µm) and real-cell area beyond it (µm²)",
    params: &[ParamSpec::new(
        "mouth_x",
        300.0,
        "µm",
        "x of the channel mouth (the channel boundary's width)",
    )],
};

/// Factory.
pub fn build(p: &Params) -> Result<Box<dyn Observer>, Vec<String>> {
    let mouth_x = p.get("mouth_x");
    if !mouth_x.is_finite() {
        return Err(vec![format!(
            "`channel_invasion.mouth_x` must be finite, got {mouth_x}"
        )]);
    }
    Ok(Box::new(ChannelInvasion::new(mouth_x)))
}

/// Area (µm²) of the part of a cell polygon with `x > x0`: the polygon clipped
/// to the half-plane (Sutherland–Hodgman; exact for any simple polygon, as the
/// clip region is convex) and measured by the shoelace formula.
pub fn area_beyond(g: &CellGeometry, x0: f64) -> f64 {
    let mut clipped: Vec<Vec2> = Vec::with_capacity(g.edge_count() + 2);
    for e in g.edges() {
        let (a, b) = (e.a, e.b);
        let (ina, inb) = (a.x > x0, b.x > x0);
        if ina {
            clipped.push(a);
        }
        if ina != inb {
            let t = (x0 - a.x) / (b.x - a.x);
            clipped.push(Vec2::new(x0, a.y + t * (b.y - a.y)));
        }
    }
    let n = clipped.len();
    if n < 3 {
        return 0.0;
    }
    let twice: f64 = (0..n)
        .map(|i| {
            let (p, q) = (clipped[i], clipped[(i + 1) % n]);
            p.x * q.y - q.x * p.y
        })
        .sum();
    (twice / 2.0).abs()
}

/// One measurement.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Invasion {
    /// Leading real generator beyond the mouth (µm), 0 if none.
    pub lead_distance: f64,
    /// Real-cell area beyond the mouth (µm²).
    pub invaded_area: f64,
    /// Real cells with their generator beyond the mouth.
    pub invading_cells: usize,
}

/// Measure the engine's tissue against the mouth `x = mouth_x`.
pub fn measure(ctx: &ObserverContext<'_>, mouth_x: f64) -> Invasion {
    let tess = ctx.tessellation();
    let engine = ctx.engine();
    let mut m = Invasion::default();
    for &id in tess.ids() {
        if engine.is_phantom(id) {
            continue;
        }
        let Some(p) = tess.position(id) else { continue };
        if p.x > mouth_x {
            m.invading_cells += 1;
            m.lead_distance = m.lead_distance.max(p.x - mouth_x);
        }
        m.invaded_area += area_beyond(tess.geometry(id), mouth_x);
    }
    m
}

/// The observer.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ChannelInvasion {
    mouth_x: f64,
    max_lead: f64,
    max_area: f64,
}

impl ChannelInvasion {
    /// Measure against the mouth `x = mouth_x` (µm).
    pub fn new(mouth_x: f64) -> Self {
        ChannelInvasion {
            mouth_x,
            max_lead: 0.0,
            max_area: 0.0,
        }
    }

    fn record(&mut self, m: &Invasion) {
        self.max_lead = self.max_lead.max(m.lead_distance);
        self.max_area = self.max_area.max(m.invaded_area);
    }
}

impl Observer for ChannelInvasion {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    crate::checkpoint::whole_struct_state!();
    fn columns(&self) -> Vec<String> {
        ["lead_distance", "invaded_area", "invading_cells"]
            .map(String::from)
            .to_vec()
    }

    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        let m = measure(ctx, self.mouth_x);
        self.record(&m);
        row.extend([m.lead_distance, m.invaded_area, m.invading_cells as f64]);
    }

    fn summary(&self, ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        let m = measure(ctx, self.mouth_x);
        let mut me = self.clone();
        me.record(&m);
        vec![
            ("final_lead_distance".to_string(), m.lead_distance),
            ("final_invaded_area".to_string(), m.invaded_area),
            ("final_invading_cells".to_string(), m.invading_cells as f64),
            ("max_lead_distance".to_string(), me.max_lead),
            ("max_invaded_area".to_string(), me.max_area),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_core::geometry::{Edge, Neighbor};

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> CellGeometry {
        let v = [
            Vec2::new(x0, y0),
            Vec2::new(x1, y0),
            Vec2::new(x1, y1),
            Vec2::new(x0, y1),
        ];
        let edges = (0..4).map(|i| Edge {
            neighbor: Neighbor::Wall(0),
            a: v[i],
            b: v[(i + 1) % 4],
            length: v[i].dist(v[(i + 1) % 4]),
        });
        CellGeometry::from_edges((x1 - x0) * (y1 - y0), 2.0 * (x1 - x0 + y1 - y0), edges)
    }

    #[test]
    fn area_beyond_a_line_by_hand() {
        // A 10 × 4 square from x = 295 to 305: 5 × 4 = 20 µm² lie beyond 300.
        let g = square(295.0, 0.0, 305.0, 4.0);
        assert!((area_beyond(&g, 300.0) - 20.0).abs() < 1e-9);
        assert_eq!(area_beyond(&g, 310.0), 0.0);
        assert!((area_beyond(&g, 0.0) - 40.0).abs() < 1e-9);
    }
}
