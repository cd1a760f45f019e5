//! The [`FateRule`] extension trait: mechanosensitive death and division.
//!
//! A rule *decides*; the engine *mutates*. A rule maps a cell to death and
//! division probabilities for one fate cycle; the engine draws the random
//! numbers, marks cells, runs the transition and edits the tessellation.

use crate::cell::{CellRecord, CellType, Mechanics};
use crate::geometry::{CellGeometry, CellId, Tessellation, Vec2};
use crate::quantity::Quantities;
use crate::status::FateStatus;
use serde::{Deserialize, Serialize};

/// What a rule decides for one cell in one cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FateEvent {
    /// The cell is marked for death.
    Death,
    /// The cell is marked for division.
    Division,
}

/// Mean properties of the relaxed tissue, `X_m` in Table 1 of the paper.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceMeans {
    /// Mean area `A_m` (µm²).
    pub area: f64,
    /// Mean perimeter `P_m` (µm).
    pub perimeter: f64,
    /// Mean shape index `S_m = P/√A` (dimensionless).
    pub shape: f64,
}

/// Everything a fate rule may read about one cell.
#[non_exhaustive]
pub struct FateContext<'a> {
    /// The cell's record (id, type, parent, birth time).
    pub cell: &'a CellRecord,
    /// Its clipped Voronoi polygon.
    pub geometry: &'a CellGeometry,
    /// Its effective mechanical parameters.
    pub mechanics: &'a Mechanics,
    /// Current time in acceptances.
    pub now: u64,
    /// `X_m` of the relaxed initial state.
    pub means: &'a ReferenceMeans,
    /// `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
    /// The polygon's centroid (µm) if the engine maintains
    /// [`Quantities::CENTROID`] (declare it in [`FateRule::needs`]), else `None`.
    pub centroid: Option<Vec2>,
    /// Each energy term's contribution to the cell's energy (ε) if the engine
    /// maintains [`Quantities::TERM_ENERGIES`], else `None`.
    pub term_energies: Option<&'a [f64]>,
    /// The rest of the tissue (the neighbours' records, fate states and
    /// positions, the current means); set by the engine's fate cycle, `None`
    /// in a context made with [`FateContext::new`].
    pub tissue: Option<FateTissue<'a>>,
}

/// The tissue around a cell while the fate cycle tests it: what a rule may
/// read about the other cells (the neighbours across the edges of
/// `FateContext::geometry`) and the tissue as a whole now.
#[derive(Clone, Copy)]
pub struct FateTissue<'a> {
    tessellation: &'a Tessellation,
    records: &'a [Option<CellRecord>],
    types: &'a [CellType],
    status: &'a [FateStatus],
    protected_until: &'a [u64],
    /// The fate clock's count at this cycle (acceptances, or proposals under
    /// `fate_cycle.clock: Proposals`): the clock of `protected_until` and of
    /// the transitions' ends.
    pub clock_now: u64,
    /// Means of area, perimeter and shape index over the real (non-phantom)
    /// cells at this cycle (they follow the tissue; `FateContext::means` are fixed).
    pub current_means: ReferenceMeans,
    /// Real (non-phantom) cells at this cycle.
    pub real_cells: usize,
}

