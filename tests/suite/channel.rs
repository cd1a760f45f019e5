//! The channel set-up (paper, "Expansion Configuration"): the box-with-channel
//! domain, phantom cells filling it, their exemption from the fate cycle, the
//! invasion observer and the pictures.

use std::path::Path;
use tessera_core::cell::Mechanics;
use tessera_core::engine::{Engine, MonteCarloConfig, MoveScheme};
use tessera_core::observer::ObserverContext;
use tessera_core::state::TissueState;
use tessera_plugins::observer::channel_invasion;
use tessera_scenario::{attach_fate, load_str, Loaded, Overrides};

/// Box 60 × 60 µm; channel 20 µm wide (1/3 of 60), 30 µm long: 600 µm² beyond x = 60.
const CHANNEL_AREA: f64 = 20.0 * 30.0;
const BOX_AREA: f64 = 60.0 * 60.0;

/// A 36-cell state in the 60 × 60 box, written to `dir/box.state.json`.
fn write_box_state(dir: &Path) {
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
    let mut engine = tessera_plugins::random_box_engine(36, 60.0, mech, mc, 7).unwrap();
    for _ in 0..2000 {
        engine.step();
    }
    let state = TissueState::from_engine(&engine);
    std::fs::write(dir.join("box.state.json"), serde_json::to_string(&state).unwrap()).unwrap();
}

fn scenario(fate: &str, initial: &str, observers: &str) -> String {
    format!(
        r#"Scenario(
    name: "tiny_channel", seed: 5,
    boundary: (name: "channel", params: (width: 60, height: 60, width_fraction: 0.3333333333333333, length: 30)),
    cell_types: {{
        "epithelial": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0),
        "phantom": (stiffness: 0.0, adhesion: 0.0, pressure: -1.0, phantom: true),
    }},
    initial: {initial},
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    fate: {fate},
    fate_cycle: (cycle: 50, transition: 10, protect_cycles: 0),
    observers: {observers},
    monte_carlo: (temperature: 10.0, scheme: Single),
    stop: (max_iterations: 3000),
    output: (sample_every: 500, pictures: true),
)"#
    )
}

const FILLED: &str = r#"FromState(path: "box.state.json", phantoms: (cell_type: "phantom"))"#;

