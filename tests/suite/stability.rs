//! Stability where Monte Carlo methods fail: vanishing and huge temperature,
//! steps larger than a cell, baseline probabilities at 0 and 1, an exploding
//! population, and long-run drift. Each test checks the invariants that a
//! failure would break: every cell keeps a positive finite area, the areas
//! tile the domain, and the running energy equals a fresh recomputation.

use std::collections::BTreeMap;
use tessera_core::cell::Mechanics;
use tessera_core::engine::{Engine, MonteCarloConfig, MoveScheme, Outcome};
use tessera_core::fate::{FateConfig, FateContext, FateProbabilities, FateRule, FateSetup, ReferenceMeans};
use tessera_core::geometry::Vec2;
use tessera_core::registry::Params;
use tessera_core::run::{run, RunConfig, RunSink, Sample, StopReason};

const MECH: Mechanics = Mechanics {
    stiffness: 1.0,
    adhesion: 24.0,
    pressure: 1.0,
};

fn engine(n: usize, side: f64, temperature: f64, mean_step: f64, scheme: MoveScheme, seed: u64) -> Engine {
    let mc = MonteCarloConfig {
        temperature,
        scheme,
        mean_step,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    tessera_plugins::random_box_engine(n, side, MECH, mc, seed).unwrap()
}

/// Positive finite areas tiling the domain; running energy = fresh recomputation.
fn assert_exact(e: &Engine, when: &str) {
    let t = e.tessellation();
    let mut sum = 0.0;
    for &id in t.ids() {
        let a = t.geometry(id).area;
        assert!(a > 0.0 && a.is_finite(), "{when}: cell {id} area {a}");
        assert!(e.cell_energy(id).is_finite(), "{when}: cell {id} energy");
        sum += a;
    }
    let domain = t.domain().area();
    assert!(
        ((sum - domain) / domain).abs() < 1e-9,
        "{when}: areas {sum} vs {domain}"
    );
    let fresh = e.recompute_total_energy_from_scratch().unwrap();
    let rel = ((e.total_energy() - fresh) / fresh).abs();
    assert!(
        rel < 1e-9,
        "{when}: running {} vs fresh {fresh} ({rel:e})",
        e.total_energy()
    );
}

#[test]
fn vanishing_temperature_is_a_descent_that_never_climbs() {
    // kT = 1e-12 ε: exp(−ΔE/kT) underflows to 0 for any ΔE above ~1e-10 ε,
    // so an accepted step may raise the energy by at most ~1e-10 ε. We allow
    // 1e-6 ε per step (float noise of a ~1e4 ε running sum is ~1e-12 relative).
    let mut e = engine(100, 100.0, 1e-12, 0.5, MoveScheme::Single, 11);
    let mut last = e.total_energy();
    let mut accepted = 0;
    for _ in 0..20_000 {
        let o = e.step();
        let now = e.total_energy();
        assert!(now.is_finite());
        if o == Outcome::Accepted {
            accepted += 1;
            assert!(now <= last + 1e-6, "energy rose from {last} to {now} at kT → 0");
        } else {
            assert_eq!(now, last, "a rejected proposal changed the energy");
        }
        last = now;
    }
    assert!(
        accepted > 100,
        "a descent from a random start accepts downhill moves ({accepted})"
    );
    assert_exact(&e, "kT → 0");
}

#[test]
fn huge_temperature_accepts_every_admissible_move_and_stays_exact() {
    // kT = 1e12 ε: every finite ΔE of these cells (|ΔE| < 1e6 ε) passes with
    // probability exp(−1e-6) > 0.999999; only moves out of the box, onto
    // another generator, or to an infinite energy (a vanishing cell) fail.
    let mut e = engine(100, 100.0, 1e12, 0.5, MoveScheme::Single, 12);
    for _ in 0..20_000 {
        e.step();
    }
    let s = *e.stats();
    assert_eq!(s.rejected_metropolis, 0, "{s:?}");
    assert!(s.accepted + s.rejected_outside + s.rejected_coincident + s.rejected_degenerate == s.proposals);
    assert_exact(&e, "kT huge");
}

#[test]
fn steps_larger_than_a_cell_are_safe() {
    // Mean step 30 µm against cells ~10 µm across: generators jump over their
    // neighbours, the local update must re-triangulate far from the old spot.
    for scheme in [MoveScheme::Single, MoveScheme::Collective { fraction: 0.05 }] {
        let mut e = engine(100, 100.0, 10.0, 30.0, scheme, 13);
        for k in 0..10_000 {
            e.step();
            if k % 2500 == 0 {
                assert_exact(&e, "big steps");
            }
        }
        assert_exact(&e, "big steps, end");
        let s = e.stats();
        assert!(s.accepted > 0 && s.rejected_outside > 0, "{s:?}");
    }
}

fn attach_rule(e: &mut Engine, name: &str, p: f64, config: FateConfig) {
    let reg = tessera_plugins::builtin_registry();
    let entry = reg.fate(name).unwrap();
    let given: BTreeMap<String, f64> = [("p".to_string(), p)].into();
    let params = Params::resolve(&entry.info, &given).unwrap();
    let rule = (entry.factory)(&params).unwrap();
    let means = ReferenceMeans::of(e.tessellation());
    e.set_fate(FateSetup { rule, config, means }).unwrap();
}

fn fast_cycle() -> FateConfig {
    FateConfig {
        cycle: 50,
        transition: 10,
        population_min: 0.0,
        population_max: 100.0,
        ..FateConfig::default()
    }
}

#[test]
fn baseline_probability_zero_means_no_event_for_every_rule() {
    for rule in ["random", "area", "perimeter", "shape"] {
        let mut e = engine(80, 90.0, 10.0, 0.5, MoveScheme::Collective { fraction: 0.05 }, 21);
        attach_rule(&mut e, rule, 0.0, fast_cycle());
        for _ in 0..20_000 {
            e.step();
        }
        let c = e.fate_counts().unwrap();
        assert!(e.stats().accepted > 20 * 50, "{rule}: at least 20 cycles ran");
        assert_eq!((c.deaths, c.divisions), (0, 0), "{rule} at p = 0: {c:?}");
        assert_exact(&e, rule);
    }
}

#[test]
fn baseline_probability_one_keeps_every_rule_exact() {
    // p = 1: the average cell is marked every cycle. Whatever the population
    // does, the geometry and energy must stay exact and the probabilities
    // finite (the engine rejects a rule returning NaN or values outside [0, 1]).
    for rule in ["random", "area", "perimeter", "shape"] {
        let mut e = engine(80, 90.0, 10.0, 0.5, MoveScheme::Collective { fraction: 0.05 }, 22);
        attach_rule(&mut e, rule, 1.0, fast_cycle());
        for k in 0..15_000 {
            e.step();
            if e.tessellation().len() < 3 {
                break;
            }
            if k % 5000 == 0 {
                assert_exact(&e, rule);
            }
        }
        let c = e.fate_counts().unwrap();
        assert!(
            c.deaths + c.divisions > 10,
            "{rule} at p = 1 produced events: {c:?}"
        );
        assert_exact(&e, rule);
    }
}

/// Always divide, never die: a population that explodes.
struct AlwaysDivide;

impl FateRule for AlwaysDivide {
    fn probabilities(&self, _: &FateContext<'_>) -> FateProbabilities {
        FateProbabilities {
            death: 0.0,
            division: 1.0,
        }
    }
}

struct Last(Option<Sample>);

impl RunSink for Last {
    type Error = ();
    fn sample(&mut self, s: &Sample, _: &[f64]) -> Result<(), ()> {
        self.0 = Some(*s);
        Ok(())
    }
}

#[test]
fn an_exploding_population_stops_at_its_band_with_exact_state() {
    let mut e = engine(60, 80.0, 10.0, 0.5, MoveScheme::Collective { fraction: 0.05 }, 23);
    let config = FateConfig {
        cycle: 40,
        transition: 5,
        protect_cycles: 0,
        population_min: 0.5,
        population_max: 3.0,
        ..FateConfig::default()
    };
    let means = ReferenceMeans::of(e.tessellation());
    e.set_fate(FateSetup {
        rule: Box::new(AlwaysDivide),
        config,
        means,
    })
    .unwrap();
    let cfg = RunConfig {
        max_iterations: 2_000_000,
        max_acceptances: None,
        convergence: None,
        sample_every: 1000,
    };
    let mut sink = Last(None);
    let report = run(&mut e, &mut [], &cfg, &mut sink).unwrap();
    assert_eq!(report.reason, StopReason::PopulationOutOfBand);
    let n = e.tessellation().len();
    assert!(n > 180, "stopped above 3 × 60 cells: {n}");
    assert_eq!(sink.0.unwrap().n_cells, n, "the last sample is the end state");
    assert_exact(&e, "explosion");
}

#[test]
fn divisions_of_tiny_cells_make_near_duplicate_generators_safely() {
    // 60 random cells plus a generator ringed by six others at 1e-5 µm: the
    // centre cell is a hexagon ~1e-5 µm across (area ~1e-10 µm²). Every cell
    // divides at the first cycle (cycle 2, transition 1), so its daughters
    // land ~1e-5 µm apart, far below any cell size. The tessellation and the
    // energy must stay exact through it.
    let mut rng = tessera_core::rng_from_seed(41);
    let domain = tessera_core::geometry::Polygon::rectangle(0.0, 0.0, 80.0, 80.0).unwrap();
    let mut points = tessera_core::placement::uniform_random(&domain, 60, &mut rng).unwrap();
    points.push(Vec2::new(40.0, 40.0));
    for k in 0..6 {
        let a = k as f64 * std::f64::consts::PI / 3.0 + 0.1;
        points.push(Vec2::new(40.0 + 1e-5 * a.cos(), 40.0 + 1e-5 * a.sin()));
    }
    let walls = tessera_plugins::boundary::box_walls::BoxWalls::new(80.0, 80.0).unwrap();
    let mc = MonteCarloConfig {
        temperature: 10.0,
        scheme: MoveScheme::Single,
        mean_step: 0.5,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    let mut e = tessera_plugins::engine_from_points(Box::new(walls), points, MECH, mc, rng).unwrap();
    let min_area = |e: &Engine| {
        let t = e.tessellation();
        t.ids()
            .iter()
            .map(|&id| t.geometry(id).area)
            .fold(f64::INFINITY, f64::min)
    };
    assert!(min_area(&e) < 1e-9, "the ringed cell is tiny: {}", min_area(&e));
    let means = ReferenceMeans::of(e.tessellation());
    let config = FateConfig {
        cycle: 2,
        transition: 1,
        protect_cycles: 0,
        population_min: 0.1,
        population_max: 10.0,
        ..FateConfig::default()
    };
    e.set_fate(FateSetup {
        rule: Box::new(AlwaysDivide),
        config,
        means,
    })
    .unwrap();
    let tiny = {
        let t = e.tessellation();
        *t.ids()
            .iter()
            .min_by(|&&a, &&b| t.geometry(a).area.total_cmp(&t.geometry(b).area))
            .unwrap()
    };
    while e.stats().accepted < 4 {
        e.step();
        assert_exact(&e, "near-duplicate daughters");
    }
    let c = e.fate_counts().unwrap();
    assert!(c.divisions >= 60, "every cell divided once: {c:?}");
    let t = e.tessellation();
    let daughters: Vec<Vec2> = t
        .ids()
        .iter()
        .filter(|&&id| e.cell(id).parent == Some(tiny))
        .map(|&id| t.position(id).unwrap())
        .collect();
    assert_eq!(daughters.len(), 2, "the tiny cell divided");
    let d = ((daughters[0].x - daughters[1].x).powi(2) + (daughters[0].y - daughters[1].y).powi(2)).sqrt();
    assert!(d < 1e-4, "its daughters are near-duplicates: {d} µm apart");
}

/// Long-run drift of the incremental energy: 10^7 single-cell proposals on
/// 1000 cells. Takes ~1 min in release:
/// `cargo test --release --test suite stability:: -- --ignored --nocapture`.
#[test]
#[ignore]
fn drift_after_ten_million_proposals() {
    let mut e = engine(1000, 316.227_766_016_837_9, 10.0, 0.5, MoveScheme::Single, 31);
    let start = std::time::Instant::now();
    for _ in 0..10_000_000u64 {
        e.step();
    }
    let fresh = e.recompute_total_energy_from_scratch().unwrap();
    let rel = ((e.total_energy() - fresh) / fresh).abs();
    println!(
        "10^7 proposals in {:.1} s: running {} vs fresh {fresh}: relative drift {rel:.3e}",
        start.elapsed().as_secs_f64(),
        e.total_energy()
    );
    assert!(rel < 1e-9);
    assert_exact(&e, "1e7");
}