impl<'a> FateTissue<'a> {
    /// The engine's view (built once per fate cycle).
    pub(crate) fn new(
        tessellation: &'a Tessellation,
        records: &'a [Option<CellRecord>],
        types: &'a [CellType],
        status: &'a [FateStatus],
        // Until when each cell is protected, and the fate clock now.
        (protected_until, clock_now): (&'a [u64], u64),
        current_means: ReferenceMeans,
        real_cells: usize,
    ) -> Self {
        FateTissue {
            tessellation,
            records,
            types,
            status,
            protected_until,
            clock_now,
            current_means,
            real_cells,
        }
    }
    /// The record of a live cell, `None` for an id not alive.
    pub fn record(&self, id: CellId) -> Option<&'a CellRecord> {
        self.records.get(id as usize).and_then(Option::as_ref)
    }
    /// Whether a live cell is a phantom (false for an id not alive).
    pub fn is_phantom(&self, id: CellId) -> bool {
        self.record(id)
            .and_then(|r| self.types.get(r.cell_type as usize))
            .is_some_and(|t| t.phantom)
    }
    /// The fate status of a cell (`Normal` for an unknown id).
    pub fn status(&self, id: CellId) -> FateStatus {
        self.status
            .get(id as usize)
            .copied()
            .unwrap_or(FateStatus::Normal)
    }
    /// Until when (on the fate clock, [`FateTissue::clock_now`]) a newborn
    /// cell cannot be marked for death.
    pub fn protected_until(&self, id: CellId) -> u64 {
        self.protected_until.get(id as usize).copied().unwrap_or(0)
    }
    /// Whether a newborn cell cannot be marked for death at this cycle.
    pub fn is_protected(&self, id: CellId) -> bool {
        self.clock_now < self.protected_until(id)
    }
    /// Generator position of a live cell (µm).
    pub fn position(&self, id: CellId) -> Option<Vec2> {
        self.tessellation.position(id)
    }
    /// The tessellation (positions and polygons of every cell).
    pub fn tessellation(&self) -> &'a Tessellation {
        self.tessellation
    }
}

impl<'a> FateContext<'a> {
    /// Build a context (the engine does this; tests and user code may too).
    pub fn new(
        cell: &'a CellRecord,
        geometry: &'a CellGeometry,
        mechanics: &'a Mechanics,
        now: u64,
        means: &'a ReferenceMeans,
        reference_area: f64,
    ) -> Self {
        FateContext {
            cell,
            geometry,
            mechanics,
            now,
            means,
            reference_area,
            centroid: None,
            term_energies: None,
            tissue: None,
        }
    }

    /// The same context with the rest of the tissue.
    pub fn with_tissue(mut self, tissue: FateTissue<'a>) -> Self {
        self.tissue = Some(tissue);
        self
    }

    /// The same context with the optional quantities filled in.
    pub fn with_quantities(mut self, centroid: Option<Vec2>, term_energies: Option<&'a [f64]>) -> Self {
        self.centroid = centroid;
        self.term_energies = term_energies;
        self
    }
}

/// Death and division probabilities for one cycle; each must lie in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FateProbabilities {
    /// Probability of being marked for death this cycle.
    pub death: f64,
    /// Probability of being marked for division this cycle.
    pub division: f64,
}

/// A death-and-division rule.
pub trait FateRule: Send + Sync {
    /// Probabilities for one cell this cycle.
    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities;

    /// Turn probabilities into a decision given two uniform draws in `[0, 1)`.
    /// The engine itself calls [`FateRule::probabilities`], checks them
    /// ([`FateProbabilities::problem`]) and then [`FateProbabilities::draw`]s.
    fn decide(&self, ctx: &FateContext<'_>, u_death: f64, u_division: f64) -> Option<FateEvent> {
        self.probabilities(ctx).draw(u_death, u_division)
    }

    /// A failure the rule could not report through `probabilities` (e.g. a
    /// panic caught at a dynamic-library boundary; the rule then returns
    /// `NaN`). The engine asks for it when the probabilities are invalid.
    fn failure(&self) -> Option<String> {
        None
    }

    /// The per-cell quantities this rule reads ([`crate::quantity`]).
    /// Default: none. A rule reading the polygon declares
    /// [`Quantities::GEOMETRY`] (always maintained; documentation only).
    fn needs(&self) -> Quantities {
        Quantities::NONE
    }

