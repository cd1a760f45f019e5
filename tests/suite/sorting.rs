//! Two cell types (paper, "De-Mixing and Mixing Between Different Cell
//! Types"): the mixed and segregated initial states derived from the shipped
//! equilibrated state, the segregation parameter and interface length on
//! hand-built lattices, and the sorting observer in a run.

use std::path::Path;
use tessera_core::geometry::{Polygon, Tessellation, Vec2};
use tessera_plugins::observer::sorting::{mixing, Mixing};
use tessera_scenario::{load_str, Loaded, Overrides};

fn scenario(types: &str, observers: &str, stop: &str) -> String {
    format!(
        r#"Scenario(
    name: "two_types", seed: 11,
    boundary: (name: "box_walls", params: (width: 300.0, height: 300.0)),
    cell_types: {{
        "stiff": (stiffness: 1.0, adhesion: 24.0, pressure: 1.0),
        "soft": (stiffness: 0.5, adhesion: 24.0, pressure: 1.0),
    }},
    initial: FromState(path: "states/equilibrated.state.json", types: {types}),
    energy: [(name: "perimeter_elasticity"), (name: "adhesion"), (name: "pressure")],
    observers: {observers},
    monte_carlo: (temperature: 10.0),
    stop: {stop},
    output: (sample_every: 100, pictures: false),
)"#
    )
}

