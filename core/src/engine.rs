//! The Metropolis Monte Carlo engine.
//!
//! One *iteration* is one proposal: pick cells, displace each by an
//! exponentially distributed distance in a uniformly random direction,
//! re-tessellate locally and accept the whole configuration with the
//! Metropolis probability
//!
//! ```math
//! P_\text{acc} = \min\left(1, e^{-\Delta E / k_B T}\right),
//! ```
//!
//! where `ΔE` is summed over the cells whose polygons changed only
//! ([`Tessellation::affected`]). Time is counted in accepted configurations
//! ("acceptances"); one acceptance is `minutes_per_acceptance` minutes.
//!
//! **Architecture invariant:** the engine is the only code that mutates the
//! tessellation; plugins only compute.

use crate::boundary::{Boundary, BoundaryContext};
use crate::cell::{CellRecord, CellType, Mechanics};
use crate::energy::{EnergyContext, EnergyTerm};
use crate::geometry::{CellId, MoveError, Polygon, Proposal, Tessellation, TessellationKind, Vec2};
use crate::quantity::{self, Quantities, QuantityCounts};
use crate::SimRng;
use rand::RngExt;

mod fate_cycle;
mod reference_area;
mod scheme;
pub use crate::status::{FateCounts, FateKind, FateStatus, Stats};
pub use reference_area::ReferenceArea;
pub use scheme::{CollectiveCount, MoveScheme, PickOrder};

/// Monte Carlo parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonteCarloConfig {
    /// Effective temperature `k_B T` (ε), > 0.
    pub temperature: f64,
    /// Move scheme.
    pub scheme: MoveScheme,
    /// Mean of the exponential step-length distribution (µm), > 0.
    pub mean_step: f64,
    /// Physical time of one accepted configuration (minutes).
    pub minutes_per_acceptance: f64,
    /// How cells are picked (the paper's uniform pick by default).
    pub pick: PickOrder,
    /// Which triangulation keeps the tessellation up to date.
    pub tessellation: TessellationKind,
    /// How many cells a collective proposal moves (`rounded` by default).
    pub collective_count: CollectiveCount,
}

/// What happened to one proposal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The configuration was accepted.
    Accepted,
    /// Rejected by the Metropolis test.
    RejectedMetropolis,
    /// A moved generator would have left the domain.
    RejectedOutside,
    /// A moved generator would have landed on another one.
    RejectedCoincident,
    /// The energy change was not finite.
    RejectedDegenerate,
}

/// Everything needed to build an [`Engine`].
pub struct EngineSetup {
    /// The domain and its walls.
    pub boundary: Box<dyn Boundary>,
    /// Energy terms, summed per cell.
    pub energy_terms: Vec<Box<dyn EnergyTerm>>,
    /// Cell type table; `CellRecord::cell_type` indexes it.
    pub cell_types: Vec<CellType>,
    /// Initial cells and their generator positions (µm).
    pub cells: Vec<(CellRecord, Vec2)>,
    /// Monte Carlo parameters.
    pub monte_carlo: MonteCarloConfig,
    /// The run's random-number generator, already seeded.
    pub rng: SimRng,
    /// How `A_0` is computed: from the domain now, or fixed at the start.
    pub reference_area: ReferenceArea,
}

/// Errors building or driving an engine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    /// The initial configuration has no cells.
    #[error("the tissue has no cells")]
    NoCells,
    /// A cell refers to a type that is not in the table.
    #[error("cell {id} has type index {index}, but only {count} cell types are defined")]
    UnknownType {
        /// Cell id.
        id: CellId,
        /// Type index.
        index: usize,
        /// Number of types.
        count: usize,
    },
    /// The initial positions cannot be tessellated.
    #[error("initial configuration: {0}")]
    Geometry(#[from] MoveError),
    /// Invalid Monte Carlo parameters.
    #[error("invalid Monte Carlo parameters: {}", .0.join("; "))]
    Config(Vec<String>),
    /// The initial energy is not finite.
    #[error("the initial energy is not finite (cell {id}: {energy})")]
    NonFiniteEnergy {
        /// First offending cell.
        id: CellId,
        /// Its energy.
        energy: f64,
    },
    /// An energy term reported a failure while the initial energy was computed.
    #[error("{0}")]
    PluginFailed(String),
}