    /// Optional: probabilities at least as large as any cell's of this
    /// cycle, from the tissue's extremes ([`CycleExtremes`]), the relaxed
    /// means and `A_0`. Default: `None`.
    ///
    /// A cell whose two uniform draws show it cannot be marked under these
    /// bounds ([`FateDraw::cannot_mark`]) is left out of the cycle without
    /// calling [`FateRule::probabilities`]: its draws are still made, and the
    /// decision is the one the exact probabilities give, so no chain changes
    /// — only the work. A rule that returns a bound promises it; the
    /// engine inflates it by a relative 10⁻¹² against rounding
    /// ([`FateProbabilities::inflated`]). Worth it when cycles are frequent
    /// and probabilities small (a fate test every acceptance at `p ≈ 10⁻⁷`).
    fn cycle_bound(
        &self,
        extremes: &CycleExtremes,
        means: &ReferenceMeans,
        reference_area: f64,
    ) -> Option<FateProbabilities> {
        let _ = (extremes, means, reference_area);
        None
    }
}

/// The smallest and largest area, perimeter and shape index over the cells
/// a fate cycle may test (every real cell; phantoms left out), for
/// [`FateRule::cycle_bound`]. A `NaN` shape index is left out of its extremes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleExtremes {
    /// Smallest and largest area `A_i` (µm²).
    pub area: (f64, f64),
    /// Smallest and largest perimeter `P_i` (µm).
    pub perimeter: (f64, f64),
    /// Smallest and largest shape index `P_i/√A_i` (dimensionless).
    pub shape: (f64, f64),
}

impl CycleExtremes {
    /// No cell yet: every minimum `+∞`, every maximum `−∞`.
    pub const EMPTY: CycleExtremes = CycleExtremes {
        area: (f64::INFINITY, f64::NEG_INFINITY),
        perimeter: (f64::INFINITY, f64::NEG_INFINITY),
        shape: (f64::INFINITY, f64::NEG_INFINITY),
    };

    /// Widened to hold one more cell.
    pub fn with(self, area: f64, perimeter: f64, shape: f64) -> CycleExtremes {
        let w = |(lo, hi): (f64, f64), x: f64| (lo.min(x), hi.max(x));
        CycleExtremes {
            area: w(self.area, area),
            perimeter: w(self.perimeter, perimeter),
            shape: w(self.shape, shape),
        }
    }
}

impl FateProbabilities {
    /// The decision for two uniform draws in `[0, 1)`: death is tested first,
    /// division only if death was not drawn ([`FateDraw::Sequential`]), so
    /// `P(death) = p_d` and `P(division) = (1 − p_d) p_v`.
    pub fn draw(&self, u_death: f64, u_division: f64) -> Option<FateEvent> {
        if u_death < self.death {
            Some(FateEvent::Death)
        } else if u_division < self.division {
            Some(FateEvent::Division)
        } else {
            None
        }
    }

    /// These probabilities raised by a relative 10⁻¹² (and by the smallest
    /// positive number), capped at 1: a bound that survives the rounding of
    /// a rule evaluated at other inputs ([`FateRule::cycle_bound`]).
    pub fn inflated(&self) -> FateProbabilities {
        let up = |v: f64| (v * (1.0 + 1e-12) + f64::MIN_POSITIVE).min(1.0);
        FateProbabilities {
            death: up(self.death),
            division: up(self.division),
        }
    }

    /// The decision from one uniform draw `u` in `[0, 1)` with disjoint
    /// events ([`FateDraw::Exclusive`]): death if `u < p_d`, division if
    /// `u ≥ 1 − p_v` and not death, so `P(death) = p_d` and
    /// `P(division) = min(p_v, 1 − p_d)` — each probability as the rule
    /// gave it whenever `p_d + p_v ≤ 1`.
    pub fn draw_exclusive(&self, u: f64) -> Option<FateEvent> {
        if u < self.death {
            Some(FateEvent::Death)
        } else if u >= 1.0 - self.division {
            Some(FateEvent::Division)
        } else {
            None
        }
    }

