//! Instantaneous cell speed (paper, "Velocity and Displacement Measurements").
//!
//! Every `interval` acceptances the observer takes the mean displacement of
//! the generators of the cells alive at both ends of the interval and not
//! born inside it, and divides by the interval's duration:
//!
//! ```math
//! v = \frac{1}{|C|} \sum_{i \in C} \frac{|\mathbf r_i(t + \Delta) - \mathbf r_i(t)|}{\Delta},
//! \qquad \Delta = \text{interval} \cdot \text{minutes\_per\_acceptance} / 60 \ \text{h}.
//! ```
//!
//! Cell ids are never reused: a cell that died or divided during the
//! interval is gone from the tessellation, and its daughters are new ids
//! without a reference position, so both are excluded automatically (a
//! birth-time check guards against reuse anyway).
//!
//! Columns: `speed` (the last completed interval, µm/h; NaN before the first)
//! and `speed_mean` (mean over the intervals completed since the previous
//! row, NaN if none). Summary: `mean`, `sd`, `intervals`, `cells` (mean
//! tracked cells per interval), `interval_hours` and per cell type
//! `mean.<type>`.
//!
//! A cell's position `r_i` is its generator (`position: generator`, the
//! default and the paper's) or its polygon's centroid (`position: centroid`;
//! the observer then declares [`Quantities::CENTROID`] and the engine
//! maintains it).

use tessera_core::cell::CellTypeId;
use tessera_core::geometry::{CellId, Vec2};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::quantity::Quantities;
use tessera_core::registry::{Choice, ParamSpec, Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "speed",
    description: "mean cell speed (µm/h) over intervals of acceptances, dying/dividing/new cells excluded",
    params: &[
        ParamSpec::new(
            "interval",
            100.0,
            "acceptances",
            "length of one speed measurement (paper: 100)",
        )
        .range(1.0, 1e9),
        POSITION_PARAM,
    ],
};

/// The `position` parameter of the displacement observers (`speed`, `msd`).
pub(crate) const POSITION_PARAM: ParamSpec =
    ParamSpec::choice("position", "generator", POSITIONS, "what a cell's position is");

/// The options of `position`.
pub const POSITIONS: &[Choice] = &[
    Choice {
        name: "generator",
        description: "its generator, the Voronoi seed the Monte Carlo moves (the paper's)",
    },
    Choice {
        name: "centroid",
        description: "the centroid of its clipped polygon (the engine then maintains centroids)",
    },
];

/// What a displacement observer takes as a cell's position.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Position {
    /// The generator (the Voronoi seed the Monte Carlo moves).
    #[default]
    Generator,
    /// The centroid of the clipped polygon ([`tessera_core::quantity::centroid`]).
    Centroid,
}

impl Position {
    /// What reading this position needs from the engine.
    pub fn needs(self) -> Quantities {
        match self {
            Position::Generator => Quantities::NONE,
            Position::Centroid => Quantities::CENTROID,
        }
    }
}

/// Read the `position` choice (`Params` lets only [`POSITIONS`] through).
pub(crate) fn position_param(p: &Params, plugin: &str, errors: &mut Vec<String>) -> Position {
    match p.choice("position") {
        "generator" => Position::Generator,
        "centroid" => Position::Centroid,
        other => {
            errors.push(format!("`{plugin}.position`: no position is called `{other}`"));
            Position::Generator
        }
    }
}

/// The message of a displacement observer whose engine does not maintain centroids.
pub(crate) const NO_CENTROIDS: &str =
    "position `centroid` needs the engine to maintain centroids; run it through the run loop or call Engine::require";

/// Read an integer-valued parameter (declared with a range ≥ 1).
pub(crate) fn integer_param(p: &Params, plugin: &str, name: &str, errors: &mut Vec<String>) -> u64 {
    let v = p.get(name);
    if v.fract() != 0.0 || !v.is_finite() || v < 1.0 {
        errors.push(format!("`{plugin}.{name}` must be a positive integer, got {v}"));
        return 1;
    }
    v as u64
}

