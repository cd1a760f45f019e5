//! A box whose left wall moves right at a constant rate: uniaxial compression
//! at a constant strain rate (paper, "Tissue Mechanical Properties").
//!
//! ```math
//! x_w(t) = \min\bigl(\dot\varepsilon\,(t - t_0)_+,\; s_{\max} W\bigr),
//! \qquad \text{domain} = [x_w, W] \times [0, H]
//! ```
//!
//! - `t` counts accepted configurations (the paper's "Iter", the unit in
//!   which it gives ε̇ and τ_r), or proposals with `clock: proposals`.
//! - `rate` ε̇ is in nm per Iter (the paper: 0.1–40, 2 for its tables).
//! - The wall moves in steps of at least `quantum` µm (default 0.05 µm,
//!   0.5 % of a cell diameter, i.e. every 25 Iter at 2 nm/Iter), and at most
//!   once per iteration: every step re-clips all cells, so stepping every
//!   acceptance at slow rates would cost O(N) per acceptance for a
//!   displacement far below the Monte Carlo step (0.5 µm).
//! - It stops at `max_strain` × W and stays there.
//!
//! **A generator the wall reaches.** Generators never leave the domain: when
//! the wall moves from `x_old` to `x_w`, every generator with
//! `x < x_w + L` (`L` = `layer`, default 0.25 µm, at most a quarter of the
//! remaining width) is mapped by the increasing affine map of
//! `[x_old, x_w + L]` onto `[x_w + L/2, x_w + L]`, keeping its `y`. The map is
//! continuous at `x_w + L` (cells beyond it do not move) and strictly
//! increasing, so distinct generators stay distinct and keep their order:
//! no cell gets zero or negative area, and since every area stays positive
//! the energies stay finite. Monte Carlo moves then relax the pushed layer.
//! Past the point where the cells fit, the cells become slivers, still of
//! positive area (tested to 97 % strain).

use tessera_core::boundary::{Boundary, BoundaryContext};
use tessera_core::geometry::{Polygon, Vec2};
use tessera_core::registry::{Choice, ParamSpec, Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "compressing_wall",
    description: "box [x_w(t), width] × [0, height] whose left wall moves right at `rate` nm per Iter",
    params: &[
        ParamSpec::new("width", 300.0, "µm", "initial box width").at_least(1e-6),
        ParamSpec::new("height", 300.0, "µm", "box height").at_least(1e-6),
        ParamSpec::new("rate", 2.0, "nm/Iter", "strain rate ε̇: wall speed").at_least(0.0),
        ParamSpec::new("start", 0.0, "Iter", "time at which the wall starts to move").at_least(0.0),
        ParamSpec::new(
            "max_strain",
            0.5,
            "1",
            "the wall stops after travelling this fraction of the width",
        )
        .range(0.0, 0.99),
        ParamSpec::new("quantum", 0.05, "µm", "smallest wall step").at_least(1e-9),
        ParamSpec::new(
            "layer",
            0.25,
            "µm",
            "generators within this distance of the wall are pushed",
        )
        .at_least(1e-9),
        ParamSpec::choice("clock", "acceptances", CLOCKS, "what the wall's time t counts"),
    ],
};

/// The options of `clock`.
pub const CLOCKS: &[Choice] = &[
    Choice {
        name: "acceptances",
        description:
            "accepted configurations, the time axis of max_acceptances and the time series (the paper's Iter)",
    },
    Choice {
        name: "proposals",
        description: "proposals (iterations), accepted or not",
    },
];

/// The moving-wall box.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct CompressingWall {
    width: f64,
    height: f64,
    /// µm per Iter.
    speed: f64,
    start: f64,
    max_travel: f64,
    quantum: f64,
    layer: f64,
    count_proposals: bool,
    /// Current wall position (µm).
    applied: f64,
}

