//! The kinetic tessellation inside the engine: its polygons against spade's
//! and its running energy against a fresh recomputation after a long run
//! with deaths and divisions, and a checkpoint that resumes bit for bit.
//! (Stationarity and the full-rebuild chain are in `engine.rs`, per backend.)

use tessera_core::cell::Mechanics;
use tessera_core::checkpoint::{Checkpoint, LoopState, PluginState};
use tessera_core::engine::{Engine, MonteCarloConfig, MoveScheme, PickOrder};
use tessera_core::fate::FateConfig;
use tessera_core::geometry::{CellId, Neighbor, Tessellation, TessellationKind, Vec2};

use crate::common;

const MECH: Mechanics = Mechanics {
    stiffness: 1.0,
    adhesion: 24.0,
    pressure: 1.0,
};

/// `n` random cells (100 µm² each) with a `random` fate rule of
/// probability `p` per cycle, kinetic tessellation.
fn engine(n: usize, scheme: MoveScheme, mean_step: f64, p: f64, seed: u64) -> Engine {
    let mc = MonteCarloConfig {
        temperature: 10.0,
        scheme,
        mean_step,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    let side = (n as f64 * 100.0).sqrt();
    let mut e = tessera_plugins::random_box_engine(n, side, MECH, mc, seed).unwrap();
    e.set_tessellation(TessellationKind::Kinetic).unwrap();
    let config = FateConfig {
        cycle: 50,
        transition: 10,
        population_min: 0.0,
        population_max: 100.0,
        ..FateConfig::default()
    };
    common::attach_random_fate(&mut e, p, config);
    e
}

fn close(a: f64, r: f64) -> bool {
    (a - r).abs() <= 1e-9 * r.abs().max(1.0)
}

/// Every live cell's polygon (area, perimeter, length shared with each
/// neighbour, length on the walls) equals the one spade's tessellation of
/// the same generators gives, to 1e-9; and the running energy equals a fresh
/// recomputation to 1e-9.
fn check_against_spade(e: &Engine, what: &str) {
    let t = e.tessellation();
    assert_eq!(t.kind(), TessellationKind::Kinetic);
    let gens: Vec<(CellId, Vec2)> = t.ids().iter().map(|&id| (id, t.position(id).unwrap())).collect();
    let spade = Tessellation::with_kind(TessellationKind::Spade, t.domain().clone(), &gens).unwrap();
    let shared = |edges: &[tessera_core::geometry::Edge]| {
        let mut v: Vec<(Neighbor, f64)> = Vec::new();
        for x in edges {
            let n = match x.neighbor {
                Neighbor::Wall(_) => Neighbor::Wall(0),
                n => n,
            };
            match v.iter_mut().find(|(m, _)| *m == n) {
                Some(s) => s.1 += x.length,
                None => v.push((n, x.length)),
            }
        }
        v.sort_by_key(|&(n, _)| n);
        v
    };
    for &id in t.ids() {
        let (g, s) = (t.geometry(id), spade.geometry(id));
        for (q, a, b) in [("area", g.area, s.area), ("perimeter", g.perimeter, s.perimeter)] {
            assert!(close(a, b), "{what}: cell {id} {q} {a} vs spade {b}");
        }
        let (a, b) = (
            shared(&g.edges().collect::<Vec<_>>()),
            shared(&s.edges().collect::<Vec<_>>()),
        );
        assert_eq!(
            a.len(),
            b.len(),
            "{what}: cell {id} neighbours {a:?} vs spade {b:?}"
        );
        for ((na, la), (nb, lb)) in a.iter().zip(&b) {
            assert_eq!(na, nb, "{what}: cell {id}");
            assert!(
                close(*la, *lb),
                "{what}: cell {id} edge with {na:?}: {la} vs spade {lb}"
            );
        }
    }
    let fresh = e.recompute_total_energy_from_scratch().unwrap();
    let rel = ((e.total_energy() - fresh) / fresh).abs();
    assert!(
        rel < 1e-9,
        "{what}: running {} vs fresh {fresh}",
        e.total_energy()
    );
}

/// 10⁶ proposals (accepted and rejected) of single-cell moves with a mean
/// step of 1 µm (so that a few per cent leave their star and are
/// re-inserted), with deaths and divisions throughout: at ten points along
/// the run every polygon equals spade's and the energy a recomputation.
#[test]
fn polygons_and_energy_stay_exact_over_a_million_proposals_with_turnover() {
    let mut e = engine(300, MoveScheme::Single, 1.0, 0.004, 3);
    for k in 1..=10 {
        for _ in 0..100_000 {
            e.step();
        }
        check_against_spade(&e, &format!("after {}e5 proposals", k));
    }
    let f = e.fate_counts().unwrap();
    let c = e.tessellation().kinetic_counts().unwrap();
    // The run must have exercised every path, or it proves little.
    assert!(f.deaths > 200 && f.divisions > 200, "{f:?}");
    assert!(
        e.stats().accepted > 200_000 && e.stats().rejected_metropolis > 100_000,
        "{:?}",
        e.stats()
    );
    assert!(
        c.in_place > 100_000 && c.flipped > 100_000 && c.reinserted > 5_000,
        "{c:?}"
    );
}

/// The same for the paper's collective move (1 % of the cells) and for a
/// sweep in id order.
#[test]
fn collective_moves_and_sweeps_stay_exact() {
    let mut e = engine(400, MoveScheme::Collective { fraction: 0.01 }, 0.5, 0.004, 8);
    for _ in 0..40_000 {
        e.step();
    }
    check_against_spade(&e, "collective");
    assert!(e.fate_counts().unwrap().divisions > 10);
    let mut e = engine(400, MoveScheme::Single, 0.5, 0.004, 9);
    e.set_pick_order(PickOrder::Sweep);
    for _ in 0..100_000 {
        e.step();
    }
    check_against_spade(&e, "sweep");
}

/// The non-convex channel domain (a box with a channel on its right wall:
/// cells whose polygons the domain's reflex corners cut are clipped in
/// full) and the compressing wall (the domain changes every acceptance,
/// the wall pushes generators): the polygons stay those of spade.
#[test]
fn the_channel_and_the_moving_wall_stay_exact() {
    use tessera_plugins::boundary::channel::{Channel, ChannelShape};
    let mc = MonteCarloConfig {
        temperature: 10.0,
        scheme: MoveScheme::Collective { fraction: 0.02 },
        mean_step: 0.5,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    let shape = ChannelShape {
        width: 120.0,
        height: 120.0,
        width_fraction: 0.4,
        length: 40.0,
    };
    let channel = Box::new(Channel::new(shape).unwrap());
    let mut e = tessera_plugins::random_engine(channel, 150, MECH, mc, 5).unwrap();
    e.set_tessellation(TessellationKind::Kinetic).unwrap();
    assert!(!e.domain().is_convex());
    for k in 0..4 {
        for _ in 0..5_000 {
            e.step();
        }
        check_against_spade(&e, &format!("channel, {k}"));
    }
    assert!(e.stats().accepted > 1000);

    let reg = tessera_plugins::builtin_registry();
    let entry = reg.boundary("compressing_wall").unwrap();
    let given: std::collections::BTreeMap<String, f64> = [
        ("width", 60.0),
        ("height", 60.0),
        ("rate", 20.0),
        ("max_strain", 0.5),
    ]
    .iter()
    .map(|&(k, v)| (k.to_string(), v))
    .collect();
    let wall =
        (entry.factory)(&tessera_core::registry::Params::resolve(&entry.info, &given).unwrap()).unwrap();
    let mc = MonteCarloConfig {
        scheme: MoveScheme::Single,
        ..mc
    };
    let mut e = tessera_plugins::random_engine(wall, 36, MECH, mc, 6).unwrap();
    e.set_tessellation(TessellationKind::Kinetic).unwrap();
    for k in 0..4 {
        for _ in 0..1_000 {
            e.step();
        }
        check_against_spade(&e, &format!("compression, {k}"));
    }
    assert!(e.stats().repositioned > 0, "the wall pushed generators");
    assert!(e.domain().bounding_box().0.x > 10.0, "the wall moved");
}

/// A checkpoint of a kinetic engine (mesh, fate timers, RNG, sweep cursor)
/// restored into a fresh engine from the same setup continues bit for bit:
/// the same positions, energies and counters as the uninterrupted run.
#[test]
fn a_checkpoint_resumes_bit_for_bit() {
    let state = |e: &Engine| {
        let t = e.tessellation();
        let cells: Vec<(CellId, u64, u64, u64)> = t
            .ids()
            .iter()
            .map(|&id| {
                let p = t.position(id).unwrap();
                (id, p.x.to_bits(), p.y.to_bits(), t.geometry(id).area.to_bits())
            })
            .collect();
        (cells, e.total_energy().to_bits(), *e.stats(), e.fate_counts())
    };
    for order in [PickOrder::Uniform, PickOrder::Sweep] {
        let mut a = engine(200, MoveScheme::Single, 0.8, 0.01, 21);
        a.set_pick_order(order);
        for _ in 0..30_000 {
            a.step();
        }
        let cp = Checkpoint {
            run: LoopState::default(),
            engine: a.snapshot().unwrap(),
            observers: Vec::new(),
            extra: PluginState::default(),
        };
        let bytes = cp.to_bytes().unwrap();
        let back = Checkpoint::from_bytes(&bytes).unwrap();
        let mut b = engine(200, MoveScheme::Single, 0.8, 0.01, 21);
        b.set_pick_order(order);
        b.restore(back.engine).unwrap();
        assert_eq!(state(&a), state(&b), "{order:?}: right after the restore");
        for _ in 0..30_000 {
            a.step();
            b.step();
        }
        assert_eq!(state(&a), state(&b), "{order:?}: 30 000 proposals later");
        assert!(a.fate_counts().unwrap().divisions > 0);
        // A spade engine refuses the kinetic checkpoint.
        let mut s = engine(200, MoveScheme::Single, 0.8, 0.01, 21);
        s.set_tessellation(TessellationKind::Spade).unwrap();
        assert!(s.restore(Checkpoint::from_bytes(&bytes).unwrap().engine).is_err());
    }
}

/// A scenario's `monte_carlo` with `extra` options: 100 cells in a
/// 100 × 100 µm box, the area fate rule (so the backends also divide and
/// remove cells), Eq. 1 with the shipped mechanics.
fn options_scenario(scheme: &str, extra: &str, seed: u64) -> String {
    format!(
        r#"Scenario(
    name: "options", seed: {seed},
    boundary: (name: "box_walls", params: (width: 100.0, height: 100.0)),
    cell_types: {{ "epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0) }},
    initial: Random(count: 100, cell_type: "epithelial"),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    fate: (name: "area", params: (p: 0.05)),
    fate_cycle: (cycle: 100, transition: 20),
    monte_carlo: (temperature: 10.0, scheme: {scheme}{extra}),
    stop: (max_iterations: 1000),
)"#
    )
}

/// The engine a scenario text builds, with its fate rule attached.
fn engine_of(text: &str) -> Engine {
    let l = tessera_scenario::load_str(
        text,
        std::path::Path::new("options.ron"),
        std::path::Path::new("."),
        &tessera_scenario::Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut e = Engine::new(l.setup).unwrap();
    tessera_scenario::attach_fate(&mut e, l.fate, l.fate_is_none, l.fate_cycle, l.reference_means).unwrap();
    e
}

/// Mean shape index P/√A over the live cells.
fn mean_shape(e: &Engine) -> f64 {
    let t = e.tessellation();
    let s: f64 = t
        .ids()
        .iter()
        .map(|&id| {
            let g = t.geometry(id);
            g.perimeter / g.area.sqrt()
        })
        .sum();
    s / t.len() as f64
}

/// `monte_carlo.tessellation` and `monte_carlo.pick` reach the engine. Left
/// out, the engine is spade with uniform picks (the defaults). Named, the
/// engine reports the backend and order it was given, its run (same seed)
/// differs in bytes from the default's, and it samples the same tissue:
/// the mean shape index time-averaged over the run agrees with the
/// default's. `pick: sweep` is accepted with either scheme and either
/// backend (the book: a sweep picks cells independently of the state, so
/// nothing needs refusing); an unknown name is refused, naming the valid
/// choices.
#[test]
fn the_scenario_options_choose_the_backend_and_the_pick_order() {
    let run = |scheme: &str, extra: &str, seed: u64| {
        let mut e = engine_of(&options_scenario(scheme, extra, seed));
        let kind = (e.tessellation().kind(), e.pick_order());
        let (mut sum, mut samples) = (0.0, 0);
        for k in 1..=20_000 {
            e.step();
            if k > 5_000 && k % 100 == 0 {
                sum += mean_shape(&e);
                samples += 1;
            }
        }
        assert!(e.fate_counts().unwrap().divisions > 0, "the fate rule ran");
        (kind, tessera_report::state_json(&e), sum / samples as f64)
    };
    use PickOrder::{Sweep, Uniform};
    use TessellationKind::{Kinetic, Spade};
    // Tolerances: over seeds 11–15 the time-averaged mean shape index of
    // these runs spreads with a standard deviation of 0.005 (single-cell
    // moves) and 0.010 (collective), for the defaults and for kinetic with
    // sweeps alike; two independent runs then differ by √2 times that, and
    // we allow four such deviations. (The schemes themselves differ by 0.13.)
    for (scheme, tolerance) in [("Single", 0.03), ("Collective(fraction: 0.05)", 0.06)] {
        let (kind, default_state, default_shape) = run(scheme, "", 11);
        assert_eq!(kind, (Spade, Uniform), "{scheme}: the defaults");
        let (kind, state, _) = run(scheme, ", tessellation: spade, pick: uniform", 11);
        assert_eq!(kind, (Spade, Uniform), "{scheme}: the defaults named");
        assert_eq!(
            state, default_state,
            "{scheme}: naming the defaults changes no bit"
        );
        for (extra, want) in [
            (", tessellation: kinetic", (Kinetic, Uniform)),
            (", pick: sweep", (Spade, Sweep)),
            (", tessellation: kinetic, pick: sweep", (Kinetic, Sweep)),
        ] {
            let (kind, state, shape) = run(scheme, extra, 11);
            assert_eq!(kind, want, "{scheme}{extra}");
            assert_ne!(
                state, default_state,
                "{scheme}{extra}: the option changed the run"
            );
            assert!(
                (shape - default_shape).abs() < tolerance,
                "{scheme}{extra}: mean shape index {shape} against {default_shape}"
            );
        }
    }
    for (extra, valid) in [
        (", pick: random", "`uniform` or `sweep`"),
        (", tessellation: cgal", "`spade` or `kinetic`"),
    ] {
        let err = tessera_scenario::load_str(
            &options_scenario("Single", extra, 1),
            std::path::Path::new("options.ron"),
            std::path::Path::new("."),
            &tessera_scenario::Overrides::default(),
            &tessera_plugins::builtin_registry(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("options.ron:9:") && err.contains(valid),
            "{extra}: {err}"
        );
    }
}