/// Factory.
pub fn build(p: &Params) -> Result<Box<dyn Observer>, Vec<String>> {
    let mut errors = Vec::new();
    let interval = integer_param(p, INFO.name, "interval", &mut errors);
    let position = position_param(p, INFO.name, &mut errors);
    if errors.is_empty() {
        Ok(Box::new(Speed::new(interval).with_position(position)))
    } else {
        Err(errors)
    }
}

/// One live cell as the displacement observers see it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CellSample {
    /// Cell id.
    pub id: CellId,
    /// Cell type index.
    pub cell_type: CellTypeId,
    /// Birth (acceptances).
    pub birth: u64,
    /// Position (µm): the generator or the centroid, see [`Position`].
    pub pos: Vec2,
}

/// Write the live cells of `ctx` into `buf` (cleared first), ascending id,
/// at their `position`. Returns `false` (and leaves out the cells) when the
/// centroids are asked for and the engine does not maintain them.
pub fn collect_cells(ctx: &ObserverContext<'_>, position: Position, buf: &mut Vec<CellSample>) -> bool {
    buf.clear();
    let tess = ctx.tessellation();
    let mut complete = true;
    for &id in tess.ids() {
        let pos = match position {
            Position::Generator => tess.position(id),
            Position::Centroid => ctx.centroid(id),
        };
        let Some(pos) = pos else {
            complete = false;
            continue;
        };
        let r = ctx.cell(id);
        buf.push(CellSample {
            id,
            cell_type: r.cell_type,
            birth: r.birth,
            pos,
        });
    }
    complete
}

/// Reference positions of the cells alive at one acceptance count, indexed
/// by cell id. Taking a new snapshot costs O(live cells): entries are
/// invalidated by a generation stamp, not cleared.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    pos: Vec<Vec2>,
    stamp: Vec<u64>,
    generation: u64,
    at: Option<u64>,
    count: usize,
}

impl Snapshot {
    /// Record the positions of `cells` (those born at or before `now`) at acceptance `now`.
    pub fn take(&mut self, now: u64, cells: &[CellSample]) {
        self.generation += 1;
        self.at = Some(now);
        self.count = 0;
        for c in cells {
            if c.birth > now {
                continue;
            }
            let k = c.id as usize;
            if self.pos.len() <= k {
                self.pos.resize(k + 1, Vec2::ZERO);
                self.stamp.resize(k + 1, 0);
            }
            self.pos[k] = c.pos;
            self.stamp[k] = self.generation;
            self.count += 1;
        }
    }

    /// Acceptance count of the snapshot, `None` before the first.
    pub fn at(&self) -> Option<u64> {
        self.at
    }

    /// Number of cells recorded.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether no cell is recorded.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Displacement of `c` since the snapshot, if it was recorded then (same
    /// id, born no later than the snapshot).
    pub fn displacement(&self, c: &CellSample) -> Option<Vec2> {
        let at = self.at?;
        let k = c.id as usize;
        if c.birth > at || self.stamp.get(k).copied() != Some(self.generation) {
            return None;
        }
        Some(c.pos - self.pos[k])
    }
}

/// Running sum for a mean and standard deviation.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Acc {
    n: u64,
    sum: f64,
    sum2: f64,
}

impl Acc {
    fn add(&mut self, v: f64) {
        self.n += 1;
        self.sum += v;
        self.sum2 += v * v;
    }
    fn mean(&self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
    fn sd(&self) -> Option<f64> {
        let m = self.mean()?;
        Some((self.sum2 / self.n as f64 - m * m).max(0.0).sqrt())
    }
}

/// The observer.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Speed {
    interval: u64,
    position: Position,
    /// Set when the centroids were asked for and missing.
    #[serde(skip)]
    missing: bool,
    snap: Snapshot,
    buf: Vec<CellSample>,
    /// Per type: (sum of |Δr|, count) in the current interval.
    per_type_now: Vec<(f64, u64)>,
    /// Per type: speed of the last completed interval (µm/h), NaN if none tracked.
    last_per_type: Vec<f64>,
    last: f64,
    since_row: Acc,
    all: Acc,
    cells: Acc,
    per_type: Vec<Acc>,
}