    /// What is wrong with these probabilities, if anything: each must be a
    /// number in `[0, 1]` (`NaN` and values outside are not clamped).
    pub fn problem(&self) -> Option<String> {
        let bad = |v: f64| !(0.0..=1.0).contains(&v);
        match (bad(self.death), bad(self.division)) {
            (false, false) => None,
            (true, false) => Some(format!("death probability {} outside [0, 1]", self.death)),
            (false, true) => Some(format!("division probability {} outside [0, 1]", self.division)),
            (true, true) => Some(format!(
                "death probability {} and division probability {} outside [0, 1]",
                self.death, self.division
            )),
        }
    }
}

/// What the fate cycle's periods count (`fate_cycle.clock`): the paper's
/// "cell death and division events are interspersed between cell
/// rearrangement iterations" does not say whether an iteration is a proposal
/// or an accepted configuration (reading R1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum FateClock {
    /// Accepted configurations, the paper's time axis (the default).
    #[default]
    Acceptances,
    /// Proposals (iterations), accepted or not.
    Proposals,
}

impl FateClock {
    /// Both clocks.
    pub const ALL: [FateClock; 2] = [FateClock::Acceptances, FateClock::Proposals];
    /// The name a scenario writes.
    pub const fn name(self) -> &'static str {
        match self {
            FateClock::Acceptances => "Acceptances",
            FateClock::Proposals => "Proposals",
        }
    }
}

/// How a cell's two probabilities become a decision (`fate_cycle.draw`).
/// The paper: "All cells are assigned characteristic death and division
/// probabilities"; for the random rule "all the cells have equal
/// probabilities for death or division".
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum FateDraw {
    /// Death tested first, division only if death was not drawn:
    /// `P(division) = (1 − p_death) p_division` ([`FateProbabilities::draw`]; the default).
    #[default]
    Sequential,
    /// Disjoint events from one draw: `P(death) = p_death`,
    /// `P(division) = p_division` ([`FateProbabilities::draw_exclusive`]).
    Exclusive,
}

impl FateDraw {
    /// Both draws.
    pub const ALL: [FateDraw; 2] = [FateDraw::Sequential, FateDraw::Exclusive];
    /// The name a scenario writes.
    pub const fn name(self) -> &'static str {
        match self {
            FateDraw::Sequential => "Sequential",
            FateDraw::Exclusive => "Exclusive",
        }
    }
    /// The decision for the two uniform draws the engine makes per cell
    /// (both are always drawn, so the random stream does not depend on the choice).
    pub fn decide(self, p: &FateProbabilities, u_death: f64, u_division: f64) -> Option<FateEvent> {
        match self {
            FateDraw::Sequential => p.draw(u_death, u_division),
            FateDraw::Exclusive => p.draw_exclusive(u_death),
        }
    }

    /// Whether these draws mark nothing for every probabilities at or below
    /// `bound` (each component): then [`FateDraw::decide`] is `None` whatever
    /// a cell's exact probabilities are. A `NaN` bound never decides.
    pub fn cannot_mark(self, bound: &FateProbabilities, u_death: f64, u_division: f64) -> bool {
        match self {
            // Not death: u_d ≥ bound ≥ p_d; not division: u_v ≥ bound ≥ p_v.
            FateDraw::Sequential => u_death >= bound.death && u_division >= bound.division,
            // Not death as above; not division: u < 1 − bound ≤ 1 − p_v.
            FateDraw::Exclusive => u_death >= bound.death && u_death < 1.0 - bound.division,
        }
    }
}

