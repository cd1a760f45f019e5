//! Sorting of two (or more) real cell types (paper, Results "Mixing and
//! De-mixing of Cells with Different Stiffnesses", Figure 5).
//!
//! Phantom cells and their edges are ignored. Over the pairs of real cells
//! that share a polygon edge (each pair counted once, `L` of them, `U` of them
//! unlike), with `x_t` the fraction of the real cells that are of type `t`:
//!
//! ```math
//! f_\text{unlike} = U / L, \qquad
//! S = \frac{f_\text{unlike}}{1 - \sum_t x_t^2}
//!   \;\; \left(= \frac{f_\text{unlike}}{2x(1-x)} \text{ for two types}\right),
//! \qquad
//! L_\text{int} = \sum_{\text{unlike pairs}} l_{ij} .
//! ```
//!
//! `f_unlike` is the paper's segregation parameter (unlike neighbours over
//! all neighbours; the same ratio whether each pair is counted once or from
//! both sides). `S` divides it by its expectation for a random assignment of
//! the types with the same fractions, so a random mixture gives `S ≈ 1`, a
//! tissue sorted into two domains gives `S ≪ 1` and a perfectly alternating
//! (checkerboard) lattice gives `S = 1 / (2x(1−x)) = 2` at `x = ½`. `S` is NaN
//! with fewer than two real types present. `L_int` (µm) is the total
//! interface length between unlike real cells.
//!
//! Columns: `segregation` (S), `unlike_fraction`, `interface_length` (µm),
//! `type_ratio` = N(second real type) / N(first real type), real types in the
//! type table's order (scenario types are sorted by name: in the shipped
//! `demixing_*`/`mixing_*` scenarios that is `soft`, `stiff`, so the ratio is
//! stiff : soft as in Figure 5C), and `speed_type0`, `speed_type1` (µm/h, the
//! per-type mean speed over the last `interval` acceptances of type-table
//! entries 0 and 1, computed as by the `speed` observer). Summary: the final
//! `segregation`, `unlike_fraction`, `interface_length`, `type_ratio`,
//! `count.<type>`, the per-type mean speeds `speed.<type>` over the run
//! (the paper's "all time points") and `speed_late.<type>` over the later
//! half of its speed intervals (the last ⌈n/2⌉ of n; the paper's "later
//! time points", when an initially mixed tissue has de-mixed).

use crate::observer::speed::{integer_param, Speed};
use tessera_core::geometry::Neighbor;
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::registry::{ParamSpec, Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "sorting",
    description: "segregation S = unlike-neighbour fraction / its random-mixture value (1 = mixed), interface length, type ratio, speed per type",
    params: &[ParamSpec::new(
        "interval",
        100.0,
        "acceptances",
        "length of one per-type speed measurement (paper: 100)",
    )
    .range(1.0, 1e9)],
};

/// Factory.
pub fn build(p: &Params) -> Result<Box<dyn Observer>, Vec<String>> {
    let mut errors = Vec::new();
    let interval = integer_param(p, INFO.name, "interval", &mut errors);
    if errors.is_empty() {
        Ok(Box::new(Sorting::new(interval)))
    } else {
        Err(errors)
    }
}

/// Neighbour statistics of a typed tissue.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mixing {
    /// Real cells per type index.
    pub counts: Vec<usize>,
    /// Neighbouring real pairs, each counted once.
    pub pairs: usize,
    /// Of those, pairs of unlike types.
    pub unlike: usize,
    /// Total length of the unlike interfaces (µm).
    pub interface_length: f64,
}

impl Mixing {
    /// `f_unlike = U / L` (NaN without pairs).
    pub fn unlike_fraction(&self) -> f64 {
        self.unlike as f64 / self.pairs as f64
    }

    /// `1 − Σ x_t²`: the unlike fraction of a random assignment with these fractions.
    pub fn random_unlike_fraction(&self) -> f64 {
        let n: usize = self.counts.iter().sum();
        let n = n as f64;
        1.0 - self.counts.iter().map(|&c| (c as f64 / n).powi(2)).sum::<f64>()
    }

    /// `S = f_unlike / (1 − Σ x_t²)`; NaN with fewer than two types present.
    pub fn segregation(&self) -> f64 {
        let r = self.random_unlike_fraction();
        if r > 0.0 {
            self.unlike_fraction() / r
        } else {
            f64::NAN
        }
    }
}

/// Count the types and the like/unlike neighbour pairs of the real cells.
/// `type_of(id)` gives a cell's type index, or `None` for a phantom.
pub fn mixing(tess: &tessera_core::geometry::Tessellation, type_of: impl Fn(u32) -> Option<usize>) -> Mixing {
    let mut m = Mixing::default();
    for &id in tess.ids() {
        let Some(t) = type_of(id) else { continue };
        if m.counts.len() <= t {
            m.counts.resize(t + 1, 0);
        }
        m.counts[t] += 1;
        for e in tess.geometry(id).edges() {
            let Neighbor::Cell(j) = e.neighbor else { continue };
            if j <= id {
                continue;
            }
            let Some(u) = type_of(j) else { continue };
            m.pairs += 1;
            if u != t {
                m.unlike += 1;
                m.interface_length += e.length;
            }
        }
    }
    m
}