impl MonteCarloConfig {
    /// Every problem with these values.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        if !(self.temperature > 0.0 && self.temperature.is_finite()) {
            p.push(format!(
                "temperature must be > 0 and finite, got {}",
                self.temperature
            ));
        }
        if !(self.mean_step > 0.0 && self.mean_step.is_finite()) {
            p.push(format!(
                "mean_step must be > 0 µm and finite, got {}",
                self.mean_step
            ));
        }
        if !(self.minutes_per_acceptance > 0.0 && self.minutes_per_acceptance.is_finite()) {
            p.push(format!(
                "minutes_per_acceptance must be > 0 and finite, got {}",
                self.minutes_per_acceptance
            ));
        }
        if let MoveScheme::Collective { fraction } = self.scheme {
            if !(fraction > 0.0 && fraction <= 1.0) {
                p.push(format!("move fraction must be in (0, 1], got {fraction}"));
            }
        }
        p
    }
}

/// The simulation state and the Monte Carlo driver.
pub struct Engine {
    tess: Tessellation,
    boundary: Box<dyn Boundary>,
    terms: Vec<Box<dyn EnergyTerm>>,
    types: Vec<CellType>,
    /// Indexed by cell id; `None` for ids not alive.
    records: Vec<Option<CellRecord>>,
    /// Effective mechanics, indexed by cell id.
    mechanics: Vec<Mechanics>,
    /// Cached per-cell energy (ε), indexed by cell id.
    energies: Vec<f64>,
    total: f64,
    reference_area: f64,
    reference_area_rule: ReferenceArea,
    /// Live phantom cells (constant: phantoms never die or divide).
    phantoms: usize,
    cfg: MonteCarloConfig,
    rng: SimRng,
    stats: Stats,
    full_rebuild: bool,
    fate: Option<fate_cycle::FateState>,
    /// First failure found by the engine itself (invalid fate probabilities).
    failure: Option<String>,
    /// What the plugins declared (always including `GEOMETRY`); see [`crate::quantity`].
    maintained: Quantities,
    /// Polygon centroids (µm), indexed by cell id; empty unless `CENTROID` is maintained.
    centroids: Vec<Vec2>,
    /// Per-term cell energies (ε), `terms.len()` per cell id; empty unless `TERM_ENERGIES` is maintained.
    term_e: Vec<f64>,
    qcounts: QuantityCounts,
    /// Index into `ids()` of the next cell of a sweep.
    sweep: usize,
    // Scratch buffers, reused on every proposal.
    stamp: Vec<u64>,
    picked: Vec<usize>,
    moves: Vec<(CellId, Vec2)>,
    saved: Vec<(CellId, f64)>,
    saved_centroids: Vec<Vec2>,
    saved_terms: Vec<f64>,
}