fn load(text: &str) -> Loaded {
    load_str(
        text,
        Path::new("two.ron"),
        Path::new("scenarios"),
        &Overrides::default(),
        &tessera_plugins::builtin_registry(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn type_index(l: &Loaded, name: &str) -> u16 {
    l.setup.cell_types.iter().position(|t| t.name == name).unwrap() as u16
}

#[test]
fn mixed_initial_state_is_half_and_half_and_random() {
    let l = load(&scenario(
        r#"Mixed(first: "stiff", second: "soft", fraction: 0.5)"#,
        "[]",
        "(max_iterations: 1)",
    ));
    let stiff = type_index(&l, "stiff");
    let n_stiff = l.setup.cells.iter().filter(|(r, _)| r.cell_type == stiff).count();
    assert_eq!((l.setup.cells.len(), n_stiff), (900, 450));
    // Positions are the state's: the mixture is a re-typing, not a re-placement.
    let state = tessera_scenario::read_state(Path::new("scenarios/states/equilibrated.state.json")).unwrap();
    for ((_, p), c) in l.setup.cells.iter().zip(&state.cells) {
        assert_eq!((p.x, p.y), (c.x, c.y));
    }
    // Neither half of the box is dominated by one type: the stiff fraction
    // among the left-half cells is binomial-like, sd ≈ √(0.25/450) ≈ 0.024;
    // 0.1 is four sd.
    let left: Vec<_> = l.setup.cells.iter().filter(|(_, p)| p.x < 150.0).collect();
    let frac = left.iter().filter(|(r, _)| r.cell_type == stiff).count() as f64 / left.len() as f64;
    assert!((frac - 0.5).abs() < 0.1, "{frac}");
    // Same seed, same state; another seed, another mixture.
    let again = load(&scenario(
        r#"Mixed(first: "stiff", second: "soft", fraction: 0.5)"#,
        "[]",
        "(max_iterations: 1)",
    ));
    assert_eq!(again.setup.cells, l.setup.cells);
    let other = load(
        &scenario(
            r#"Mixed(first: "stiff", second: "soft", fraction: 0.5)"#,
            "[]",
            "(max_iterations: 1)",
        )
        .replace("seed: 11", "seed: 12"),
    );
    assert_ne!(other.setup.cells, l.setup.cells);
}

#[test]
fn segregated_initial_state_puts_every_stiff_cell_left_of_every_soft_cell() {
    let l = load(&scenario(
        r#"Segregated(first: "stiff", second: "soft", fraction: 0.5)"#,
        "[]",
        "(max_iterations: 1)",
    ));
    let stiff = type_index(&l, "stiff");
    let (s, o): (Vec<_>, Vec<_>) = l.setup.cells.iter().partition(|(r, _)| r.cell_type == stiff);
    assert_eq!((s.len(), o.len()), (450, 450));
    let max_stiff = s.iter().map(|(_, p)| p.x).fold(f64::MIN, f64::max);
    let min_soft = o.iter().map(|(_, p)| p.x).fold(f64::MAX, f64::min);
    assert!(max_stiff <= min_soft, "{max_stiff} > {min_soft}");
    assert!(
        (max_stiff - 150.0).abs() < 10.0,
        "the split is near the middle: {max_stiff}"
    );
}

/// An `n × n` square lattice of spacing 10 µm, types from `kind(i, j)`.
fn lattice(n: usize, kind: impl Fn(usize, usize) -> usize) -> Mixing {
    let side = 10.0 * n as f64;
    let domain = Polygon::rectangle(0.0, 0.0, side, side).unwrap();
    let mut gens = Vec::new();
    let mut types = Vec::new();
    for i in 0..n {
        for j in 0..n {
            gens.push((
                (i * n + j) as u32,
                Vec2::new(5.0 + 10.0 * i as f64, 5.0 + 10.0 * j as f64),
            ));
            types.push(kind(i, j));
        }
    }
    let tess = Tessellation::new(domain, &gens).unwrap();
    mixing(&tess, |id| Some(types[id as usize]))
}

#[test]
fn segregation_of_hand_built_lattices() {
    let n = 10;
    // Square lattice: 2 n (n − 1) = 180 neighbour pairs (diagonal corners are points, not edges).
    let checker = lattice(n, |i, j| (i + j) % 2);
    assert_eq!((checker.pairs, checker.unlike), (180, 180));
    // Every pair unlike, x = ½: S = 1 / (2 · ½ · ½) = 2; interface = 180 edges × 10 µm.
    assert!((checker.segregation() - 2.0).abs() < 1e-12);
    assert!((checker.interface_length - 1800.0).abs() < 1e-6);

    // Two halves: only the n = 10 pairs across the middle are unlike:
    // f = 10/180, S = f / ½ = 1/9, interface = 10 × 10 µm.
    let halves = lattice(n, |i, _| usize::from(i >= n / 2));
    assert_eq!((halves.pairs, halves.unlike), (180, 10));
    assert!((halves.segregation() - 1.0 / 9.0).abs() < 1e-12);
    assert!((halves.interface_length - 100.0).abs() < 1e-6);

    // Stripes one column wide: horizontal pairs unlike, vertical like: S = 1.
    let stripes = lattice(n, |i, _| i % 2);
    assert!((stripes.segregation() - 1.0).abs() < 1e-12);

    // One type: no mixture to compare with.
    assert!(lattice(4, |_, _| 0).segregation().is_nan());

    // Random types (fixed seed) on a 30 × 30 lattice: S ≈ 1. Over 1740
    // pairs, f_unlike has sd ≈ √(0.25/1740) ≈ 0.012 (pairs sharing a cell are
    // correlated, so say 0.02): 0.08 is four sd.
    use rand::RngExt;
    let mut rng = tessera_core::rng_from_seed(3);
    let random: Vec<usize> = (0..900).map(|_| usize::from(rng.random::<f64>() < 0.5)).collect();
    let m = lattice(30, |i, j| random[i * 30 + j]);
    assert!((m.segregation() - 1.0).abs() < 0.08, "{}", m.segregation());
    // The normalisation uses the actual fractions, 1 − Σ x².
    let x = m.counts[0] as f64 / 900.0;
    assert!((m.random_unlike_fraction() - 2.0 * x * (1.0 - x)).abs() < 1e-12);
}

/// A 300-acceptance run of a segregated stiff/soft tissue with the
/// `sorting` observer at speed interval `interval`, a row every
/// `sample_every` proposals; its directory (kept while the guard lives).
fn segregated_run(interval: u64, sample_every: u64) -> (tempfile::TempDir, std::path::PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let text = scenario(
        r#"Segregated(first: "stiff", second: "soft", fraction: 0.5)"#,
        &format!(r#"[(name: "sorting", params: (interval: {interval}))]"#),
        "(max_iterations: 100000, max_acceptances: Some(300))",
    )
    .replace("sample_every: 100", &format!("sample_every: {sample_every}"));
    assert!(text.contains(&format!("sample_every: {sample_every},")), "{text}");
    tessera_runner::run(load(&text), &dir, false, |_| true).unwrap();
    (tmp, dir)
}

#[test]
fn a_two_type_run_writes_sorting_columns_and_per_type_summaries() {
    let (_tmp, dir) = segregated_run(50, 100);
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // Segregated start: far below a random mixture; the stiff:soft ratio is 1.
    assert!(first[col("segregation")] < 0.2, "{}", first[col("segregation")]);
    assert_eq!(first[col("type_ratio")], 1.0);
    // The split line is about 300 µm long (the box height) and cells are ~10 µm wide.
    let l0 = first[col("interface_length")];
    assert!((250.0..600.0).contains(&l0), "{l0}");
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(last[col("speed_type0")] > 0.0 && last[col("speed_type1")] > 0.0);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let s = &json["observers"]["sorting"];
    assert_eq!(s["count.stiff"].as_f64(), Some(450.0));
    assert_eq!(s["count.soft"].as_f64(), Some(450.0));
    assert!(s["speed.soft"].as_f64().unwrap() > 0.0, "{s}");
    assert!(s["speed.stiff"].as_f64().unwrap() > 0.0, "{s}");
}

/// `speed_late.<type>` is the mean over the later half of the speed
/// intervals. With a row after every proposal, the timeseries'
/// `speed_type<t>` changes exactly when an interval closes, so its runs of
/// equal values list the intervals: an independent way to the same mean.
#[test]
fn the_late_speeds_are_the_mean_of_the_later_half_of_the_intervals() {
    let (_tmp, dir) = segregated_run(20, 1);
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (c0, c1) = (col("speed_type0"), col("speed_type1"));
    let mut speeds: Vec<[f64; 2]> = Vec::new();
    for l in lines {
        let r: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
        let pair = [r[c0], r[c1]];
        if pair[0].is_finite() && speeds.last() != Some(&pair) {
            speeds.push(pair);
        }
    }
    // 300 acceptances in intervals of 20: 15 intervals; the later half of
    // n intervals is the last n − ⌊n/2⌋.
    assert_eq!(speeds.len(), 15, "intervals");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let s = &json["observers"]["sorting"];
    // Type-table order is by name: soft (0), stiff (1).
    let late = &speeds[speeds.len() / 2..];
    for (t, name) in [(0, "soft"), (1, "stiff")] {
        let want = late.iter().map(|r| r[t]).sum::<f64>() / late.len() as f64;
        let got = s[format!("speed_late.{name}")].as_f64().unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "{name}: {got} against {want}");
        let all = s[format!("speed.{name}")].as_f64().unwrap();
        assert_ne!(got, all, "the later half is not the whole run");
    }
}