impl CompressingWall {
    /// A `width × height` box compressed from the left at `rate_nm` nm per Iter.
    pub fn new(width: f64, height: f64, rate_nm: f64) -> Result<Self, Vec<String>> {
        if !(width > 0.0 && height > 0.0 && width.is_finite() && height.is_finite()) {
            return Err(vec![format!(
                "compressing_wall: width and height must be positive and finite (got {width} × {height})"
            )]);
        }
        if !(rate_nm >= 0.0 && rate_nm.is_finite()) {
            return Err(vec![format!(
                "compressing_wall: rate must be ≥ 0 (got {rate_nm})"
            )]);
        }
        Ok(CompressingWall {
            width,
            height,
            speed: rate_nm * 1e-3,
            start: 0.0,
            max_travel: 0.5 * width,
            quantum: 0.05,
            layer: 0.25,
            count_proposals: false,
            applied: 0.0,
        })
    }

    /// Where the wall should be at time `t` (Iter), before quantisation (µm).
    pub fn target(&self, t: f64) -> f64 {
        ((t - self.start).max(0.0) * self.speed).min(self.max_travel)
    }

    /// Current wall position (µm).
    pub fn position(&self) -> f64 {
        self.applied
    }

    fn domain_at(&self, x: f64) -> Option<Polygon> {
        Polygon::rectangle(x, 0.0, self.width, self.height).ok()
    }
}

/// Factory.
pub fn build(p: &Params) -> Result<Box<dyn Boundary>, Vec<String>> {
    let mut w = CompressingWall::new(p.get("width"), p.get("height"), p.get("rate"))?;
    w.start = p.get("start");
    w.max_travel = p.get("max_strain") * w.width;
    w.quantum = p.get("quantum");
    w.layer = p.get("layer");
    w.count_proposals = match p.choice("clock") {
        "acceptances" => false,
        "proposals" => true,
        other => return Err(vec![format!("compressing_wall: no clock is called `{other}`")]),
    };
    Ok(Box::new(w))
}

fn left(domain: &Polygon) -> f64 {
    domain.bounding_box().0.x
}

impl Boundary for CompressingWall {
    crate::checkpoint::whole_struct_state!();
    fn initial_domain(&self) -> Polygon {
        self.domain_at(0.0)
            .expect("validated in new: positive finite width and height")
    }

    fn update(&mut self, ctx: &BoundaryContext<'_>) -> Option<Polygon> {
        let t = if self.count_proposals {
            ctx.iterations
        } else {
            ctx.acceptances
        } as f64;
        let target = self.target(t);
        let at_end = target >= self.max_travel && self.applied < self.max_travel;
        if target - self.applied < self.quantum && !at_end {
            return None;
        }
        let domain = self.domain_at(target)?;
        self.applied = target;
        Some(domain)
    }