impl Engine {
    /// Build the engine: tessellate the initial positions (with the backend
    /// `setup.monte_carlo.tessellation`) and compute every cell energy.
    pub fn new(setup: EngineSetup) -> Result<Engine, EngineError> {
        let kind = setup.monte_carlo.tessellation;
        let problems = setup.monte_carlo.problems();
        if !problems.is_empty() {
            return Err(EngineError::Config(problems));
        }
        if setup.cells.is_empty() {
            return Err(EngineError::NoCells);
        }
        let max_id = setup.cells.iter().map(|(r, _)| r.id).max().unwrap_or(0) as usize;
        let mut records = vec![None; max_id + 1];
        let zero = Mechanics {
            stiffness: 0.0,
            adhesion: 0.0,
            pressure: 0.0,
        };
        let mut mechanics = vec![zero; max_id + 1];
        for (r, _) in &setup.cells {
            let t = setup
                .cell_types
                .get(r.cell_type as usize)
                .ok_or(EngineError::UnknownType {
                    id: r.id,
                    index: r.cell_type as usize,
                    count: setup.cell_types.len(),
                })?;
            records[r.id as usize] = Some(*r);
            mechanics[r.id as usize] = t.mechanics;
        }
        let domain = setup.boundary.initial_domain();
        let phantoms = setup
            .cells
            .iter()
            .filter(|(r, _)| setup.cell_types[r.cell_type as usize].phantom)
            .count();
        let gens: Vec<(CellId, Vec2)> = setup.cells.iter().map(|(r, p)| (r.id, *p)).collect();
        // The cell list has served (40 B a cell, 40 MB of the peak at 10⁶
        // cells if it lived through the tessellation's construction).
        drop(setup.cells);
        let tess = Tessellation::with_kind(kind, domain, &gens)?;
        drop(gens);
        let mut engine = Engine {
            phantoms,
            reference_area: tess.domain().area() / tess.len() as f64,
            reference_area_rule: setup.reference_area,
            tess,
            boundary: setup.boundary,
            terms: setup.energy_terms,
            types: setup.cell_types,
            records,
            mechanics,
            energies: vec![0.0; max_id + 1],
            total: 0.0,
            cfg: setup.monte_carlo,
            rng: setup.rng,
            stats: Stats::default(),
            full_rebuild: false,
            fate: None,
            failure: None,
            maintained: Quantities::GEOMETRY,
            centroids: Vec::new(),
            term_e: Vec::new(),
            qcounts: QuantityCounts::default(),
            sweep: 0,
            stamp: Vec::new(),
            picked: Vec::new(),
            moves: Vec::new(),
            saved: Vec::new(),
            saved_centroids: Vec::new(),
            saved_terms: Vec::new(),
        };
        let declared = engine
            .terms
            .iter()
            .fold(engine.boundary.needs(), |q, t| q | t.needs());
        engine.maintained |= declared;
        engine.size_quantities();
        engine.refresh_all_energies();
        if let Some(msg) = engine.failure() {
            return Err(EngineError::PluginFailed(msg));
        }
        if let Some(&id) = engine
            .tess
            .ids()
            .iter()
            .find(|&&id| !engine.energies[id as usize].is_finite())
        {
            return Err(EngineError::NonFiniteEnergy {
                id,
                energy: engine.energies[id as usize],
            });
        }
        Ok(engine)
    }

    /// The engine's whole mutable state, for a checkpoint (see [`crate::checkpoint`]).
    /// Call between steps. Fails if the boundary cannot save its state.
    pub fn snapshot(&self) -> Result<crate::checkpoint::EngineSnapshot, crate::checkpoint::CheckpointError> {
        let boundary = self
            .boundary
            .save_state()
            .map_err(crate::checkpoint::CheckpointError::Plugin)?;
        Ok(crate::checkpoint::EngineSnapshot {
            tess: self.tess.clone(),
            type_names: self.types.iter().map(|t| t.name.clone()).collect(),
            records: self.records.clone(),
            mechanics: self.mechanics.clone(),
            energies: self.energies.clone(),
            total: self.total,
            reference_area: self.reference_area,
            phantoms: self.phantoms,
            rng: self.rng.clone(),
            stats: self.stats,
            full_rebuild: self.full_rebuild,
            sweep: self.sweep,
            fate: self.fate_snapshot(),
            failure: self.failure.clone(),
            boundary,
        })
    }

