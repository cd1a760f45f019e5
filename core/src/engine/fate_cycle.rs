//! The fate cycle: testing cells against the rule, the death and division
//! transitions, and the edits of the tessellation that end them.
//!
//! The cycle runs on its own clock ([`FateClock`]): every `cycle` accepted
//! configurations (the default) or every `cycle` proposals. Its *ticks* time
//! the tests, the transitions and the daughters' protection; the times a rule
//! and a cell record see (`FateContext::now`, `CellRecord::birth`) are always
//! acceptances, the paper's time axis.
//!
//! **Architecture invariant:** the rule only returns probabilities and a
//! decision; everything here — marking, changing mechanics, deleting and
//! inserting generators — is the engine's.

use super::{Engine, EngineError};
use crate::cell::CellRecord;
use crate::fate::{
    FateClock, FateConfig, FateContext, FateEvent, FateRule, FateSetup, FateTissue, ReferenceMeans,
};
use crate::geometry::{CellId, Vec2};
use crate::status::{FateCounts, FateKind, FateStatus};
use rand::RngExt;

pub(crate) struct FateState {
    rule: Box<dyn FateRule>,
    config: FateConfig,
    means: ReferenceMeans,
    status: Vec<FateStatus>,
    protected_until: Vec<u64>,
    /// (ends, id), ascending.
    pending: Vec<(u64, CellId)>,
    next_id: CellId,
    initial_n: usize,
    counts: FateCounts,
}

impl Engine {
    /// Attach a death-and-division rule. Call before the first step.
    pub fn set_fate(&mut self, setup: FateSetup) -> Result<(), EngineError> {
        let problems = setup.config.problems();
        if !problems.is_empty() {
            return Err(EngineError::Config(problems));
        }
        let slots = self.records.len();
        let next_id = slots as CellId;
        self.require(setup.rule.needs());
        self.fate = Some(FateState {
            rule: setup.rule,
            config: setup.config,
            means: setup.means,
            status: vec![FateStatus::Normal; slots],
            protected_until: vec![0; slots],
            pending: Vec::new(),
            next_id,
            initial_n: self.real_population(),
            counts: FateCounts::default(),
        });
        Ok(())
    }

    pub(super) fn fate_snapshot(&self) -> Option<crate::checkpoint::FateSnapshot> {
        self.fate.as_ref().map(|f| crate::checkpoint::FateSnapshot {
            config: f.config,
            means: f.means,
            status: f.status.clone(),
            protected_until: f.protected_until.clone(),
            pending: f.pending.clone(),
            next_id: f.next_id,
            initial_n: f.initial_n,
            counts: f.counts,
        })
    }

    /// Put a saved fate state into the attached rule's slot. The rule and its
    /// configuration come from the scenario; they must agree with the snapshot.
    pub(super) fn restore_fate(
        &mut self,
        snap: Option<crate::checkpoint::FateSnapshot>,
    ) -> Result<(), crate::checkpoint::CheckpointError> {
        use crate::checkpoint::CheckpointError::Mismatch;
        match (&mut self.fate, snap) {
            (None, None) => Ok(()),
            (Some(f), Some(s)) => {
                if f.config != s.config {
                    return Err(Mismatch("the fate cycle parameters differ".into()));
                }
                if f.means != s.means {
                    return Err(Mismatch("the reference means X_m differ".into()));
                }
                f.status = s.status;
                f.protected_until = s.protected_until;
                f.pending = s.pending;
                f.next_id = s.next_id;
                f.initial_n = s.initial_n;
                f.counts = s.counts;
                Ok(())
            }
            (Some(_), None) => Err(Mismatch(
                "the scenario has a fate rule, the checkpoint none".into(),
            )),
            (None, Some(_)) => Err(Mismatch(
                "the checkpoint has a fate rule, the scenario none".into(),
            )),
        }
    }

    /// Event counters, if a rule is attached.
    pub fn fate_counts(&self) -> Option<FateCounts> {
        self.fate.as_ref().map(|f| f.counts)
    }