    fn reposition(&self, old: &Polygon, new: &Polygon, p: Vec2) -> Vec2 {
        let (x_old, x_new) = (left(old), left(new));
        let layer = self.layer.min(0.25 * (self.width - x_new));
        let edge = x_new + layer;
        if p.x >= edge || x_new <= x_old {
            return p;
        }
        let frac = ((p.x - x_old) / (edge - x_old)).clamp(0.0, 1.0);
        Vec2::new(x_new + 0.5 * layer * (1.0 + frac), p.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;
    use tessera_core::registry::ParamValue;

    fn wall(rate: f64) -> CompressingWall {
        CompressingWall::new(100.0, 50.0, rate).unwrap()
    }

    fn ctx_update(w: &mut CompressingWall, acceptances: u64, domain: &Polygon) -> Option<Polygon> {
        w.update(&BoundaryContext::new(acceptances, 3 * acceptances, domain))
    }

    #[test]
    fn wall_follows_rate_times_time_in_quantised_steps() {
        let mut w = wall(2.0); // 0.002 µm per Iter, quantum 0.05 µm = 25 Iter
        let d0 = w.initial_domain();
        assert_eq!(d0.area(), 5000.0);
        assert!(
            ctx_update(&mut w, 24, &d0).is_none(),
            "0.048 µm is below the quantum"
        );
        let d = ctx_update(&mut w, 25, &d0).expect("0.05 µm reaches the quantum");
        assert!((left(&d) - 0.05).abs() < 1e-15);
        assert!((d.area() - 99.95 * 50.0).abs() < 1e-9);
        let d = ctx_update(&mut w, 1000, &d).unwrap();
        assert!((w.position() - 2.0).abs() < 1e-12);
        assert!((left(&d) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn wall_stops_at_max_strain_even_between_quanta() {
        let mut w = wall(2.0);
        w.max_travel = 1.01; // not a multiple of the quantum
        let mut d = w.initial_domain();
        for t in (0..2000).step_by(5) {
            if let Some(nd) = ctx_update(&mut w, t, &d) {
                d = nd;
            }
        }
        assert_eq!(w.position(), 1.01);
        assert!(
            ctx_update(&mut w, 1_000_000, &d).is_none(),
            "no update once stopped"
        );
    }

    #[test]
    fn start_delays_and_proposal_clock_counts_iterations() {
        let reg = crate::builtin_registry();
        let entry = reg.boundary("compressing_wall").unwrap();
        let given: BTreeMap<String, ParamValue> = [
            ("start".to_string(), 100.0.into()),
            ("clock".to_string(), "proposals".into()),
            ("rate".to_string(), 10.0.into()),
        ]
        .into();
        let params = Params::resolve(&entry.info, &given).unwrap();
        let mut b = (entry.factory)(&params).unwrap();
        let d0 = b.initial_domain();
        // clock proposals: t = iterations = 3 × acceptances in ctx_update's context.
        assert!(
            b.update(&BoundaryContext::new(0, 100, &d0)).is_none(),
            "not started yet"
        );
        assert!(
            b.update(&BoundaryContext::new(0, 104, &d0)).is_none(),
            "0.04 µm < quantum"
        );
        let d = b.update(&BoundaryContext::new(0, 105, &d0)).unwrap();
        assert!((left(&d) - 0.05).abs() < 1e-12);
    }

    #[test]
    fn clock_is_a_choice_by_name() {
        let reg = crate::builtin_registry();
        let entry = reg.boundary("compressing_wall").unwrap();
        let given: BTreeMap<String, f64> = [("clock".to_string(), 1.0)].into();
        let errs = Params::resolve(&entry.info, &given).unwrap_err();
        assert_eq!(
            errs,
            ["`compressing_wall.clock` is a choice: write one of `acceptances`, `proposals`; got the number 1"]
        );
        let params = Params::defaults(&entry.info).unwrap();
        assert_eq!(params.choice("clock"), "acceptances");
    }

    #[test]
    fn pushed_generators_stay_inside_ordered_and_distinct() {
        let w = wall(2.0);
        let old = w.domain_at(1.0).unwrap();
        let new = w.domain_at(1.3).unwrap();
        // Generators from the old wall to beyond the layer, including on the old wall.
        let xs: Vec<f64> = (0..=200).map(|k| 1.0 + k as f64 * 0.005).collect();
        let moved: Vec<f64> = xs
            .iter()
            .map(|&x| w.reposition(&old, &new, Vec2::new(x, 7.0)).x)
            .collect();
        for (k, (&x, &m)) in xs.iter().zip(&moved).enumerate() {
            assert!(
                m >= 1.3 + 0.125 - 1e-12,
                "x = {x} went to {m}, closer than L/2 to the wall"
            );
            if x >= 1.55 {
                assert_eq!(m, x, "beyond the layer nothing moves");
            }
            if k > 0 {
                assert!(m > moved[k - 1], "order and distinctness kept at x = {x}");
            }
        }
        // y is kept.
        assert_eq!(w.reposition(&old, &new, Vec2::new(1.0, 7.5)).y, 7.5);
        // Continuity at the layer edge.
        let just_inside = w.reposition(&old, &new, Vec2::new(1.55 - 1e-9, 0.0)).x;
        assert!((just_inside - 1.55).abs() < 1e-8);
    }

    #[test]
    fn layer_shrinks_with_the_remaining_width() {
        let w = wall(2.0);
        let old = w.domain_at(99.0).unwrap();
        let new = w.domain_at(99.6).unwrap(); // 0.4 µm left: layer = 0.1 µm
        let m = w.reposition(&old, &new, Vec2::new(99.0, 1.0)).x;
        assert!((99.65 - 1e-9..99.7).contains(&m), "{m}");
    }
}