/// Parameters of the fate cycle (the engine's side of death and division).
///
/// Every `cycle` ticks of the `clock` (acceptances by default, or
/// proposals) each eligible cell is tested by the rule. A
/// marked cell goes through a transition of `transition` ticks with
/// modified mechanics — a dying cell gets pressure `dying_pressure` (ε, ≤ 0; negative in practice)
/// so that it shrinks; a dividing cell's stiffness and adhesion are
/// multiplied by `dividing_stiffness_factor` (≥ 1) and
/// `dividing_adhesion_factor` (in [0, 1]) so that it rounds up — and then dies
/// (its generator is deleted) or divides (two daughters on the longest
/// diagonal of its polygon, at fractions `daughter_position` and
/// `1 − daughter_position` of it).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FateConfig {
    /// Ticks of `clock` between fate tests (`N_cycle`), ≥ 1.
    pub cycle: u64,
    /// Ticks of `clock` from marking to death or division, ≥ 0.
    pub transition: u64,
    /// Pressure coefficient λ of a dying cell (ε), ≤ 0.
    pub dying_pressure: f64,
    /// Stiffness multiplier of a dividing cell, ≥ 1.
    pub dividing_stiffness_factor: f64,
    /// Adhesion multiplier of a dividing cell, in [0, 1].
    pub dividing_adhesion_factor: f64,
    /// Newborn cells cannot be marked for death for this many cycles.
    pub protect_cycles: u64,
    /// Daughters sit at this fraction and its complement along the mother's longest diagonal, in (0, 0.5).
    pub daughter_position: f64,
    /// The run stops when N / N_start leaves `[population_min, population_max]`.
    pub population_min: f64,
    /// See `population_min`.
    pub population_max: f64,
    /// What `cycle`, `transition` and the daughters' protection count.
    pub clock: FateClock,
    /// How the death and division probabilities become a decision.
    pub draw: FateDraw,
}

impl Default for FateConfig {
    fn default() -> Self {
        FateConfig {
            cycle: 100,
            transition: 20,
            dying_pressure: -1.0,
            dividing_stiffness_factor: 2.0,
            dividing_adhesion_factor: 0.5,
            protect_cycles: 2,
            daughter_position: 0.25,
            population_min: 0.5,
            population_max: 2.0,
            clock: FateClock::Acceptances,
            draw: FateDraw::Sequential,
        }
    }
}

impl FateConfig {
    /// Every problem with these values.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        if self.cycle == 0 {
            p.push("fate cycle must be ≥ 1 acceptance".to_string());
        }
        if !(self.dying_pressure <= 0.0 && self.dying_pressure.is_finite()) {
            p.push(format!(
                "dying_pressure must be ≤ 0 and finite, got {}",
                self.dying_pressure
            ));
        }
        if !(self.dividing_stiffness_factor >= 1.0 && self.dividing_stiffness_factor.is_finite()) {
            p.push(format!(
                "dividing_stiffness_factor must be ≥ 1 and finite, got {}",
                self.dividing_stiffness_factor
            ));
        }
        if !(0.0..=1.0).contains(&self.dividing_adhesion_factor) {
            p.push(format!(
                "dividing_adhesion_factor must be in [0, 1], got {}",
                self.dividing_adhesion_factor
            ));
        }
        if !(self.daughter_position > 0.0 && self.daughter_position < 0.5) {
            p.push(format!(
                "daughter_position must be in (0, 0.5), got {}",
                self.daughter_position
            ));
        }
        if !(self.population_min >= 0.0 && self.population_min < 1.0) {
            p.push(format!(
                "population_min must be in [0, 1), got {}",
                self.population_min
            ));
        }
        if self.population_max.is_nan() || self.population_max <= 1.0 {
            p.push(format!("population_max must be > 1, got {}", self.population_max));
        }
        p
    }
}

/// A rule with its cycle parameters and the relaxed means it compares against.
pub struct FateSetup {
    /// The rule.
    pub rule: Box<dyn FateRule>,
    /// Cycle parameters.
    pub config: FateConfig,
    /// `X_m` of the relaxed state.
    pub means: ReferenceMeans,
}

impl ReferenceMeans {
    /// All-cell means of area, perimeter and shape index `P/√A` of a tessellation.
    pub fn of(tess: &crate::geometry::Tessellation) -> ReferenceMeans {
        Self::of_cells(tess, |_| true)
    }