    /// Continue from a snapshot. The engine must have been built (and its
    /// fate rule attached) from the same scenario; its plugins are kept, its
    /// state is replaced. On a mismatch error the engine is unchanged; after
    /// a plugin error (a boundary refusing its state) discard it.
    pub fn restore(
        &mut self,
        snap: crate::checkpoint::EngineSnapshot,
    ) -> Result<(), crate::checkpoint::CheckpointError> {
        use crate::checkpoint::CheckpointError::Mismatch;
        let names: Vec<&str> = self.types.iter().map(|t| t.name.as_str()).collect();
        if snap.type_names != names {
            return Err(Mismatch(format!(
                "cell types {:?} in the checkpoint, {:?} in the scenario",
                snap.type_names, names
            )));
        }
        if let Some(bad) = snap
            .records
            .iter()
            .flatten()
            .find(|r| r.cell_type as usize >= self.types.len())
        {
            return Err(Mismatch(format!("cell {} has an unknown type", bad.id)));
        }
        if snap.tess.kind() != self.tess.kind() {
            return Err(Mismatch(format!(
                "the checkpoint's tessellation is {}, the scenario's {}",
                snap.tess.kind().name(),
                self.tess.kind().name()
            )));
        }
        if let Some(b) = &snap.boundary {
            self.boundary
                .restore_state(b)
                .map_err(crate::checkpoint::CheckpointError::Plugin)?;
        }
        self.restore_fate(snap.fate)?;
        self.tess = snap.tess;
        self.records = snap.records;
        self.mechanics = snap.mechanics;
        self.energies = snap.energies;
        self.total = snap.total;
        self.reference_area = snap.reference_area;
        self.phantoms = snap.phantoms;
        self.rng = snap.rng;
        self.stats = snap.stats;
        self.full_rebuild = snap.full_rebuild;
        self.sweep = snap.sweep;
        self.failure = snap.failure;
        // The optional quantities are not saved: recompute them from the
        // restored geometry (bit for bit what the saved run held).
        self.size_quantities();
        self.recompute_quantities(self.maintained);
        Ok(())
    }

    /// Maintain `q` from now on, in addition to what the plugins the engine
    /// was built with declared (the run loop calls it with its observers'
    /// needs before the first step). Quantities newly required are computed
    /// for every live cell at once; asking again is free.
    pub fn require(&mut self, q: Quantities) {
        let new = q.difference(self.maintained);
        if new.is_empty() {
            return;
        }
        self.maintained |= new;
        self.size_quantities();
        self.recompute_quantities(new);
        tracing::debug!(
            maintained = %self.maintained,
            optional = %self.maintained.intersection(Quantities::OPTIONAL),
            "per-cell quantities"
        );
    }

    /// The per-cell quantities this engine maintains ([`crate::quantity`]).
    pub fn maintained(&self) -> Quantities {
        self.maintained
    }

    /// How often optional quantities were recomputed so far (in this process).
    pub fn quantity_counts(&self) -> QuantityCounts {
        self.qcounts
    }

    /// Centroid of a live cell's polygon (µm); `None` if [`Quantities::CENTROID`]
    /// is not maintained or `id` is not alive.
    pub fn centroid(&self, id: CellId) -> Option<Vec2> {
        if !self.maintained.contains(Quantities::CENTROID) || !self.is_alive(id) {
            return None;
        }
        self.centroids.get(id as usize).copied()
    }

    /// Each energy term's contribution to a live cell's energy (ε), in the
    /// order of the energy terms; `None` if [`Quantities::TERM_ENERGIES`] is
    /// not maintained or `id` is not alive. The cell's energy is their sum.
    pub fn term_energies(&self, id: CellId) -> Option<&[f64]> {
        if !self.maintained.contains(Quantities::TERM_ENERGIES) || !self.is_alive(id) {
            return None;
        }
        let n = self.terms.len();
        let start = id as usize * n;
        self.term_e.get(start..start + n)
    }

    /// Number of energy terms.
    pub fn term_count(&self) -> usize {
        self.terms.len()
    }

    fn is_alive(&self, id: CellId) -> bool {
        self.records.get(id as usize).is_some_and(|r| r.is_some())
    }

    fn keeps_centroids(&self) -> bool {
        self.maintained.contains(Quantities::CENTROID)
    }

    fn keeps_term_energies(&self) -> bool {
        self.maintained.contains(Quantities::TERM_ENERGIES)
    }

    /// Size the optional per-id tables to the id range (empty when not maintained).
    fn size_quantities(&mut self) {
        let slots = self.records.len();
        if self.keeps_centroids() {
            self.centroids.resize(slots, Vec2::default());
        }
        if self.keeps_term_energies() {
            self.term_e.resize(slots * self.terms.len(), 0.0);
        }
    }

    /// Recompute the optional quantities in `q` for every live cell (the
    /// cached cell energies, already up to date, are not touched).
    fn recompute_quantities(&mut self, q: Quantities) {
        for i in 0..self.tess.ids().len() {
            let id = self.tess.ids()[i];
            if q.contains(Quantities::CENTROID) {
                self.update_centroid(id);
            }
            if q.contains(Quantities::TERM_ENERGIES) {
                self.update_term_energies(id);
            }
        }
    }