    /// Fate status of a live cell (`Normal` without a rule).
    pub fn fate_status(&self, id: CellId) -> FateStatus {
        self.fate
            .as_ref()
            .and_then(|f| f.status.get(id as usize).copied())
            .unwrap_or(FateStatus::Normal)
    }

    /// The relaxed means `X_m` the rule compares against, if a rule is attached.
    pub fn reference_means(&self) -> Option<ReferenceMeans> {
        self.fate.as_ref().map(|f| f.means)
    }

    /// Until when (acceptances) a newborn cell cannot be marked for death (0 without a rule).
    /// The fate clock's count now: acceptances, or proposals under
    /// `fate_cycle.clock: Proposals` (acceptances when no rule is attached).
    /// Transition ends and protection are counted on this clock.
    pub fn fate_clock_now(&self) -> u64 {
        match self.fate.as_ref().map(|f| f.config.clock) {
            Some(FateClock::Proposals) => self.stats.proposals,
            _ => self.stats.accepted,
        }
    }

    /// Whether a newborn cell cannot be marked for death yet (its protection
    /// ends later on the fate clock).
    pub fn is_protected(&self, id: CellId) -> bool {
        self.fate_clock_now() < self.protected_until(id)
    }

    pub fn protected_until(&self, id: CellId) -> u64 {
        self.fate
            .as_ref()
            .and_then(|f| f.protected_until.get(id as usize).copied())
            .unwrap_or(0)
    }

    /// The fate state of a live cell as files report it, with the acceptance
    /// count at which it ends (`None` for [`FateKind::Normal`]): the deletion
    /// of a dying cell, the division of a dividing one, the end of a
    /// daughter's protection against death.
    pub fn fate_kind(&self, id: CellId) -> (FateKind, Option<u64>) {
        let Some(f) = self.fate.as_ref() else {
            return (FateKind::Normal, None);
        };
        match f.status.get(id as usize).copied().unwrap_or(FateStatus::Normal) {
            FateStatus::Dying { ends } => (FateKind::Dying, Some(ends)),
            FateStatus::Dividing { ends } => (FateKind::Dividing, Some(ends)),
            FateStatus::Normal => match f.protected_until.get(id as usize).copied() {
                Some(until) if until > self.fate_clock_now() => (FateKind::Protected, Some(until)),
                _ => (FateKind::Normal, None),
            },
        }
    }

    /// The real (non-phantom) cell count when the rule was attached.
    pub fn initial_population(&self) -> usize {
        self.fate
            .as_ref()
            .map(|f| f.initial_n)
            .unwrap_or_else(|| self.real_population())
    }

    /// Whether N / N_start (real cells only) is inside the configured band (always true without a rule).
    pub fn population_in_band(&self) -> bool {
        match &self.fate {
            None => true,
            Some(f) => {
                let r = self.real_population() as f64 / f.initial_n.max(1) as f64;
                r >= f.config.population_min && r <= f.config.population_max
            }
        }
    }

    /// Recompute the energies of `id` and its neighbours after a change of its mechanics.
    fn refresh_around(&mut self, id: CellId) {
        let mut cells = Vec::new();
        self.tess.neighbors(id, &mut cells);
        cells.push(id);
        cells.sort_unstable();
        for c in cells {
            // Mechanics changed, the geometry did not: the centroid stays.
            let e = self.update_cell(c, false);
            self.total += e - self.energies[c as usize];
            self.energies[c as usize] = e;
        }
        if !self.total.is_finite() {
            self.check_terms();
        }
    }

    /// Grow the per-id tables to hold `id`.
    fn ensure_slot(&mut self, id: CellId) {
        let need = id as usize + 1;
        if self.records.len() < need {
            self.records.resize(need, None);
            self.mechanics.resize(need, self.mechanics[0]);
            self.energies.resize(need, 0.0);
            self.size_quantities();
        }
        if let Some(f) = self.fate.as_mut() {
            if f.status.len() < need {
                f.status.resize(need, FateStatus::Normal);
                f.protected_until.resize(need, 0);
            }
        }
    }