    /// Means over the cells for which `keep` is true (e.g. the real cells of
    /// a tissue with phantoms); all-zero if none is kept.
    pub fn of_cells(
        tess: &crate::geometry::Tessellation,
        keep: impl Fn(crate::geometry::CellId) -> bool,
    ) -> ReferenceMeans {
        Self::of_cells_with_extremes(tess, keep).0
    }

    /// [`ReferenceMeans::of_cells`] (the same sums, the same bits) and the
    /// same cells' [`CycleExtremes`], in one pass.
    pub fn of_cells_with_extremes(
        tess: &crate::geometry::Tessellation,
        keep: impl Fn(crate::geometry::CellId) -> bool,
    ) -> (ReferenceMeans, CycleExtremes) {
        let n = tess.ids().iter().filter(|&&id| keep(id)).count().max(1) as f64;
        let (mut a, mut p, mut s) = (0.0, 0.0, 0.0);
        let mut ext = CycleExtremes::EMPTY;
        for &id in tess.ids().iter().filter(|&&id| keep(id)) {
            let g = tess.geometry(id);
            let shape = g.perimeter / g.area.sqrt();
            a += g.area;
            p += g.perimeter;
            s += shape;
            ext = ext.with(g.area, g.perimeter, shape);
        }
        let means = ReferenceMeans {
            area: a / n,
            perimeter: p / n,
            shape: s / n,
        };
        (means, ext)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn exclusive_draw_at_known_points() {
        let p = FateProbabilities {
            death: 0.3,
            division: 0.2,
        };
        assert_eq!(p.draw_exclusive(0.0), Some(FateEvent::Death));
        assert_eq!(p.draw_exclusive(0.2999), Some(FateEvent::Death));
        assert_eq!(p.draw_exclusive(0.3), None);
        assert_eq!(p.draw_exclusive(0.7999), None);
        assert_eq!(p.draw_exclusive(0.8), Some(FateEvent::Division));
        assert_eq!(p.draw_exclusive(0.9999), Some(FateEvent::Division));
        let never = FateProbabilities {
            death: 0.0,
            division: 0.0,
        };
        assert_eq!(never.draw_exclusive(0.0), None);
        assert_eq!(never.draw_exclusive(0.999_999), None);
        let both = FateProbabilities {
            death: 0.7,
            division: 0.6,
        };
        // p_d + p_v > 1: division takes what death leaves, min(0.6, 0.3).
        assert_eq!(both.draw_exclusive(0.65), Some(FateEvent::Death));
        assert_eq!(both.draw_exclusive(0.75), Some(FateEvent::Division));
    }

    /// The frequencies of the two draws: sequential gives division
    /// (1 − p_d) p_v = 0.14, exclusive p_v = 0.2; death is p_d = 0.3 in both.
    /// 2 × 10⁵ draws: the sd of a frequency is at most 0.0011, the tolerance
    /// 0.005 is more than 4 sd (seeded, so it cannot flake).
    #[test]
    fn sequential_and_exclusive_frequencies() {
        let p = FateProbabilities {
            death: 0.3,
            division: 0.2,
        };
        let mut rng = crate::rng_from_seed(11);
        let n = 200_000;
        for (draw, want_div) in [(FateDraw::Sequential, 0.7 * 0.2), (FateDraw::Exclusive, 0.2)] {
            let (mut d, mut v) = (0usize, 0usize);
            for _ in 0..n {
                let (a, b): (f64, f64) = (rng.random(), rng.random());
                match draw.decide(&p, a, b) {
                    Some(FateEvent::Death) => d += 1,
                    Some(FateEvent::Division) => v += 1,
                    None => {}
                }
            }
            let (fd, fv) = (d as f64 / n as f64, v as f64 / n as f64);
            assert!((fd - 0.3).abs() < 0.005, "{draw:?}: death {fd}");
            assert!((fv - want_div).abs() < 0.005, "{draw:?}: division {fv}");
        }
        assert_eq!(FateConfig::default().draw, FateDraw::Sequential);
        assert_eq!(FateConfig::default().clock, FateClock::Acceptances);
    }
}