fn load(text: &str, dir: &Path) -> Loaded {
    load_str(
        text,
        Path::new("tiny.ron"),
        dir,
        &Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn build(l: Loaded) -> Engine {
    let mut e = Engine::new(l.setup).unwrap();
    attach_fate(&mut e, l.fate, l.fate_is_none, l.fate_cycle, l.reference_means).unwrap();
    e
}

#[test]
fn the_tessellation_clips_to_the_box_with_its_channel() {
    let tmp = tempfile::tempdir().unwrap();
    write_box_state(tmp.path());
    let e = build(load(&scenario(r#"(name: "none")"#, FILLED, "[]"), tmp.path()));
    let tess = e.tessellation();
    let total: f64 = tess.ids().iter().map(|&id| tess.geometry(id).area).sum();
    // The cells partition the domain: box plus channel (hand-computed).
    assert!((total - (BOX_AREA + CHANNEL_AREA)).abs() < 1e-6, "{total}");
    // Some cell edge lies on the channel's far wall x = 90.
    let far = tess
        .ids()
        .iter()
        .flat_map(|&id| tess.geometry(id).edges())
        .any(|edge| (edge.a.x - 90.0).abs() < 1e-9 && (edge.b.x - 90.0).abs() < 1e-9);
    assert!(far, "no cell reaches the channel's end wall");
}

#[test]
fn phantoms_fill_the_channel_at_the_state_density_and_are_not_counted() {
    let tmp = tempfile::tempdir().unwrap();
    write_box_state(tmp.path());
    let l = load(&scenario(r#"(name: "none")"#, FILLED, "[]"), tmp.path());
    let phantom = l.setup.cell_types.iter().position(|t| t.phantom).unwrap() as u16;
    let (ph, real): (Vec<_>, Vec<_>) = l.setup.cells.iter().partition(|(r, _)| r.cell_type == phantom);
    // 36 cells in 3600 µm² → 0.01 /µm² × 600 µm² = 6 phantoms, all in the channel.
    assert_eq!((real.len(), ph.len()), (36, 6));
    for (_, p) in &ph {
        assert!(p.x > 60.0 && p.x < 90.0 && p.y > 20.0 && p.y < 40.0, "{p:?}");
    }
    let ids: std::collections::BTreeSet<u32> = l.setup.cells.iter().map(|(r, _)| r.id).collect();
    assert_eq!(ids.len(), 42, "ids are unique");
    let e = build(l);
    assert_eq!(e.real_population(), 36);
    // A_0 counts every cell: (3600 + 600) / 42 µm².
    assert!((e.reference_area() - 4200.0 / 42.0).abs() < 1e-9);
}

#[test]
fn phantoms_never_die_or_divide() {
    let tmp = tempfile::tempdir().unwrap();
    write_box_state(tmp.path());
    // p = 0.2 per cycle of 50 acceptances: real cells have events every few cycles.
    let l = load(
        &scenario(r#"(name: "random", params: (p: 0.2))"#, FILLED, "[]"),
        tmp.path(),
    );
    let mut e = build(l);
    let phantoms = |e: &Engine| -> Vec<u32> {
        let t = e.tessellation();
        t.ids().iter().copied().filter(|&id| e.is_phantom(id)).collect()
    };
    let before = phantoms(&e);
    assert_eq!(before.len(), 6);
    while e.stats().accepted < 1500 && e.stats().proposals < 20_000 {
        e.step();
        for &id in &before {
            assert_eq!(e.fate_status(id), tessera_core::engine::FateStatus::Normal);
        }
    }
    let c = e.fate_counts().unwrap();
    assert!(c.cycles >= 20, "{c:?}");
    assert!(c.deaths + c.divisions > 5, "real cells must turn over: {c:?}");
    assert_eq!(phantoms(&e), before, "the phantom set changed");
}

#[test]
fn invasion_is_measured_beyond_the_mouth() {
    let tmp = tempfile::tempdir().unwrap();
    write_box_state(tmp.path());
    // Without phantoms: 42 real cells at random in the whole domain; the
    // channel is entirely real tissue.
    let text = scenario(
        r#"(name: "none")"#,
        r#"Random(count: 42, cell_type: "epithelial")"#,
        "[]",
    );
    let e = build(load(&text, tmp.path()));
    let m = channel_invasion::measure(&ObserverContext::new(&e), 60.0);
    assert!((m.invaded_area - CHANNEL_AREA).abs() < 1e-6, "{m:?}");
    let t = e.tessellation();
    let xs: Vec<f64> = t.ids().iter().map(|&id| t.position(id).unwrap().x).collect();
    let lead = xs.iter().fold(0.0f64, |a, &x| a.max(x - 60.0));
    assert!(
        lead > 0.0 && (m.lead_distance - lead).abs() < 1e-12,
        "{m:?} vs {lead}"
    );
    assert_eq!(m.invading_cells, xs.iter().filter(|&&x| x > 60.0).count());

    // With the channel filled with phantoms: no real generator is beyond the
    // mouth, and the real area there is what the phantoms leave of 600 µm².
    let e = build(load(&scenario(r#"(name: "none")"#, FILLED, "[]"), tmp.path()));
    let m = channel_invasion::measure(&ObserverContext::new(&e), 60.0);
    assert_eq!((m.lead_distance, m.invading_cells), (0.0, 0));
    let t = e.tessellation();
    let phantom_area: f64 = t
        .ids()
        .iter()
        .filter(|&&id| e.is_phantom(id))
        .map(|&id| channel_invasion::area_beyond(t.geometry(id), 60.0))
        .sum();
    assert!(phantom_area > 0.5 * CHANNEL_AREA, "{phantom_area}");
    assert!(
        (m.invaded_area + phantom_area - CHANNEL_AREA).abs() < 1e-6,
        "{m:?}"
    );
}

#[test]
fn a_channel_run_writes_invasion_columns_and_dark_phantoms() {
    let tmp = tempfile::tempdir().unwrap();
    write_box_state(tmp.path());
    let text = scenario(
        r#"(name: "random", params: (p: 0.05))"#,
        FILLED,
        r#"[(name: "population"), (name: "channel_invasion", params: (mouth_x: 60))]"#,
    );
    let dir = tmp.path().join("run");
    tessera_runner::run(load(&text, tmp.path()), &dir, false, |_| true).unwrap();
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in ["lead_distance", "invaded_area", "invading_cells", "n_cells_rel"] {
        assert!(header.split(',').any(|c| c == col), "{col} missing in {header}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let inv = &json["observers"]["channel_invasion"];
    let area = inv["final_invaded_area"].as_f64().unwrap();
    assert!((0.0..=CHANNEL_AREA + 1e-6).contains(&area), "{inv}");
    assert!(inv["max_lead_distance"].as_f64().unwrap() >= inv["final_lead_distance"].as_f64().unwrap());
    // N_start counts the 36 real cells only.
    assert_eq!(json["observers"]["population"]["n_start"].as_f64(), Some(36.0));
    // The initial picture fills exactly the 6 phantom polygons with the phantom colour.
    let svg = std::fs::read_to_string(dir.join("initial.svg")).unwrap();
    let dark = format!("fill=\"{}\"/>", tessera_report::tissue::PHANTOM_FILL);
    let polys = svg
        .lines()
        .filter(|l| l.starts_with("<polygon") && l.ends_with(&dark))
        .count();
    assert_eq!(polys, 6);
}

#[test]
fn bad_channel_and_initial_options_are_all_reported() {
    let tmp = tempfile::tempdir().unwrap();
    write_box_state(tmp.path());
    let text = scenario(
        r#"(name: "none")"#,
        r#"FromState(path: "box.state.json", types: Mixed(first: "stif", second: "epithelial", fraction: 1.5), phantoms: (cell_type: "ghost"))"#,
        "[]",
    )
    .replace("width_fraction: 0.3333333333333333", "width_fraction: 1.2");
    let err = load_str(
        &text,
        Path::new("tiny.ron"),
        tmp.path(),
        &Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .unwrap_err();
    let msg = err.to_string();
    for needle in [
        "boundary.params.width_fraction",
        "initial.types.first",
        "`stif` is not defined; defined types: epithelial, phantom",
        "initial.types.fraction",
        "must be in [0, 1], got 1.5",
        "initial.phantoms.cell_type",
        "`ghost` is not defined",
    ] {
        assert!(msg.contains(needle), "`{needle}` missing in:\n{msg}");
    }
}