    /// Called by `step` after every proposal (`accepted`: whether it was
    /// accepted): one tick of the fate clock, if this proposal is one.
    pub(super) fn after_step_fate(&mut self, accepted: bool) {
        let Some(f) = self.fate.as_ref() else { return };
        if self.failure.is_some() {
            return;
        }
        let tick = match f.config.clock {
            FateClock::Acceptances if accepted => self.stats.accepted,
            FateClock::Acceptances => return,
            FateClock::Proposals => self.stats.proposals,
        };
        if tick.is_multiple_of(f.config.cycle) {
            self.run_cycle(tick);
        }
        self.finish_transitions(tick);
    }

    /// Test every unmarked cell; `tick` is the fate clock's count.
    fn run_cycle(&mut self, tick: u64) {
        let Some(mut f) = self.fate.take() else { return };
        let now = self.stats.accepted;
        f.counts.cycles += 1;
        let mut marked: Vec<(CellId, FateEvent)> = Vec::new();
        // The tissue as every rule call of this cycle sees it (reads only; no random numbers).
        let (current, extremes) =
            ReferenceMeans::of_cells_with_extremes(&self.tess, |id| !self.is_phantom(id));
        // Cells the bound shows unmarkable skip the rule (FateRule::cycle_bound; no chain changes).
        let bound = f
            .rule
            .cycle_bound(&extremes, &f.means, self.reference_area)
            .map(|b| b.inflated());
        let real = self.real_population();
        for &id in self.tess.ids() {
            // Phantoms are never tested: they never die or divide.
            if f.status[id as usize] != FateStatus::Normal || self.is_phantom(id) {
                continue;
            }
            let u_death: f64 = self.rng.random();
            let u_division: f64 = self.rng.random();
            if bound.is_some_and(|b| f.config.draw.cannot_mark(&b, u_death, u_division)) {
                continue;
            }
            let record = self.records[id as usize]
                .as_ref()
                .expect("live cell has a record");
            let ctx = FateContext::new(
                record,
                self.tess.geometry(id),
                &self.mechanics[id as usize],
                now,
                &f.means,
                self.reference_area,
            )
            .with_quantities(self.centroid(id), self.term_energies(id))
            .with_tissue(FateTissue::new(
                &self.tess,
                &self.records,
                &self.types,
                &f.status,
                (&f.protected_until, tick),
                current,
                real,
            ));
            let p = f.rule.probabilities(&ctx);
            if let Some(problem) = p.problem() {
                // Mark nothing in this cycle: the tissue stays as it was.
                let msg = f.rule.failure().unwrap_or_else(|| {
                    format!("fate rule returned {problem} (cell {id}, acceptance {now}); probabilities are not clamped")
                });
                // Reported once, by whoever runs the engine (the run's failure).
                tracing::debug!("{msg}");
                self.failure = Some(msg);
                self.fate = Some(f);
                return;
            }
            let decision = match f.config.draw.decide(&p, u_death, u_division) {
                Some(FateEvent::Death) if tick < f.protected_until[id as usize] => None,
                d => d,
            };
            if let Some(event) = decision {
                marked.push((id, event));
            }
        }
        let ends = tick + f.config.transition;
        for &(id, event) in &marked {
            let m = &mut self.mechanics[id as usize];
            f.status[id as usize] = match event {
                FateEvent::Death => {
                    m.pressure = f.config.dying_pressure;
                    FateStatus::Dying { ends }
                }
                FateEvent::Division => {
                    m.stiffness *= f.config.dividing_stiffness_factor;
                    m.adhesion *= f.config.dividing_adhesion_factor;
                    FateStatus::Dividing { ends }
                }
            };
            f.pending.push((ends, id));
        }
        f.pending.sort_unstable();
        self.fate = Some(f);
        for (id, _) in marked {
            self.refresh_around(id);
        }
        tracing::debug!(now, "fate cycle");
    }

