//! The readings the paper leaves open, each a named scenario option (book,
//! "The model", "Every open reading"): `reference_area` (R7), the fate
//! cycle's `clock` (R1) and `draw`, `reference_means: FromState` (R8).
//! Each is checked against a slow reference or a count that is known
//! exactly; the default of each is today's behaviour (the snapshot twins and
//! the other tests run with the defaults). The perimeter rule's `p0` (R3) is
//! tested with the rule (`plugins/src/fate/perimeter.rs`) and below only for
//! its scenario spelling.

use std::path::Path;
use std::sync::{Arc, Mutex};
use tessera_core::cell::Mechanics;
use tessera_core::engine::{Engine, FateStatus, MonteCarloConfig, MoveScheme};
use tessera_core::fate::{FateContext, FateProbabilities, FateRule, ReferenceMeans};
use tessera_core::state::TissueState;
use tessera_scenario::{attach_fate, load_str, Loaded, MeansSpec, Overrides};

/// A scenario of 36 cells from `initial` in a 60 × 60 µm box (or the
/// compressing wall), with `extra` fields appended.
fn scenario(boundary: &str, energy: &str, fate: &str, extra: &str) -> String {
    format!(
        r#"Scenario(
    name: "readings", seed: 3,
    boundary: {boundary},
    cell_types: {{ "epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 2.0) }},
    initial: FromState(path: "a.state.json"),
    energy: {energy},
    fate: {fate},
    monte_carlo: (temperature: 10.0, scheme: Single),
    stop: (max_iterations: 1000),
    {extra}
)"#
    )
}

const BOX: &str = r#"(name: "box_walls", params: (width: 60, height: 60))"#;
const EQ1: &str = r#"[(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")]"#;

/// Writes `dir/<name>.state.json`: 36 cells in the 60 × 60 box after 2 000
/// single-cell steps from random placement with `seed`.
fn write_state(dir: &Path, name: &str, seed: u64) -> TissueState {
    let mc = MonteCarloConfig {
        temperature: 10.0,
        scheme: MoveScheme::Single,
        mean_step: 0.5,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    let mech = Mechanics {
        stiffness: 1.0,
        adhesion: 24.0,
        pressure: 1.0,
    };
    let mut engine = tessera_plugins::random_box_engine(36, 60.0, mech, mc, seed).unwrap();
    for _ in 0..2000 {
        engine.step();
    }
    let state = TissueState::from_engine(&engine);
    std::fs::write(
        dir.join(format!("{name}.state.json")),
        serde_json::to_string(&state).unwrap(),
    )
    .unwrap();
    state
}

fn load(text: &str, dir: &Path) -> Result<Loaded, String> {
    load_str(
        text,
        Path::new("readings.ron"),
        dir,
        &Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .map_err(|e| e.to_string())
}

fn engine_of(l: Loaded) -> Engine {
    let mut e = Engine::new(l.setup).unwrap();
    attach_fate(&mut e, l.fate, l.fate_is_none, l.fate_cycle, l.reference_means).unwrap();
    e
}

/// A rule that decides nothing and records the `A_0` it was shown.
struct SeesA0(Arc<Mutex<Vec<f64>>>);
impl FateRule for SeesA0 {
    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
        if let Ok(mut v) = self.0.lock() {
            v.push(ctx.reference_area);
        }
        FateProbabilities {
            death: 0.0,
            division: 0.0,
        }
    }
}

/// Slow reference of the pressure term alone: `−λ Σ log(A_i / A_0)`.
fn pressure_energy(e: &Engine, lambda: f64, a0: f64) -> f64 {
    let t = e.tessellation();
    t.ids()
        .iter()
        .map(|&id| -lambda * (t.geometry(id).area / a0).ln())
        .sum()
}

/// R7: under `Fixed` the pressure term and the area rule's `X_0` read the
/// `A_0` of the initial state, 3 600 µm² / 36 = 100 µm², through a
/// compression of a third of the box; under `TracksDomain` (the default)
/// both read domain area / N. The running energy is the slow reference's.
#[test]
fn reference_area_fixed_or_tracking_the_domain() {
    let tmp = tempfile::tempdir().unwrap();
    write_state(tmp.path(), "a", 7);
    let wall = r#"(name: "compressing_wall", params: (width: 60, height: 60, rate: 20, max_strain: 0.5))"#;
    for (field, fixed) in [
        ("", false),
        ("reference_area: TracksDomain,", false),
        ("reference_area: Fixed,", true),
    ] {
        let l = load(
            &scenario(
                wall,
                r#"[(name: "pressure")]"#,
                r#"(name: "random", params: (p: 0))"#,
                field,
            ),
            tmp.path(),
        )
        .unwrap();
        let cycle = l.fate_cycle;
        let mut e = Engine::new(l.setup).unwrap();
        let seen = Arc::new(Mutex::new(Vec::new()));
        attach_fate(
            &mut e,
            Box::new(SeesA0(seen.clone())),
            false,
            cycle,
            MeansSpec::FromInitial,
        )
        .unwrap();
        assert_eq!(e.reference_area(), 100.0);
        while e.stats().accepted < 1000 {
            e.step();
        }
        // 1 000 acceptances at 20 nm: the wall moved 20 µm, give or take
        // its last step (the move after the 1 000th acceptance may be due
        // at the next proposal): 0.02 µm × 60 µm = 1.2 µm².
        let domain = e.domain().area();
        assert!((domain - 40.0 * 60.0).abs() <= 1.2 + 1e-6, "domain {domain}");
        let a0 = if fixed { 100.0 } else { domain / 36.0 };
        assert!(
            (e.reference_area() - a0).abs() < 1e-9,
            "{field}: A_0 {}",
            e.reference_area()
        );
        let reference = pressure_energy(&e, 2.0, a0);
        assert!(
            ((e.total_energy() - reference) / reference).abs() < 1e-9,
            "{field}: running {} vs reference {reference}",
            e.total_energy()
        );
        let fresh = e.recompute_total_energy_from_scratch().unwrap();
        assert!(
            ((fresh - reference) / reference).abs() < 1e-9,
            "{field}: fresh {fresh}"
        );
        // The rule saw the same A_0 as the pressure term at every cycle
        // (default cycle 100 acceptances, so 10 cycles of 36 cells).
        let seen = seen.lock().unwrap().clone();
        assert_eq!(seen.len(), 360);
        if fixed {
            assert!(seen.iter().all(|&v| v == 100.0), "{seen:?}");
        } else {
            assert!(seen.windows(2).all(|w| w[1] <= w[0]) && seen[359] < 100.0);
            assert!((seen[359] - a0).abs() < 1e-9);
        }
    }
}

/// R1: with `clock: Proposals` a fate cycle comes every `cycle` proposals,
/// accepted or not, and a transition lasts `transition` proposals; birth
/// times stay in acceptances. With `Acceptances` (the default) the cycles
/// follow the accepted configurations.
#[test]
fn fate_clock_counts_proposals_or_acceptances() {
    let tmp = tempfile::tempdir().unwrap();
    write_state(tmp.path(), "a", 7);
    let fate = r#"(name: "random", params: (p: 0.05))"#;
    let cycle = "fate_cycle: (cycle: 10, transition: 7, population_min: 0.0, population_max: 10.0, clock: Proposals),";
    let mut e = engine_of(load(&scenario(BOX, EQ1, fate, cycle), tmp.path()).unwrap());
    let mut saw_dying = false;
    for k in 1..=1000u64 {
        e.step();
        if k % 10 == 0 {
            for &id in e.tessellation().ids() {
                if let FateStatus::Dying { ends } | FateStatus::Dividing { ends } = e.fate_status(id) {
                    // Marked at this proposal, ending 7 proposals later.
                    assert_eq!(ends, k + 7);
                    saw_dying = true;
                }
            }
        }
    }
    assert!(saw_dying);
    let counts = e.fate_counts().unwrap();
    assert_eq!(counts.cycles, 100);
    assert!(e.stats().accepted < 1000, "some proposals were rejected");
    assert!(counts.divisions > 0);
    let accepted = e.stats().accepted;
    assert!(e
        .tessellation()
        .ids()
        .iter()
        .all(|&id| e.cell(id).birth <= accepted));

    let cycle = cycle.replace("clock: Proposals", "clock: Acceptances");
    let mut e = engine_of(load(&scenario(BOX, EQ1, fate, &cycle), tmp.path()).unwrap());
    for _ in 0..1000 {
        e.step();
    }
    assert_eq!(e.fate_counts().unwrap().cycles, e.stats().accepted / 10);
}

/// The draw: with the random rule at p = ½, `Exclusive` marks every cell at
/// the first cycle (death if u < ½, division otherwise), `Sequential` (the
/// default) about three quarters of them (division only when death was not
/// drawn: ½ · ½).
#[test]
fn exclusive_draw_gives_each_event_its_own_probability() {
    let tmp = tempfile::tempdir().unwrap();
    write_state(tmp.path(), "a", 7);
    let fate = r#"(name: "random", params: (p: 0.5))"#;
    let marked = |draw: &str| {
        let cycle = format!(
            "fate_cycle: (cycle: 100, transition: 0, population_min: 0.0, population_max: 10.0{draw}),"
        );
        let mut e = engine_of(load(&scenario(BOX, EQ1, fate, &cycle), tmp.path()).unwrap());
        while e.stats().accepted < 100 {
            e.step();
        }
        let c = e.fate_counts().unwrap();
        assert_eq!(c.cycles, 1);
        c.deaths + c.divisions + c.failed_divisions
    };
    assert_eq!(marked(", draw: Exclusive"), 36);
    let sequential = marked("");
    assert_eq!(sequential, marked(", draw: Sequential"));
    // Binomial(36, 3/4): mean 27, sd 2.6; 36 has probability 3 × 10⁻⁵.
    assert!((18..36).contains(&sequential), "{sequential}");
}

/// R8: `FromState` gives the means of the state's real cells — exactly those
/// `FromInitial` computes for a run that starts from that state, and within
/// rounding those of the state file's own (informative) areas and
/// perimeters, whatever state the run itself starts from.
#[test]
fn reference_means_from_a_state_file() {
    let tmp = tempfile::tempdir().unwrap();
    let a = write_state(tmp.path(), "a", 7);
    write_state(tmp.path(), "b", 8);
    let fate = r#"(name: "area")"#;
    let from_initial = engine_of(load(&scenario(BOX, EQ1, fate, ""), tmp.path()).unwrap());
    let expected = ReferenceMeans::of(from_initial.tessellation());
    let text = scenario(
        BOX,
        EQ1,
        fate,
        r#"reference_means: FromState(path: "a.state.json"),"#,
    )
    .replace(
        r#"initial: FromState(path: "a.state.json")"#,
        r#"initial: FromState(path: "b.state.json")"#,
    );
    let l = load(&text, tmp.path()).unwrap();
    assert_eq!(
        l.reference_means,
        MeansSpec::Values {
            area: expected.area,
            perimeter: expected.perimeter,
            shape: expected.shape,
        }
    );
    // The resolved scenario names the file absolutely, so it reruns anywhere.
    let absolute = std::fs::canonicalize(tmp.path().join("a.state.json")).unwrap();
    assert_eq!(
        l.resolved.reference_means,
        MeansSpec::FromState {
            path: absolute.display().to_string()
        }
    );
    // The slow reference: the state file's own numbers.
    let n = a.cells.len() as f64;
    let area = a.cells.iter().map(|c| c.area).sum::<f64>() / n;
    let perimeter = a.cells.iter().map(|c| c.perimeter).sum::<f64>() / n;
    let shape = a.cells.iter().map(|c| c.perimeter / c.area.sqrt()).sum::<f64>() / n;
    for (ours, reference) in [
        (expected.area, area),
        (expected.perimeter, perimeter),
        (expected.shape, shape),
    ] {
        assert!(
            ((ours - reference) / reference).abs() < 1e-12,
            "{ours} vs {reference}"
        );
    }
    // A FromState that was not resolved is refused, not silently read.
    let mut e = Engine::new(load(&scenario(BOX, EQ1, fate, ""), tmp.path()).unwrap().setup).unwrap();
    let rule = tessera_plugins::fate::random::RandomFate::new(0.01);
    let unresolved = MeansSpec::FromState {
        path: "a.state.json".into(),
    };
    assert!(attach_fate(&mut e, Box::new(rule), false, Default::default(), unresolved).is_err());
}

/// Bad input: a missing state file for `FromState`, and misspelt choices,
/// are reported at once with the valid names.
#[test]
fn misspelt_readings_list_the_valid_names() {
    let tmp = tempfile::tempdir().unwrap();
    write_state(tmp.path(), "a", 7);
    let err = load(
        &scenario(
            BOX,
            EQ1,
            r#"(name: "area")"#,
            r#"reference_means: FromState(path: "missing.json"),"#,
        ),
        tmp.path(),
    )
    .unwrap_err();
    assert!(
        err.contains("reference_means.FromState.path") && err.contains("missing.json"),
        "{err}"
    );
    for (extra, names) in [
        ("reference_area: Tracking,", ["TracksDomain", "Fixed"]),
        ("fate_cycle: (clock: Iterations),", ["Acceptances", "Proposals"]),
        ("fate_cycle: (draw: Both),", ["Sequential", "Exclusive"]),
    ] {
        let err = load(&scenario(BOX, EQ1, r#"(name: "area")"#, extra), tmp.path()).unwrap_err();
        assert!(names.iter().all(|n| err.contains(n)), "{extra}: {err}");
    }
    let err = load(
        &scenario(BOX, EQ1, r#"(name: "perimeter", params: (p0: mean))"#, ""),
        tmp.path(),
    )
    .unwrap_err();
    assert!(err.contains("own_circle") && err.contains("mean_circle"), "{err}");
    let l = load(
        &scenario(BOX, EQ1, r#"(name: "perimeter", params: (p0: mean_circle))"#, ""),
        tmp.path(),
    )
    .unwrap();
    assert_eq!(l.resolved.fate.params.0["p0"].name(), Some("mean_circle"));
}

/// R1, protection: under `clock: Proposals` a daughter's protection is
/// counted in proposals like the transitions, and what files and plugins are
/// told (`Engine::is_protected`, the state file's `protected`) reads the
/// same clock. With acceptances (a third of the proposals here) a daughter
/// would wrongly look protected for about three times as long.
#[test]
fn protection_follows_the_fate_clock() {
    let tmp = tempfile::tempdir().unwrap();
    write_state(tmp.path(), "a", 7);
    let fate = r#"(name: "random", params: (p: 0.05))"#;
    let cycle = "fate_cycle: (cycle: 10, transition: 7, protect_cycles: 3, population_min: 0.0, population_max: 10.0, clock: Proposals),";
    let mut e = engine_of(load(&scenario(BOX, EQ1, fate, cycle), tmp.path()).unwrap());
    let mut checked = 0;
    for _ in 0..1000u64 {
        e.step();
        let now = e.stats().proposals;
        assert_eq!(e.fate_clock_now(), now);
        let state = TissueState::from_engine(&e);
        for (c, &id) in state.cells.iter().zip(e.tessellation().ids()) {
            let until = e.protected_until(id);
            assert_eq!(e.is_protected(id), now < until, "cell {id} at proposal {now}");
            assert_eq!(c.id, id);
            if e.is_protected(id) {
                // Born at a division ending on this clock: protection is 3 cycles of 10 proposals.
                assert!(until <= now + 30, "cell {id}: protected until {until} at {now}");
                if e.fate_status(id) == FateStatus::Normal {
                    assert_eq!(c.fate_ends, Some(until), "cell {id} at proposal {now}");
                    checked += 1;
                }
            } else if e.fate_status(id) == FateStatus::Normal {
                // Counted in acceptances, a recent daughter would still look protected.
                assert_eq!(
                    c.fate_ends, None,
                    "cell {id} at proposal {now}: no longer protected"
                );
            }
        }
    }
    assert!(checked > 0, "some daughter was protected during the run");
}