    fn update_centroid(&mut self, id: CellId) {
        self.centroids[id as usize] = quantity::centroid(self.tess.geometry(id));
        self.qcounts.centroids += 1;
    }

    /// Compute every term's energy of `id` into its slots; returns their sum,
    /// bit for bit [`Engine::cell_energy_now`] (the same values added in the same order).
    fn update_term_energies(&mut self, id: CellId) -> f64 {
        let ctx = EnergyContext::new(id, self.tess.geometry(id), &self.mechanics, self.reference_area);
        let n = self.terms.len();
        let slot = &mut self.term_e[id as usize * n..(id as usize + 1) * n];
        for (v, t) in slot.iter_mut().zip(&self.terms) {
            *v = t.cell_energy(&ctx);
        }
        self.qcounts.term_energies += 1;
        slot.iter().copied().sum()
    }

    /// The energy of `id` now (ε), updating the optional quantities that
    /// depend on it: the centroid if `geometry_changed`, the term energies always.
    fn update_cell(&mut self, id: CellId, geometry_changed: bool) -> f64 {
        if geometry_changed && self.keeps_centroids() {
            self.update_centroid(id);
        }
        if self.keeps_term_energies() {
            self.update_term_energies(id)
        } else {
            self.cell_energy_now(id)
        }
    }

    /// The first failure of a plugin, if any: invalid probabilities of the
    /// fate rule (found by the engine) or a failure an energy term reports.
    /// Once set, no more fate cycles run; the run loop stops.
    pub fn failure(&self) -> Option<String> {
        self.failure.clone()
    }

    /// A failed energy term returns `NaN`, so the terms are asked for a
    /// failure only where a non-finite energy shows up, not on every proposal.
    fn check_terms(&mut self) {
        if self.failure.is_none() {
            self.failure = self.terms.iter().find_map(|t| t.failure());
        }
    }

    fn cell_energy_now(&self, id: CellId) -> f64 {
        let ctx = EnergyContext::new(id, self.tess.geometry(id), &self.mechanics, self.reference_area);
        self.terms.iter().map(|t| t.cell_energy(&ctx)).sum()
    }

    /// Every live cell's id and generator position (µm), ascending ids.
    fn generators(&self) -> Vec<(CellId, Vec2)> {
        let t = &self.tess;
        t.ids()
            .iter()
            .map(|&id| (id, t.position(id).unwrap_or_default()))
            .collect()
    }

    /// [`Engine::new`] with the given tessellation backend (whatever
    /// `setup.monte_carlo.tessellation` says).
    pub fn with_tessellation(mut setup: EngineSetup, kind: TessellationKind) -> Result<Engine, EngineError> {
        setup.monte_carlo.tessellation = kind;
        Engine::new(setup)
    }

    /// Pick cells in this order from now on (see [`PickOrder`]; the default
    /// is the paper's uniform pick).
    pub fn set_pick_order(&mut self, order: PickOrder) {
        self.cfg.pick = order;
    }

    /// The order in which cells are picked.
    pub fn pick_order(&self) -> PickOrder {
        self.cfg.pick
    }

    /// Keep the tessellation with the given backend from now on: the
    /// current generators are tessellated afresh and every energy is
    /// recomputed. Call before the first step (the chain's bits depend on
    /// the backend). Asking for the current backend changes nothing.
    pub fn set_tessellation(&mut self, kind: TessellationKind) -> Result<(), EngineError> {
        if self.tess.kind() == kind {
            return Ok(());
        }
        let gens = self.generators();
        self.tess = Tessellation::with_kind(kind, self.tess.domain().clone(), &gens)?;
        self.cfg.tessellation = kind;
        self.refresh_all_energies();
        self.recompute_quantities(self.maintained);
        Ok(())
    }

    /// Re-triangulate and recompute every cell on every proposal (`true`)
    /// instead of updating only the affected cells: the same Markov chain at
    /// O(N) cost per proposal, the baseline of `tessera bench` and of the
    /// speed-against-accuracy charts.
    pub fn set_full_rebuild(&mut self, on: bool) {
        self.full_rebuild = on;
    }