impl Speed {
    /// Measure every `interval` acceptances (≥ 1).
    pub fn new(interval: u64) -> Speed {
        Speed {
            interval: interval.max(1),
            position: Position::Generator,
            missing: false,
            snap: Snapshot::default(),
            buf: Vec::new(),
            per_type_now: Vec::new(),
            last_per_type: Vec::new(),
            last: f64::NAN,
            since_row: Acc::default(),
            all: Acc::default(),
            cells: Acc::default(),
            per_type: Vec::new(),
        }
    }

    /// Take `position` as a cell's position (default: the generator).
    pub fn with_position(mut self, position: Position) -> Speed {
        self.position = position;
        self
    }

    /// Interval length (acceptances).
    pub fn interval(&self) -> u64 {
        self.interval
    }

    /// Speed of the last completed interval (µm/h), NaN before the first.
    pub fn last(&self) -> f64 {
        self.last
    }

    /// Speed of cell type `t` in the last completed interval (µm/h), NaN if
    /// no cell of that type was tracked.
    pub fn last_of_type(&self, t: usize) -> f64 {
        self.last_per_type.get(t).copied().unwrap_or(f64::NAN)
    }

    /// Every type's speed over the last completed interval (µm/h, by
    /// type-table index; NaN for a type with no cell tracked).
    pub fn last_per_type(&self) -> &[f64] {
        &self.last_per_type
    }

    /// Mean over completed intervals (µm/h) and their number.
    pub fn mean(&self) -> (Option<f64>, u64) {
        (self.all.mean(), self.all.n)
    }

    /// Start measuring at acceptance `now`.
    pub fn start(&mut self, now: u64, cells: &[CellSample]) {
        self.snap.take(now, cells);
    }

    /// Close the interval that started at the last snapshot, at acceptance
    /// `now`, and start the next one. Returns the interval's speed (µm/h), if
    /// any cell was tracked and the duration is positive.
    pub fn end_interval(
        &mut self,
        now: u64,
        minutes_per_acceptance: f64,
        cells: &[CellSample],
    ) -> Option<f64> {
        let Some(at) = self.snap.at() else {
            self.snap.take(now, cells);
            return None;
        };
        let hours = now.saturating_sub(at) as f64 * minutes_per_acceptance / 60.0;
        for slot in self.per_type_now.iter_mut() {
            *slot = (0.0, 0);
        }
        let (mut sum, mut n) = (0.0, 0u64);
        for c in cells {
            if let Some(d) = self.snap.displacement(c) {
                let r = d.norm();
                sum += r;
                n += 1;
                let t = c.cell_type as usize;
                if self.per_type_now.len() <= t {
                    self.per_type_now.resize(t + 1, (0.0, 0));
                }
                self.per_type_now[t].0 += r;
                self.per_type_now[t].1 += 1;
            }
        }
        self.snap.take(now, cells);
        self.last_per_type = self
            .per_type_now
            .iter()
            .map(|&(s, k)| s / k as f64 / hours)
            .collect();
        let v = sum / n as f64 / hours;
        if n == 0 || hours <= 0.0 || !v.is_finite() {
            self.last = f64::NAN;
            return None;
        }
        self.last = v;
        self.since_row.add(v);
        self.all.add(v);
        self.cells.add(n as f64);
        if self.per_type.len() < self.per_type_now.len() {
            self.per_type.resize(self.per_type_now.len(), Acc::default());
        }
        for (acc, &(s, k)) in self.per_type.iter_mut().zip(&self.per_type_now) {
            if k > 0 {
                acc.add(s / k as f64 / hours);
            }
        }
        Some(v)
    }
}

impl Observer for Speed {
    crate::checkpoint::whole_struct_state!();
    fn columns(&self) -> Vec<String> {
        vec!["speed".to_string(), "speed_mean".to_string()]
    }

    fn needs(&self) -> Quantities {
        self.position.needs()
    }

