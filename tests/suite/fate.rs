//! The fate cycle: marking, transitions, death and division keep the
//! tessellation and the energy bookkeeping exact.

use tessera_core::cell::Mechanics;
use tessera_core::engine::{Engine, FateStatus, MonteCarloConfig, MoveScheme};
use tessera_core::fate::FateConfig;
use tessera_core::run::{run, RunConfig, RunSink, Sample, StopReason};

const MECH: Mechanics = Mechanics {
    stiffness: 1.0,
    adhesion: 22.0,
    pressure: 1.0,
};

fn engine(n: usize, side: f64, seed: u64) -> Engine {
    let mc = MonteCarloConfig {
        temperature: 1.0,
        scheme: MoveScheme::Collective { fraction: 0.05 },
        mean_step: 0.5,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    tessera_plugins::random_box_engine(n, side, MECH, mc, seed).unwrap()
}

use crate::common;
use common::attach_random_fate as attach;

fn check_consistent(e: &Engine) {
    let t = e.tessellation();
    let total: f64 = t.ids().iter().map(|&id| t.geometry(id).area).sum();
    let domain = t.domain().area();
    assert!(
        ((total - domain) / domain).abs() < 1e-9,
        "areas {total} vs domain {domain}"
    );
    let fresh = e.recompute_total_energy_from_scratch().unwrap();
    let rel = ((e.total_energy() - fresh) / fresh).abs();
    assert!(rel < 1e-9, "running {} vs fresh {fresh}", e.total_energy());
}

/// Many deaths and divisions, with cells in transition next to each other and
/// next to the wall (both asserted to occur), keep the tessellation and the
/// running energy exact.
#[test]
fn turnover_keeps_tessellation_and_energy_exact() {
    let mut e = engine(150, 120.0, 5);
    let config = FateConfig {
        cycle: 20,
        transition: 10,
        population_min: 0.0,
        population_max: 10.0,
        ..FateConfig::default()
    };
    attach(&mut e, 0.05, config);
    let (mut saw_wall, mut saw_adjacent) = (false, false);
    let mut nbrs = Vec::new();
    // Daughters cannot die for 2 cycles (the default), so N grows: from 150
    // to about 870 cells in 20 000 steps (to 40× in 60 000, which took a
    // minute). That is turnover enough, with hundreds of each event.
    for k in 0..20_000 {
        e.step();
        if k % 2000 == 0 {
            check_consistent(&e);
        }
        if k % 50 == 0 {
            // Transitions next to the wall and next to each other must occur, or
            // the test would not exercise them.
            let t = e.tessellation();
            let marked = |id| e.fate_status(id) != FateStatus::Normal;
            for &id in t.ids().iter().filter(|&&id| marked(id)) {
                saw_wall |= t.geometry(id).touches_wall();
                t.neighbors(id, &mut nbrs);
                saw_adjacent |= nbrs.iter().any(|&j| marked(j));
            }
        }
    }
    check_consistent(&e);
    let c = e.fate_counts().unwrap();
    assert!(
        saw_wall && saw_adjacent,
        "wall {saw_wall}, adjacent {saw_adjacent}"
    );
    assert!(c.deaths > 50 && c.divisions > 50, "{c:?}");
    // Lineage: every daughter names a mother and a birth time.
    let born: Vec<_> = e
        .tessellation()
        .ids()
        .iter()
        .map(|&id| *e.cell(id))
        .filter(|r| r.parent.is_some())
        .collect();
    assert!(!born.is_empty());
    assert!(born.iter().all(|r| r.birth > 0 && r.parent.unwrap() < r.id));
}

/// A dying cell under strongly negative pressure shrinks towards nothing
/// without breaking the bookkeeping; it is then deleted.
#[test]
fn strongly_shrinking_cells_are_safe() {
    let mut e = engine(60, 80.0, 9);
    let config = FateConfig {
        cycle: 50,
        transition: 400,
        dying_pressure: -500.0,
        population_min: 0.0,
        population_max: 10.0,
        ..FateConfig::default()
    };
    attach(&mut e, 0.02, config);
    for _ in 0..30_000 {
        e.step();
    }
    check_consistent(&e);
    assert!(e.fate_counts().unwrap().deaths > 0);
}

struct Quiet;
impl RunSink for Quiet {
    type Error = ();
    fn sample(&mut self, _: &Sample, _: &[f64]) -> Result<(), ()> {
        Ok(())
    }
}

/// With p = 1 every cell is marked for death at once: the population
/// collapses, and the run stops on the band with a clear reason.
#[test]
fn a_population_that_dies_out_stops_the_run() {
    let mut e = engine(80, 90.0, 3);
    let config = FateConfig {
        cycle: 10,
        transition: 5,
        ..FateConfig::default()
    };
    attach(&mut e, 1.0, config);
    let cfg = RunConfig {
        max_iterations: 100_000,
        max_acceptances: None,
        convergence: None,
        sample_every: 100,
    };
    let report = run(&mut e, &mut [], &cfg, &mut Quiet).unwrap();
    assert_eq!(report.reason, StopReason::PopulationOutOfBand);
    assert!(report.iterations < 100_000);
    check_consistent(&e);
}

/// A rule seen through a wrapper that counts its `probabilities` calls
/// and can hide its `cycle_bound`.
struct Counted {
    rule: Box<dyn tessera_core::fate::FateRule>,
    bound: bool,
    calls: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl tessera_core::fate::FateRule for Counted {
    fn probabilities(
        &self,
        ctx: &tessera_core::fate::FateContext<'_>,
    ) -> tessera_core::fate::FateProbabilities {
        self.calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.rule.probabilities(ctx)
    }
    fn needs(&self) -> tessera_core::quantity::Quantities {
        self.rule.needs()
    }
    fn cycle_bound(
        &self,
        e: &tessera_core::fate::CycleExtremes,
        m: &tessera_core::fate::ReferenceMeans,
        a0: f64,
    ) -> Option<tessera_core::fate::FateProbabilities> {
        if self.bound {
            self.rule.cycle_bound(e, m, a0)
        } else {
            None
        }
    }
}

/// The cycle bound only saves work: with it and without it, every rule of
/// Table 1 marks the same cells in the same cycles, so the chains are the
/// same bits (energy, every generator, the fate counts) — while the rule is
/// asked for far fewer cells' probabilities.
#[test]
fn the_cycle_bound_changes_no_chain_only_the_work() {
    use tessera_core::fate::{FateSetup, ReferenceMeans};
    let reg = tessera_plugins::builtin_registry();
    for (name, params) in [
        ("area", vec![("p", 2e-4)]),
        ("perimeter", vec![("p", 2e-4)]),
        ("shape", vec![("p", 2e-4)]),
        ("random", vec![("p", 2e-4)]),
    ] {
        let mut ends = Vec::new();
        let mut calls = Vec::new();
        for bound in [true, false] {
            let entry = reg.fate(name).unwrap();
            let mut map = std::collections::BTreeMap::new();
            for (k, v) in &params {
                map.insert(k.to_string(), tessera_core::registry::ParamValue::Number(*v));
            }
            if name == "perimeter" {
                map.insert(
                    "p0".into(),
                    tessera_core::registry::ParamValue::Name("mean_circle".into()),
                );
            }
            let resolved = tessera_core::registry::Params::resolve(&entry.info, &map).unwrap();
            let counter = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
            let mut e = engine(120, 110.0, 9);
            let means = ReferenceMeans::of(e.tessellation());
            e.set_fate(FateSetup {
                rule: Box::new(Counted {
                    rule: (entry.factory)(&resolved).unwrap(),
                    bound,
                    calls: counter.clone(),
                }),
                // Tested every proposal, as the calibration's small-p schedule does.
                config: FateConfig {
                    cycle: 1,
                    transition: 10,
                    clock: tessera_core::fate::FateClock::Proposals,
                    population_min: 0.0,
                    population_max: 10.0,
                    ..FateConfig::default()
                },
                means,
            })
            .unwrap();
            for _ in 0..3000 {
                e.step();
            }
            let t = e.tessellation();
            let cells: Vec<_> = t
                .ids()
                .iter()
                .map(|&id| {
                    let g = t.position(id).unwrap();
                    (id, g.x.to_bits(), g.y.to_bits())
                })
                .collect();
            let c = e.fate_counts().unwrap();
            ends.push((e.total_energy().to_bits(), cells, c.deaths, c.divisions));
            calls.push(counter.load(std::sync::atomic::Ordering::Relaxed));
        }
        eprintln!("{name}: probabilities asked with / without the bound {calls:?}");
        assert!(ends[0] == ends[1], "{name}: the bound changed the chain");
        let (deaths, divisions) = (ends[0].2, ends[0].3);
        assert!(
            deaths + divisions >= 3,
            "{name}: too few events to compare ({deaths}, {divisions})"
        );
        // 3000 cycles of 50-120 unmarked cells: without the bound every cell is
        // asked; with it, only those whose draws fall under the bound (how
        // many depends on the spread of this unrelaxed random tissue: the
        // area rule's bound skips about 19 in 20, the perimeter's 3 in 4).
        assert!(
            calls[1] > 100_000 && calls[0] * 2 < calls[1],
            "{name}: calls with / without the bound {calls:?}"
        );
    }
}