fn mixing_of(ctx: &ObserverContext<'_>) -> Mixing {
    let engine = ctx.engine();
    mixing(ctx.tessellation(), |id| {
        (!engine.is_phantom(id)).then(|| engine.cell(id).cell_type as usize)
    })
}

/// N(second real type) / N(first real type), type-table order; NaN if undefined.
fn type_ratio(ctx: &ObserverContext<'_>, m: &Mixing) -> f64 {
    let real: Vec<usize> = ctx
        .engine()
        .cell_types()
        .iter()
        .enumerate()
        .filter(|(_, t)| !t.phantom)
        .map(|(i, _)| i)
        .take(2)
        .collect();
    let count = |k: usize| real.get(k).and_then(|&t| m.counts.get(t)).copied().unwrap_or(0);
    count(1) as f64 / count(0) as f64
}

/// The observer.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Sorting {
    speed: Speed,
    /// Every completed speed interval's per-type speeds (µm/h, by type-table
    /// index; NaN for a type with no cell tracked), for `speed_late`.
    #[serde(default)]
    intervals: Vec<Vec<f64>>,
    /// False for a state restored from a checkpoint written before
    /// `intervals` was kept: its early intervals are missing, so the later
    /// half is not known and `speed_late` is left out.
    #[serde(default)]
    complete: bool,
}

impl Sorting {
    /// Per-type speeds over `interval` acceptances.
    pub fn new(interval: u64) -> Self {
        Sorting {
            speed: Speed::new(interval),
            intervals: Vec::new(),
            complete: true,
        }
    }

    /// Per type (by type-table index), the mean speed over the last ⌈n/2⌉ of
    /// the `n` completed intervals, over the intervals where it is finite.
    fn late_means(&self) -> Vec<f64> {
        let late = &self.intervals[self.intervals.len() / 2..];
        let types = late.iter().map(Vec::len).max().unwrap_or(0);
        (0..types)
            .map(|t| {
                let v: Vec<f64> = late
                    .iter()
                    .filter_map(|i| i.get(t).copied())
                    .filter(|v| v.is_finite())
                    .collect();
                v.iter().sum::<f64>() / v.len() as f64
            })
            .collect()
    }
}

impl Observer for Sorting {
    /// Reads the cell polygons.
    fn needs(&self) -> tessera_core::quantity::Quantities {
        tessera_core::quantity::Quantities::GEOMETRY
    }

    crate::checkpoint::whole_struct_state!();
    fn columns(&self) -> Vec<String> {
        [
            "segregation",
            "unlike_fraction",
            "interface_length",
            "type_ratio",
            "speed_type0",
            "speed_type1",
        ]
        .map(String::from)
        .to_vec()
    }

    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        let m = mixing_of(ctx);
        row.extend([
            m.segregation(),
            m.unlike_fraction(),
            m.interface_length,
            type_ratio(ctx, &m),
            self.speed.last_of_type(0),
            self.speed.last_of_type(1),
        ]);
        // Starts the speed intervals on the first sample; no columns of its own.
        let mut ignored = Vec::new();
        self.speed.sample(ctx, &mut ignored);
    }

    fn on_accept(&mut self, ctx: &ObserverContext<'_>) {
        let before = self.speed.mean().1;
        self.speed.on_accept(ctx);
        if self.speed.mean().1 > before {
            self.intervals.push(self.speed.last_per_type().to_vec());
        }
    }

    fn summary(&self, ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        let m = mixing_of(ctx);
        let mut out: Vec<(String, f64)> = vec![
            ("segregation".into(), m.segregation()),
            ("unlike_fraction".into(), m.unlike_fraction()),
            ("interface_length".into(), m.interface_length),
            ("type_ratio".into(), type_ratio(ctx, &m)),
        ];
        let types = ctx.engine().cell_types();
        for (t, ty) in types.iter().enumerate().filter(|(_, t)| !t.phantom) {
            out.push((
                format!("count.{}", ty.name),
                m.counts.get(t).copied().unwrap_or(0) as f64,
            ));
        }
        for (k, v) in self.speed.summary(ctx) {
            if let Some(name) = k.strip_prefix("mean.") {
                out.push((format!("speed.{name}"), v));
            }
        }
        if self.complete {
            let late = self.late_means();
            for (t, ty) in types.iter().enumerate().filter(|(_, t)| !t.phantom) {
                if let Some(&v) = late.get(t) {
                    out.push((format!("speed_late.{}", ty.name), v));
                }
            }
        }
        out.retain(|(_, v)| v.is_finite());
        out
    }
}