    /// End the transitions due at `tick` (the fate clock's count).
    fn finish_transitions(&mut self, tick: u64) {
        let Some(mut f) = self.fate.take() else { return };
        let due = f.pending.partition_point(|&(ends, _)| ends <= tick);
        let finished: Vec<(u64, CellId)> = f.pending.drain(..due).collect();
        let mut changed = false;
        for (_, id) in finished {
            let status = f.status[id as usize];
            f.status[id as usize] = FateStatus::Normal;
            match status {
                FateStatus::Dying { .. } => {
                    if self.tess.len() > 1 && self.tess.remove_cell(id).is_ok() {
                        self.tess.commit();
                        self.records[id as usize] = None;
                        f.counts.deaths += 1;
                        changed = true;
                    } else {
                        self.tess.revert();
                        self.restore_mechanics(id);
                    }
                }
                FateStatus::Dividing { .. } => {
                    if self.divide(&mut f, id, tick) {
                        f.counts.divisions += 1;
                        changed = true;
                    } else {
                        f.counts.failed_divisions += 1;
                        self.restore_mechanics(id);
                    }
                }
                FateStatus::Normal => {}
            }
        }
        self.fate = Some(f);
        if changed {
            // N changed, so A_0 (unless fixed) and with it every pressure term changed.
            self.refresh_all_energies();
        }
    }

    fn restore_mechanics(&mut self, id: CellId) {
        if let Some(r) = self.records[id as usize] {
            self.mechanics[id as usize] = self.types[r.cell_type as usize].mechanics;
            self.refresh_around(id);
        }
    }

    /// Replace `id` by two daughters on the longest diagonal of its polygon;
    /// they are born now (acceptances) and protected for `protect_cycles`
    /// cycles from `tick` (the fate clock's count).
    fn divide(&mut self, f: &mut FateState, id: CellId, tick: u64) -> bool {
        let now = self.stats.accepted;
        let Some(mother) = self.records[id as usize] else {
            return false;
        };
        let verts: Vec<Vec2> = self.tess.geometry(id).edges().map(|e| e.a).collect();
        let (mut a, mut b, mut best) = (Vec2::default(), Vec2::default(), -1.0);
        for (i, &p) in verts.iter().enumerate() {
            for &q in &verts[i + 1..] {
                let d = p.dist(q);
                if d > best {
                    (a, b, best) = (p, q, d);
                }
            }
        }
        if best <= 0.0 {
            return false;
        }
        let t = f.config.daughter_position;
        let d1 = a + (b - a) * t;
        let d2 = a + (b - a) * (1.0 - t);
        let domain = self.tess.domain();
        if !self.boundary.admits(domain, d1) || !self.boundary.admits(domain, d2) {
            return false;
        }
        let (i1, i2) = (f.next_id, f.next_id + 1);
        let ok = self.tess.remove_cell(id).is_ok()
            && self.tess.insert_cell(i1, d1).is_ok()
            && self.tess.insert_cell(i2, d2).is_ok();
        if !ok {
            self.tess.revert();
            return false;
        }
        self.tess.commit();
        f.next_id += 2;
        self.records[id as usize] = None;
        let base = self.types[mother.cell_type as usize].mechanics;
        for d in [i1, i2] {
            self.ensure_slot_with(f, d);
            self.records[d as usize] = Some(CellRecord {
                id: d,
                cell_type: mother.cell_type,
                parent: Some(id),
                birth: now,
            });
            self.mechanics[d as usize] = base;
            f.status[d as usize] = FateStatus::Normal;
            f.protected_until[d as usize] = tick + f.config.protect_cycles * f.config.cycle;
        }
        true
    }

    /// `ensure_slot` while the fate state is taken out of `self`.
    fn ensure_slot_with(&mut self, f: &mut FateState, id: CellId) {
        self.ensure_slot(id);
        let need = id as usize + 1;
        if f.status.len() < need {
            f.status.resize(need, FateStatus::Normal);
            f.protected_until.resize(need, 0);
        }
    }
}