    /// Recompute every cached cell energy and the running total (e.g. after a domain change).
    pub fn refresh_all_energies(&mut self) {
        self.reference_area = self.next_reference_area();
        let mut total = 0.0;
        for i in 0..self.tess.ids().len() {
            let id = self.tess.ids()[i];
            let e = self.update_cell(id, true);
            self.energies[id as usize] = e;
            total += e;
        }
        self.total = total;
        if !total.is_finite() {
            self.check_terms();
        }
    }

    /// Sum of the per-cell energies recomputed from the cached geometry (ε).
    pub fn recompute_total_energy(&self) -> f64 {
        self.tess.ids().iter().map(|&id| self.cell_energy_now(id)).sum()
    }

    /// Total energy recomputed from a fresh tessellation of the current positions (ε).
    /// Slow; for tests and drift checks.
    pub fn recompute_total_energy_from_scratch(&self) -> Result<f64, MoveError> {
        let gens = self.generators();
        let fresh = Tessellation::new(self.tess.domain().clone(), &gens)?;
        let a0 = self
            .reference_area_rule
            .value(self.reference_area, fresh.domain().area(), fresh.len());
        Ok(fresh
            .ids()
            .iter()
            .map(|&id| {
                let ctx = EnergyContext::new(id, fresh.geometry(id), &self.mechanics, a0);
                self.terms.iter().map(|t| t.cell_energy(&ctx)).sum::<f64>()
            })
            .sum())
    }

    /// Running total energy (ε), updated incrementally by accepted moves.
    pub fn total_energy(&self) -> f64 {
        self.total
    }
    /// Cached energy of one live cell (ε).
    pub fn cell_energy(&self, id: CellId) -> f64 {
        self.energies[id as usize]
    }
    /// The tessellation.
    pub fn tessellation(&self) -> &Tessellation {
        &self.tess
    }
    /// Record of a live cell. Panics if `id` is not alive.
    pub fn cell(&self, id: CellId) -> &CellRecord {
        self.records[id as usize].as_ref().expect("cell is alive")
    }
    /// Effective mechanics of a cell.
    pub fn mechanics(&self, id: CellId) -> &Mechanics {
        &self.mechanics[id as usize]
    }
    /// The cell type table.
    pub fn cell_types(&self) -> &[CellType] {
        &self.types
    }
    /// Whether a live cell is of a phantom type.
    pub fn is_phantom(&self, id: CellId) -> bool {
        self.records[id as usize].is_some_and(|r| self.types[r.cell_type as usize].phantom)
    }
    /// Live real (non-phantom) cells: `N` minus the phantoms.
    pub fn real_population(&self) -> usize {
        self.tess.len() - self.phantoms
    }
    /// `A_0` (µm²): domain area / N, `N` counting every live cell, phantoms
    /// included, now or at the start ([`ReferenceArea`]).
    pub fn reference_area(&self) -> f64 {
        self.reference_area
    }
    /// Counters.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }
    /// Monte Carlo parameters.
    pub fn config(&self) -> &MonteCarloConfig {
        &self.cfg
    }
    /// Physical time (hours) of the accepted configurations so far.
    pub fn hours(&self) -> f64 {
        self.stats.accepted as f64 * self.cfg.minutes_per_acceptance / 60.0
    }
    /// The RNG (for plugins the engine drives, e.g. fate cycles).
    pub fn rng_mut(&mut self) -> &mut SimRng {
        &mut self.rng
    }
    /// The current domain.
    pub fn domain(&self) -> &Polygon {
        self.tess.domain()
    }

    /// The number of cells the next proposal moves ([`CollectiveCount`]);
    /// `stochastic` draws from the run's stream, `rounded` and `Single` do not.
    fn moves_per_proposal(&mut self) -> usize {
        let n = self.tess.len();
        match (self.cfg.scheme, self.cfg.collective_count) {
            (MoveScheme::Single, _) => 1,
            (MoveScheme::Collective { fraction }, CollectiveCount::Rounded) => {
                ((fraction * n as f64).round() as usize).clamp(1, n)
            }
            (MoveScheme::Collective { fraction }, CollectiveCount::Stochastic) => {
                let x = fraction * n as f64;
                let whole = x.floor();
                let extra = usize::from(self.rng.random::<f64>() < x - whole);
                (whole as usize + extra).clamp(1, n)
            }
        }
    }