    fn failure(&self) -> Option<String> {
        self.missing.then(|| format!("speed: {NO_CENTROIDS}"))
    }

    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        if self.snap.at().is_none() {
            self.missing |= !collect_cells(ctx, self.position, &mut self.buf);
            self.snap.take(ctx.acceptances(), &self.buf);
        }
        row.push(self.last);
        row.push(self.since_row.mean().unwrap_or(f64::NAN));
        self.since_row = Acc::default();
    }

    fn on_accept(&mut self, ctx: &ObserverContext<'_>) {
        let now = ctx.acceptances();
        match self.snap.at() {
            Some(at) if now < at.saturating_add(self.interval) => {}
            _ => {
                let mut buf = std::mem::take(&mut self.buf);
                self.missing |= !collect_cells(ctx, self.position, &mut buf);
                self.end_interval(now, ctx.engine().config().minutes_per_acceptance, &buf);
                self.buf = buf;
            }
        }
    }

    fn summary(&self, ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        let mut out = vec![
            ("intervals".to_string(), self.all.n as f64),
            (
                "interval_hours".to_string(),
                self.interval as f64 * ctx.engine().config().minutes_per_acceptance / 60.0,
            ),
        ];
        let mut push = |k: String, v: Option<f64>| {
            if let Some(v) = v.filter(|v| v.is_finite()) {
                out.push((k, v));
            }
        };
        push("mean".into(), self.all.mean());
        push("sd".into(), self.all.sd());
        push("cells".into(), self.cells.mean());
        let types = ctx.engine().cell_types();
        for (t, acc) in self.per_type.iter().enumerate() {
            let name = types
                .get(t)
                .map(|c| c.name.clone())
                .unwrap_or_else(|| format!("type{t}"));
            push(format!("mean.{name}"), acc.mean());
        }
        out
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::boundary::box_walls::BoxWalls;
    use tessera_core::cell::{CellType, Mechanics};
    use tessera_core::engine::{Engine, EngineSetup, MonteCarloConfig, MoveScheme};
    use tessera_core::geometry::Polygon;
    use tessera_core::run::{RunConfig, RunSink, Sample};

    pub(crate) fn cell(id: CellId, birth: u64, x: f64, y: f64) -> CellSample {
        CellSample {
            id,
            cell_type: (id % 2) as CellTypeId,
            birth,
            pos: Vec2::new(x, y),
        }
    }

    /// `n` cells near the centre of a `size × size` box with no energy terms,
    /// so every proposal inside the box is accepted (ΔE = 0).
    pub(crate) fn free_engine(n: usize, size: f64, seed: u64, scheme: MoveScheme) -> Engine {
        let mut rng = tessera_core::rng_from_seed(seed);
        let (lo, hi) = (0.4 * size, 0.6 * size);
        let centre = Polygon::rectangle(lo, lo, hi, hi).unwrap();
        let points = tessera_core::placement::uniform_random(&centre, n, &mut rng).unwrap();
        let cells = tessera_core::placement::initial_cells(points, 0);
        let setup = EngineSetup {
            boundary: Box::new(BoxWalls::new(size, size).unwrap()),
            energy_terms: Vec::new(),
            cell_types: vec![CellType::new(
                "free",
                Mechanics {
                    stiffness: 0.0,
                    adhesion: 0.0,
                    pressure: 0.0,
                },
            )],
            cells,
            monte_carlo: MonteCarloConfig {
                temperature: 1.0,
                scheme,
                mean_step: 0.5,
                minutes_per_acceptance: 1.5,
                pick: Default::default(),
                tessellation: Default::default(),
                collective_count: Default::default(),
            },
            rng,
            reference_area: tessera_core::engine::ReferenceArea::TracksDomain,
        };
        Engine::new(setup).unwrap()
    }

    pub(crate) struct Rows(pub Vec<Vec<f64>>);
    impl RunSink for Rows {
        type Error = ();
        fn sample(&mut self, _s: &Sample, observed: &[f64]) -> Result<(), ()> {
            self.0.push(observed.to_vec());
            Ok(())
        }
    }

    pub(crate) fn run(engine: &mut Engine, obs: &mut [Box<dyn Observer>], iterations: u64) -> Vec<Vec<f64>> {
        let cfg = RunConfig {
            max_iterations: iterations,
            max_acceptances: None,
            convergence: None,
            sample_every: 1000,
        };
        let mut rows = Rows(Vec::new());
        tessera_core::run::run(engine, obs, &cfg, &mut rows).unwrap();
        rows.0
    }

    #[test]
    fn scripted_translation_gives_exact_speed_and_excludes_dead_and_new_cells() {
        let mut s = Speed::new(100);
        let start = [cell(0, 0, 0.0, 0.0), cell(1, 0, 10.0, 0.0), cell(2, 0, 20.0, 0.0)];
        s.start(0, &start);
        // Cells 0 and 1 move 3 µm and 4 µm; cell 2 died; cells 3 and 4 are
        // daughters born inside the interval, far away (would dominate if counted).
        let end = [
            cell(0, 0, 3.0, 0.0),
            cell(1, 0, 10.0, 4.0),
            cell(3, 40, 500.0, 500.0),
            cell(4, 40, -500.0, 0.0),
        ];
        // 100 acceptances × 1.5 min = 2.5 h; mean displacement 3.5 µm → 1.4 µm/h.
        let v = s.end_interval(100, 1.5, &end).unwrap();
        assert!((v - 1.4).abs() < 1e-12, "{v}");
        // Per type: cell 0 is type 0 (3 µm), cell 1 type 1 (4 µm).
        assert!((s.per_type[0].mean().unwrap() - 1.2).abs() < 1e-12);
        assert!((s.per_type[1].mean().unwrap() - 1.6).abs() < 1e-12);
        // Daughters are tracked from the next interval on: nobody moves → 0.
        let v = s.end_interval(200, 1.5, &end).unwrap();
        assert_eq!(v, 0.0);
        assert_eq!(s.mean(), (Some(0.7), 2));
    }

    #[test]
    fn empty_and_degenerate_intervals_give_no_value() {
        let mut s = Speed::new(10);
        assert_eq!(s.end_interval(0, 1.5, &[]), None, "first call only starts");
        assert_eq!(s.end_interval(10, 1.5, &[]), None, "no cells");
        s.start(10, &[cell(0, 0, 1.0, 1.0)]);
        assert_eq!(
            s.end_interval(10, 1.5, &[cell(0, 0, 2.0, 1.0)]),
            None,
            "zero duration"
        );
        s.start(10, &[cell(0, 0, 1.0, 1.0)]);
        assert_eq!(
            s.end_interval(20, 1.5, &[cell(0, 0, f64::NAN, 1.0)]),
            None,
            "NaN position"
        );
        assert!(s.last().is_nan());
        assert_eq!(s.mean(), (None, 0));
    }

    #[test]
    fn a_reused_id_born_after_the_snapshot_is_excluded() {
        let mut snap = Snapshot::default();
        snap.take(50, &[cell(7, 0, 0.0, 0.0)]);
        assert!(snap.displacement(&cell(7, 60, 1.0, 0.0)).is_none());
        assert_eq!(
            snap.displacement(&cell(7, 0, 1.0, 0.0)),
            Some(Vec2::new(1.0, 0.0))
        );
        snap.take(60, &[cell(8, 0, 0.0, 0.0)]);
        assert!(
            snap.displacement(&cell(7, 0, 1.0, 0.0)).is_none(),
            "old generation"
        );
    }

    #[test]
    fn one_step_intervals_measure_the_mean_step_length() {
        // Single-cell moves with ΔE = 0 are always accepted far from the walls.
        // Over one acceptance exactly one of N cells moves by r ~ Exp(0.5 µm),
        // so E[v] = 0.5 µm / N / (1.5 min / 60) = 20/N µm/h.
        let n = 100;
        let mut engine = free_engine(n, 5000.0, 3, MoveScheme::Single);
        let mut obs: Vec<Box<dyn Observer>> = vec![Box::new(Speed::new(1))];
        let rows = run(&mut engine, &mut obs, 40_000);
        let ctx = ObserverContext::new(&engine);
        let summary: std::collections::BTreeMap<String, f64> = obs[0].summary(&ctx).into_iter().collect();
        assert_eq!(summary["intervals"], engine.stats().accepted as f64);
        let expected = 0.5 / n as f64 / (1.5 / 60.0);
        // 40 000 exponential draws: relative standard error 0.5 %.
        assert!((summary["mean"] / expected - 1.0).abs() < 0.02, "{summary:?}");
        assert!((summary["mean.free"] / expected - 1.0).abs() < 0.02);
        assert_eq!(summary["cells"], n as f64);
        assert!(
            rows[0][0].is_nan() && rows[0][1].is_nan(),
            "no interval before the first row"
        );
        assert!(rows.iter().skip(1).all(|r| r[0].is_finite() && r[1].is_finite()));
    }
}
