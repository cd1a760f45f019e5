//! Optional per-cell quantities (`tessera_core::quantity`): the engine keeps a
//! centroid or per-term energies only when a plugin declares them, keeps them
//! exact through accepted and rejected proposals and fate events, and never
//! changes the trajectory by keeping them.
//!
//! The references here are independent of the engine: the centroid is the
//! textbook shoelace formula over the polygon's vertices (written below, not
//! `quantity::centroid`), the term energies are fresh term objects from the
//! registry called on the current geometry.

use std::collections::BTreeMap;
use std::convert::Infallible;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use tessera_core::cell::Mechanics;
use tessera_core::energy::{EnergyContext, EnergyTerm};
use tessera_core::engine::{Engine, Outcome};
use tessera_core::fate::{FateContext, FateProbabilities, FateRule, FateSetup, ReferenceMeans};
use tessera_core::geometry::{CellGeometry, CellId, Vec2};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::quantity::Quantities;
use tessera_core::registry::Params;
use tessera_core::run::{run_from, RunSink, Sample};
use tessera_scenario::{attach_fate, load_str, Loaded, Overrides};

const TERMS: [&str; 3] = ["perimeter_elasticity", "adhesion", "pressure"];

/// 36 cells in a box, the area rule with frequent cycles: deaths and divisions
/// within a few thousand proposals.
fn scenario(observers: &str) -> String {
    format!(
        r#"Scenario(
    name: "quantities", seed: 21,
    boundary: (name: "box_walls", params: (width: 60.0, height: 60.0)),
    cell_types: {{ "epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0) }},
    initial: Random(count: 36, cell_type: "epithelial"),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    fate: (name: "area", params: (p: 0.3)),
    fate_cycle: (cycle: 100, transition: 10),
    observers: [{observers}],
    monte_carlo: (temperature: 10.0),
    stop: (max_iterations: 6000),
    output: (sample_every: 200),
)"#
    )
}

fn load(text: &str) -> Loaded {
    load_str(
        text,
        Path::new("quantities-test.ron"),
        Path::new("."),
        &Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn engine_and_observers(text: &str) -> (Engine, Vec<Box<dyn Observer>>) {
    let l = load(text);
    let mut e = Engine::new(l.setup).unwrap();
    attach_fate(&mut e, l.fate, l.fate_is_none, l.fate_cycle, l.reference_means).unwrap();
    (e, l.observers)
}

struct Rows(Vec<Vec<f64>>);

impl RunSink for Rows {
    type Error = Infallible;
    fn sample(&mut self, s: &Sample, observed: &[f64]) -> Result<(), Infallible> {
        self.0.push(s.values().iter().chain(observed).copied().collect());
        Ok(())
    }
}

fn run(text: &str) -> (Engine, Vec<Box<dyn Observer>>, Vec<Vec<f64>>) {
    let (mut e, mut obs) = engine_and_observers(text);
    let cfg = load(text).run_config;
    let mut rows = Rows(Vec::new());
    run_from(&mut e, &mut obs, &cfg, &mut rows, None).unwrap();
    (e, obs, rows.0)
}

/// The shoelace centroid over the polygon's vertices (the edges' start points, in order).
fn shoelace_centroid(g: &CellGeometry) -> Vec2 {
    let v: Vec<Vec2> = g.edges().map(|e| e.a).collect();
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..v.len() {
        let (p, q) = (v[k], v[(k + 1) % v.len()]);
        let c = p.x * q.y - q.x * p.y;
        a2 += c;
        cx += (p.x + q.x) * c;
        cy += (p.y + q.y) * c;
    }
    Vec2::new(cx / (3.0 * a2), cy / (3.0 * a2))
}

fn reference_terms() -> Vec<Box<dyn EnergyTerm>> {
    let reg = tessera_plugins::builtin_registry();
    TERMS
        .iter()
        .map(|n| {
            let entry = reg.energy(n).unwrap();
            (entry.factory)(&Params::defaults(&entry.info).unwrap()).unwrap()
        })
        .collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

/// Compare every maintained value with the slow references; returns the cells checked.
fn check_against_references(e: &Engine, terms: &[Box<dyn EnergyTerm>]) -> usize {
    let tess = e.tessellation();
    let max_id = *tess.ids().iter().max().unwrap() as usize;
    let mechanics: Vec<Mechanics> = (0..=max_id as CellId).map(|id| *e.mechanics(id)).collect();
    for &id in tess.ids() {
        let g = tess.geometry(id);
        let c = e.centroid(id).expect("centroids are maintained");
        let r = shoelace_centroid(g);
        assert!(
            close(c.x, r.x, 1e-12) && close(c.y, r.y, 1e-12),
            "cell {id}: centroid {c:?}, reference {r:?}"
        );
        let got = e.term_energies(id).expect("term energies are maintained");
        let ctx = EnergyContext::new(id, g, &mechanics, e.reference_area());
        assert_eq!(got.len(), terms.len());
        for (k, t) in terms.iter().enumerate() {
            let want = t.cell_energy(&ctx);
            assert!(
                close(got[k], want, 1e-12),
                "cell {id}, term {}: {} against {want}",
                TERMS[k],
                got[k]
            );
        }
        // The cached cell energy is their sum, bit for bit.
        assert_eq!(
            got.iter().sum::<f64>().to_bits(),
            e.cell_energy(id).to_bits(),
            "cell {id}"
        );
    }
    tess.len()
}

#[test]
fn nothing_optional_is_maintained_unless_declared() {
    let (e, obs, _) = run(&scenario(
        r#"(name: "population"), (name: "speed"), (name: "msd"), (name: "shape_statistics")"#,
    ));
    assert_eq!(e.maintained(), Quantities::GEOMETRY);
    let id = e.tessellation().ids()[0];
    assert_eq!(e.centroid(id), None);
    assert_eq!(e.term_energies(id), None);
    let ctx = ObserverContext::new(&e);
    assert_eq!(ctx.centroid(id), None);
    assert_eq!(ctx.term_energies(id), None);
    let n = e.quantity_counts();
    assert_eq!((n.centroids, n.term_energies), (0, 0));
    assert!(e.stats().accepted > 1000, "the run moved: {:?}", e.stats());
    assert!(obs.iter().all(|o| o.failure().is_none()));
}

#[test]
fn maintained_values_match_slow_references_through_moves_and_fate_events() {
    let (mut e, _) = engine_and_observers(&scenario(""));
    e.require(Quantities::CENTROID | Quantities::TERM_ENERGIES);
    assert!(e.maintained().contains(Quantities::OPTIONAL));
    let terms = reference_terms();
    check_against_references(&e, &terms);
    let (mut accepted, mut rejected) = (0, 0);
    for i in 1..=6000 {
        match e.step() {
            Outcome::Accepted => accepted += 1,
            _ => rejected += 1,
        }
        if i % 25 == 0 {
            check_against_references(&e, &terms);
        }
    }
    check_against_references(&e, &terms);
    let f = e.fate_counts().unwrap();
    assert!(f.deaths > 0 && f.divisions > 0, "fate events happened: {f:?}");
    assert!(
        accepted > 1000 && rejected > 300,
        "{accepted} accepted, {rejected} rejected"
    );
    let n = e.quantity_counts();
    assert!(n.centroids > 0 && n.term_energies > 0, "{n:?}");
    // A dead cell, and an id never used, have neither (and nothing panics).
    let ids = e.tessellation().ids();
    let dead = (0..).find(|id| !ids.contains(id)).unwrap();
    for id in [dead, CellId::MAX] {
        assert_eq!(e.centroid(id), None);
        assert_eq!(e.term_energies(id), None);
    }
}

#[test]
fn keeping_optional_quantities_does_not_change_the_trajectory() {
    let trajectory = |require: bool| {
        let (mut e, _) = engine_and_observers(&scenario(""));
        if require {
            e.require(Quantities::OPTIONAL);
        }
        let mut energies = Vec::new();
        for i in 0..6000 {
            e.step();
            if i % 100 == 0 {
                energies.push(e.total_energy().to_bits());
            }
        }
        let tess = e.tessellation();
        let pos: Vec<(CellId, u64, u64)> = tess
            .ids()
            .iter()
            .map(|&id| {
                let p = tess.position(id).unwrap();
                (id, p.x.to_bits(), p.y.to_bits())
            })
            .collect();
        (energies, pos, *e.stats(), e.fate_counts())
    };
    let plain = trajectory(false);
    assert_eq!(plain, trajectory(true));
    assert!(plain.3.unwrap().deaths > 0);
}

#[test]
fn energy_terms_columns_sum_to_the_total_energy() {
    let (e, obs, rows) = run(&scenario(r#"(name: "energy_terms")"#));
    assert_eq!(e.maintained(), Quantities::GEOMETRY | Quantities::TERM_ENERGIES);
    assert_eq!(
        obs[0].columns(),
        [
            "energy_perimeter_elasticity",
            "energy_adhesion",
            "energy_pressure"
        ]
    );
    assert!(rows.len() > 20);
    for row in &rows {
        let total = row[3]; // SAMPLE_COLUMNS[3] = "energy"
        let parts: f64 = row[7..10].iter().sum();
        assert!(
            close(parts, total, 1e-9),
            "{parts} against the running total {total}"
        );
        assert!(row[7..10].iter().all(|v| v.is_finite() && *v != 0.0), "{row:?}");
    }
    assert!(obs[0].failure().is_none());
}

#[test]
fn centroid_positions_are_maintained_for_the_displacement_observers() {
    let obs = r#"(name: "speed", params: (interval: 50, position: centroid)),
                 (name: "msd", params: (window_length: 2000, interval: 50, lags: 6, position: centroid))"#;
    let (e, obs, rows) = run(&scenario(obs));
    assert_eq!(e.maintained(), Quantities::GEOMETRY | Quantities::CENTROID);
    assert!(obs.iter().all(|o| o.failure().is_none()));
    // Speeds of centroids are finite and positive, and differ from those of generators.
    let (_, _, gen_rows) = run(&scenario(
        r#"(name: "speed", params: (interval: 50)), (name: "msd", params: (window_length: 2000, interval: 50, lags: 6))"#,
    ));
    let last = rows.last().unwrap()[7];
    assert!(last.is_finite() && last > 0.0, "{last}");
    assert_ne!(last.to_bits(), gen_rows.last().unwrap()[7].to_bits());
    // Same Markov chain either way.
    let energy = |r: &Vec<Vec<f64>>| r.iter().map(|x| x[3].to_bits()).collect::<Vec<_>>();
    assert_eq!(energy(&rows), energy(&gen_rows));
}

#[test]
fn a_centroid_observer_without_centroids_fails_instead_of_guessing() {
    let (e, _) = engine_and_observers(&scenario(""));
    let reg = tessera_plugins::builtin_registry();
    for name in ["msd", "speed"] {
        let entry = reg.observer(name).unwrap();
        let given: BTreeMap<String, &str> = [("position".to_string(), "centroid")].into();
        let mut o = (entry.factory)(&Params::resolve(&entry.info, &given).unwrap()).unwrap();
        assert_eq!(o.needs(), Quantities::CENTROID);
        let mut row = Vec::new();
        o.sample(&ObserverContext::new(&e), &mut row);
        let msg = o.failure().unwrap_or_else(|| panic!("{name}: no failure"));
        assert!(msg.contains("centroid"), "{msg}");
    }
    // energy_terms without term energies: NaN and a failure.
    let entry = reg.observer("energy_terms").unwrap();
    let mut o = (entry.factory)(&Params::default()).unwrap();
    o.prepare(&tessera_core::observer::RunDescription::new(
        &TERMS.map(String::from),
    ));
    let mut row = Vec::new();
    o.sample(&ObserverContext::new(&e), &mut row);
    assert_eq!(row.len(), 3);
    assert!(row.iter().all(|v| v.is_nan()));
    assert!(o.failure().unwrap().contains("per-term"));
}

#[test]
fn a_bad_position_lists_the_valid_ones() {
    for bad in ["2", "0.5", "-1", "1", "center"] {
        let text = scenario(&format!(r#"(name: "msd", params: (position: {bad}))"#));
        let err = match load_str(
            &text,
            Path::new("quantities-test.ron"),
            Path::new("."),
            &Overrides::default(),
            &tessera_plugins::builtin_registry(),
        ) {
            Ok(_) => panic!("position {bad} was accepted"),
            Err(e) => e.to_string(),
        };
        assert!(
            err.contains("observers[0].params.position")
                && err.contains("`msd.position` is a choice: write one of `generator`, `centroid`; got"),
            "position {bad}: {err}"
        );
    }
}

/// A fate rule that declares CENTROID and TERM_ENERGIES and counts the
/// contexts in which it got them.
struct Probe {
    with: Arc<AtomicUsize>,
    without: Arc<AtomicUsize>,
}

impl FateRule for Probe {
    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
        let ok =
            ctx.centroid.is_some_and(|c| c.x.is_finite()) && ctx.term_energies.is_some_and(|t| t.len() == 3);
        if ok { &self.with } else { &self.without }.fetch_add(1, Ordering::Relaxed);
        FateProbabilities {
            death: 0.0,
            division: 0.0,
        }
    }
    fn needs(&self) -> Quantities {
        Quantities::CENTROID | Quantities::TERM_ENERGIES
    }
}

#[test]
fn a_fate_rule_that_declares_quantities_gets_them() {
    let l = load(&scenario(""));
    let mut e = Engine::new(l.setup).unwrap();
    assert_eq!(
        e.maintained(),
        Quantities::GEOMETRY,
        "the energy terms read geometry only"
    );
    let (with, without) = (Arc::new(AtomicUsize::new(0)), Arc::new(AtomicUsize::new(0)));
    let means = ReferenceMeans::of(e.tessellation());
    e.set_fate(FateSetup {
        rule: Box::new(Probe {
            with: with.clone(),
            without: without.clone(),
        }),
        config: l.fate_cycle,
        means,
    })
    .unwrap();
    assert!(e.maintained().contains(Quantities::OPTIONAL));
    for _ in 0..3000 {
        e.step();
    }
    assert!(with.load(Ordering::Relaxed) > 36, "{with:?}");
    assert_eq!(without.load(Ordering::Relaxed), 0);
}

#[test]
fn a_restored_engine_recomputes_the_optional_quantities_bit_for_bit() {
    let (mut a, _) = engine_and_observers(&scenario(""));
    a.require(Quantities::OPTIONAL);
    for _ in 0..2500 {
        a.step();
    }
    let snap = tessera_core::checkpoint::Checkpoint {
        run: tessera_core::run::LoopState::default(),
        engine: a.snapshot().unwrap(),
        observers: Vec::new(),
        extra: Default::default(),
    };
    let bytes = snap.to_bytes().unwrap();
    let (mut b, _) = engine_and_observers(&scenario(""));
    // As `restore_checkpoint` does: the needs first, then the state.
    b.require(Quantities::OPTIONAL);
    b.restore(
        tessera_core::checkpoint::Checkpoint::from_bytes(&bytes)
            .unwrap()
            .engine,
    )
    .unwrap();
    let bits = |e: &Engine| -> Vec<u64> {
        e.tessellation()
            .ids()
            .iter()
            .flat_map(|&id| {
                let c = e.centroid(id).unwrap();
                let t = e.term_energies(id).unwrap();
                [c.x, c.y].into_iter().chain(t.iter().copied()).map(f64::to_bits)
            })
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    for _ in 0..500 {
        assert_eq!(a.step(), b.step());
    }
    assert_eq!(bits(&a), bits(&b));
}

/// What each built-in reads, stated here from the models (not from their
/// code): the polygon for the Eq. 1 terms, the geometric rules and the
/// observers of shapes, neighbours and areas; nothing for the rest.
#[test]
fn every_builtin_declares_what_it_reads() {
    use tessera_core::registry::PluginKind;
    let g = Quantities::GEOMETRY;
    let expected: BTreeMap<&str, Quantities> = [
        ("perimeter_elasticity", g),
        ("adhesion", g),
        ("pressure", g),
        ("none", Quantities::NONE),
        ("random", Quantities::NONE),
        ("area", g),
        ("perimeter", g),
        ("shape", g),
        ("clock", Quantities::NONE),
        ("box_walls", Quantities::NONE),
        ("compressing_wall", Quantities::NONE),
        ("channel", Quantities::NONE),
        ("shape_statistics", g),
        ("population", Quantities::NONE),
        ("speed", Quantities::NONE),
        ("msd", Quantities::NONE),
        ("compression", Quantities::NONE),
        ("channel_invasion", g),
        ("sorting", g),
        ("energy_terms", Quantities::TERM_ENERGIES),
    ]
    .into();
    let reg = tessera_plugins::builtin_registry();
    for (kind, info) in reg.all() {
        let params = Params::defaults(&info).unwrap();
        let needs = match kind {
            PluginKind::Energy => (reg.energy(info.name).unwrap().factory)(&params).unwrap().needs(),
            PluginKind::Fate => (reg.fate(info.name).unwrap().factory)(&params).unwrap().needs(),
            PluginKind::Boundary => (reg.boundary(info.name).unwrap().factory)(&params)
                .unwrap()
                .needs(),
            PluginKind::Observer => (reg.observer(info.name).unwrap().factory)(&params)
                .unwrap()
                .needs(),
        };
        let want = expected
            .get(info.name)
            .unwrap_or_else(|| panic!("{}: add it to this table", info.name));
        assert_eq!(needs, *want, "{} `{}`", kind.as_str(), info.name);
    }
}