    /// Pick `m` distinct indices into `ids()` (Floyd's algorithm with a stamp array).
    fn pick(&mut self, m: usize) {
        let n = self.tess.len();
        self.picked.clear();
        if self.cfg.pick == PickOrder::Sweep {
            for _ in 0..m {
                if self.sweep >= n {
                    self.sweep = 0;
                }
                self.picked.push(self.sweep);
                self.sweep += 1;
            }
            return;
        }
        if m == 1 {
            // Floyd's loop for m = 1: one draw, nothing to dedupe (the same
            // draw as below, without touching the stamp array).
            self.picked.push(self.rng.random_range(0..=n - 1));
            return;
        }
        if self.stamp.len() < n {
            self.stamp.resize(n, 0);
        }
        let tag = self.stats.proposals;
        for j in (n - m)..n {
            let t = self.rng.random_range(0..=j);
            let chosen = if self.stamp[t] == tag { j } else { t };
            self.stamp[chosen] = tag;
            self.picked.push(chosen);
        }
    }

    /// Make one proposal and accept or reject it.
    pub fn step(&mut self) -> Outcome {
        self.stats.proposals += 1;
        let outcome = self.propose();
        match outcome {
            Outcome::Accepted => self.stats.accepted += 1,
            Outcome::RejectedMetropolis => self.stats.rejected_metropolis += 1,
            Outcome::RejectedOutside => self.stats.rejected_outside += 1,
            Outcome::RejectedCoincident => self.stats.rejected_coincident += 1,
            Outcome::RejectedDegenerate => self.stats.rejected_degenerate += 1,
        }
        if self.fate.is_some() {
            self.after_step_fate(outcome == Outcome::Accepted);
        }
        let ctx = BoundaryContext::new(self.stats.accepted, self.stats.proposals, self.tess.domain());
        if let Some(domain) = self.boundary.update(&ctx) {
            self.apply_domain(domain);
        }
        outcome
    }

    /// Install a new domain from the boundary: reposition the generators the
    /// boundary asks to move, then set the domain, as one committed change.
    /// On failure everything is reverted and the old domain kept.
    fn apply_domain(&mut self, domain: Polygon) {
        self.moves.clear();
        for &id in self.tess.ids() {
            let p = self.tess.position(id).unwrap_or_default();
            let q = self.boundary.reposition(self.tess.domain(), &domain, p);
            if q != p {
                self.moves.push((id, q));
            }
        }
        let result = if self.moves.is_empty() {
            Ok(())
        } else {
            self.tess.move_cells(&self.moves)
        };
        match result.and_then(|()| self.tess.set_domain(domain)) {
            Ok(()) => {
                self.tess.commit();
                self.stats.repositioned += self.moves.len() as u64;
                self.refresh_all_energies();
            }
            Err(e) => {
                self.tess.revert();
                self.stats.domain_updates_refused += 1;
                tracing::warn!("boundary update refused: {e}");
            }
        }
    }

