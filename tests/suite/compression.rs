//! The compressing wall in the engine: generators the wall reaches stay
//! inside, no cell loses its area, the energy bookkeeping stays exact — also
//! far past the point where the cells fit — and compression costs energy.

use std::collections::BTreeMap;
use tessera_core::cell::Mechanics;
use tessera_core::engine::{Engine, MonteCarloConfig, MoveScheme};
use tessera_core::registry::Params;
use tessera_plugins::random_engine;

const MECH: Mechanics = Mechanics {
    stiffness: 1.0,
    adhesion: 24.0,
    pressure: 1.0,
};

fn wall(params: &[(&str, f64)]) -> Box<dyn tessera_core::boundary::Boundary> {
    let reg = tessera_plugins::builtin_registry();
    let entry = reg.boundary("compressing_wall").unwrap();
    let given: BTreeMap<String, f64> = params.iter().map(|&(k, v)| (k.to_string(), v)).collect();
    let p = Params::resolve(&entry.info, &given).unwrap();
    (entry.factory)(&p).unwrap()
}

fn engine(params: &[(&str, f64)], n: usize, scheme: MoveScheme, seed: u64) -> Engine {
    let mc = MonteCarloConfig {
        temperature: 10.0,
        scheme,
        mean_step: 0.5,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    random_engine(wall(params), n, MECH, mc, seed).unwrap()
}

/// Every cell has a positive finite area, every generator lies in the domain,
/// the areas tile the domain, and every cached energy is finite.
fn assert_sound(e: &Engine, when: &str) {
    let tess = e.tessellation();
    let domain = tess.domain();
    let mut sum = 0.0;
    for &id in tess.ids() {
        let g = tess.geometry(id);
        assert!(
            g.area > 0.0 && g.area.is_finite(),
            "{when}: cell {id} has area {}",
            g.area
        );
        assert!(
            e.cell_energy(id).is_finite(),
            "{when}: cell {id} energy {}",
            e.cell_energy(id)
        );
        let p = tess.position(id).unwrap();
        assert!(
            domain.contains(p),
            "{when}: generator {id} at {p:?} outside the domain"
        );
        sum += g.area;
    }
    let rel = (sum - domain.area()).abs() / domain.area();
    assert!(rel < 1e-9, "{when}: areas sum to {sum}, domain {}", domain.area());
}

fn run_until_acceptances(e: &mut Engine, acceptances: u64, check_every: u64, when: &str) {
    let mut k = 0u64;
    while e.stats().accepted < acceptances {
        e.step();
        k += 1;
        if k.is_multiple_of(check_every) {
            assert_sound(e, when);
        }
        assert!(
            k < 50 * acceptances + 10_000,
            "{when}: the acceptance ratio collapsed"
        );
    }
}

#[test]
fn compression_past_the_point_where_cells_fit_stays_exact() {
    // 64 cells of ~25 µm² in a 40 × 40 µm box squeezed to 3 % of its width
    // (1.2 × 40 µm: 0.75 µm² per cell, far below what Eq. 1 lets a cell
    // hold), at 50 nm per accepted configuration: 776 acceptances of wall motion.
    let mut e = engine(
        &[
            ("width", 40.0),
            ("height", 40.0),
            ("rate", 50.0),
            ("max_strain", 0.97),
        ],
        64,
        MoveScheme::Single,
        7,
    );
    run_until_acceptances(&mut e, 1500, 97, "squeezing");
    let domain = e.tessellation().domain();
    let (lo, hi) = domain.bounding_box();
    assert!(
        (lo.x - 38.8).abs() < 1e-9,
        "the wall reached 97 % strain: left at {}",
        lo.x
    );
    assert!((hi.x - 40.0).abs() < 1e-12);
    assert_sound(&e, "end");
    assert_eq!(e.tessellation().len(), 64, "no cell was lost");
    assert!(e.stats().repositioned > 0, "the wall pushed generators");
    assert_eq!(e.stats().domain_updates_refused, 0);
    // The running total is exact: a fresh tessellation of the positions agrees.
    let fresh = e.recompute_total_energy_from_scratch().unwrap();
    let rel = (fresh - e.total_energy()).abs() / fresh.abs();
    assert!(rel < 1e-9, "running {} vs fresh {fresh}", e.total_energy());
}

#[test]
fn collective_moves_against_a_fast_wall_stay_exact() {
    // The paper's move (1 % of the cells; here 3 of 300) against the
    // fastest strain rate of the paper's sweep, 40 nm/Iter.
    let mut e = engine(
        &[
            ("width", 173.2),
            ("height", 173.2),
            ("rate", 40.0),
            ("max_strain", 0.6),
        ],
        300,
        MoveScheme::Collective { fraction: 0.01 },
        3,
    );
    run_until_acceptances(&mut e, 3000, 211, "collective");
    assert_sound(&e, "end");
    let fresh = e.recompute_total_energy_from_scratch().unwrap();
    assert!((fresh - e.total_energy()).abs() / fresh.abs() < 1e-9);
}

#[test]
fn compression_costs_energy() {
    // Against a control with the wall at rest, same seed and same number of
    // accepted configurations. Squeezing the box by 30 % at constant N
    // shortens the cell contacts (adhesion −½γΣl rises) and elongates the
    // cells (perimeter elasticity rises); the pressure sum is invariant
    // under uniform compression because A0 follows the domain. The
    // difference must exceed the seed-to-seed spread of the control by far:
    // we ask for 10 × the spread of three control seeds.
    let acceptances = 3000;
    let run = |rate: f64, seed: u64| {
        let mut e = engine(
            &[
                ("width", 100.0),
                ("height", 100.0),
                ("rate", rate),
                ("max_strain", 0.3),
            ],
            100,
            MoveScheme::Single,
            seed,
        );
        run_until_acceptances(&mut e, acceptances, 1_000_000, "energy");
        e.total_energy()
    };
    let controls: Vec<f64> = (1..=3).map(|s| run(0.0, s)).collect();
    let spread = controls.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - controls.iter().cloned().fold(f64::INFINITY, f64::min);
    let compressed = run(10.0, 1);
    let rise = compressed - controls[0];
    assert!(
        rise > 10.0 * spread.max(1.0),
        "rise {rise} vs control spread {spread}"
    );
}