    fn propose(&mut self) -> Outcome {
        let m = self.moves_per_proposal();
        self.pick(m);
        self.moves.clear();
        let mean = self.cfg.mean_step;
        for k in 0..m {
            let id = self.tess.ids()[self.picked[k]];
            let u: f64 = self.rng.random();
            let theta: f64 = self.rng.random::<f64>() * std::f64::consts::TAU;
            let r = -mean * (1.0 - u).ln();
            let old = self.tess.position(id).unwrap_or_default();
            let new = Vec2::new(old.x + r * theta.cos(), old.y + r * theta.sin());
            if !self.boundary.admits(self.tess.domain(), new) {
                return Outcome::RejectedOutside;
            }
            self.moves.push((id, new));
        }
        let made = if m == 1 && !self.full_rebuild {
            let (id, new) = self.moves[0];
            self.tess.propose_move(id, new)
        } else {
            self.tess.move_cells(&self.moves).map(|()| Proposal::Moved)
        };
        match made {
            Ok(Proposal::Previewed) => return self.decide_preview(),
            Ok(Proposal::Moved) => {}
            Err(MoveError::Coincident { .. }) => return Outcome::RejectedCoincident,
            Err(_) => return Outcome::RejectedOutside,
        }
        if self.full_rebuild {
            self.tess.rebuild();
        }
        self.saved.clear();
        self.saved_centroids.clear();
        self.saved_terms.clear();
        let (keep_c, keep_t, nt) = (
            self.keeps_centroids(),
            self.keeps_term_energies(),
            self.terms.len(),
        );
        // Load the affected cells' cached energies and mechanics in one loop
        // first, so that at large N their cache misses overlap instead of
        // coming one per cell between the energy evaluations below.
        let mut touch = 0.0;
        for &id in self.tess.affected() {
            touch += self.energies[id as usize] + self.mechanics[id as usize].adhesion;
        }
        std::hint::black_box(touch);
        let mut delta = 0.0;
        for k in 0..self.tess.affected().len() {
            let id = self.tess.affected()[k];
            let old_e = self.energies[id as usize];
            self.saved.push((id, old_e));
            if keep_c {
                self.saved_centroids.push(self.centroids[id as usize]);
            }
            if keep_t {
                let s = id as usize * nt;
                self.saved_terms.extend_from_slice(&self.term_e[s..s + nt]);
            }
            let new_e = self.update_cell(id, true);
            self.energies[id as usize] = new_e;
            delta += new_e - old_e;
        }
        let accept = self.metropolis(delta);
        if accept == Some(true) {
            self.tess.commit();
            self.total += delta;
            Outcome::Accepted
        } else {
            self.tess.revert();
            for (j, &(id, e)) in self.saved.iter().enumerate() {
                self.energies[id as usize] = e;
                if keep_c {
                    self.centroids[id as usize] = self.saved_centroids[j];
                }
                if keep_t {
                    let s = id as usize * nt;
                    self.term_e[s..s + nt].copy_from_slice(&self.saved_terms[j * nt..(j + 1) * nt]);
                }
            }
            if accept.is_none() {
                self.check_terms();
                Outcome::RejectedDegenerate
            } else {
                Outcome::RejectedMetropolis
            }
        }
    }

    /// The Metropolis decision for an energy change `delta` (ε): `None` if
    /// it is not finite, accepted at once if it does not rise, else with
    /// probability `exp(−ΔE/T)` (one uniform draw).
    fn metropolis(&mut self, delta: f64) -> Option<bool> {
        if !delta.is_finite() {
            None
        } else if delta <= 0.0 {
            Some(true)
        } else {
            let u: f64 = self.rng.random();
            Some(u < (-delta / self.cfg.temperature).exp())
        }
    }

    /// Decides a previewed single-cell move ([`Tessellation::propose_move`])
    /// before anything is written: the changed cells' energies from the
    /// preview's polygons, ascending by id (the order, values and draws of
    /// the transactional path, so the chain is bit for bit the same), and
    /// only an accepted move is written. A rejected one leaves nothing to undo.
    fn decide_preview(&mut self) -> Outcome {
        self.saved.clear();
        let mut delta = 0.0;
        for (id, g) in self.tess.preview() {
            let ctx = EnergyContext::new(id, g, &self.mechanics, self.reference_area);
            let new_e: f64 = self.terms.iter().map(|t| t.cell_energy(&ctx)).sum();
            delta += new_e - self.energies[id as usize];
            self.saved.push((id, new_e));
        }
        match self.metropolis(delta) {
            Some(true) => {
                self.tess.apply_preview();
                let (keep_c, keep_t) = (self.keeps_centroids(), self.keeps_term_energies());
                for k in 0..self.saved.len() {
                    let (id, e) = self.saved[k];
                    self.energies[id as usize] = e;
                    if keep_c {
                        self.update_centroid(id);
                    }
                    if keep_t {
                        self.update_term_energies(id);
                    }
                }
                self.total += delta;
                Outcome::Accepted
            }
            Some(false) => Outcome::RejectedMetropolis,
            None => {
                self.check_terms();
                Outcome::RejectedDegenerate
            }
        }
    }
}
