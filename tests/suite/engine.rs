//! Engine-level tests: incremental energy bookkeeping and the stationary
//! distribution of the Metropolis sampler.

use tessera_core::cell::Mechanics;
use tessera_core::energy::{EnergyContext, EnergyTerm};
use tessera_core::engine::{CollectiveCount, Engine, MonteCarloConfig, MoveScheme, Outcome, PickOrder};
use tessera_core::geometry::{clip_cell, CellGeometry, Polygon, TessellationKind, Vec2};

fn eq1() -> Vec<Box<dyn EnergyTerm>> {
    tessera_plugins::energy::eq1()
}

fn engine(n: usize, side: f64, mech: Mechanics, mc: MonteCarloConfig, seed: u64) -> Engine {
    tessera_plugins::random_box_engine(n, side, mech, mc, seed).unwrap()
}

fn mc(scheme: MoveScheme, temperature: f64, mean_step: f64) -> MonteCarloConfig {
    MonteCarloConfig {
        temperature,
        scheme,
        mean_step,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    }
}

const MECH: Mechanics = Mechanics {
    stiffness: 1.0,
    adhesion: 15.0,
    pressure: 10.0,
};

/// After 10^5 proposals the running total (a sum of local ΔE) equals a full
/// recomputation from a fresh tessellation to 1e-9 relative.
#[test]
fn running_energy_matches_full_recomputation_after_1e5_proposals() {
    for (scheme, seed) in [
        (MoveScheme::Collective { fraction: 0.01 }, 1),
        (MoveScheme::Single, 2),
    ] {
        let mut e = engine(900, 300.0, MECH, mc(scheme, 1.0, 0.5), seed);
        let start = e.total_energy();
        for _ in 0..100_000 {
            e.step();
        }
        let running = e.total_energy();
        let fresh = e.recompute_total_energy_from_scratch().unwrap();
        let rel = ((running - fresh) / fresh).abs();
        assert!(
            rel < 1e-9,
            "{scheme:?}: running {running} vs fresh {fresh} (rel {rel:e})"
        );
        // The run must actually have changed the state, or the test proves nothing.
        assert!(e.stats().accepted > 1000, "{:?}", e.stats());
        assert!((running - start).abs() > 1e-3 * start.abs());
    }
}

/// Same seed ⇒ the same trajectory, bit for bit; another seed ⇒ another one.
#[test]
fn engine_is_deterministic_per_seed() {
    let run = |seed| {
        let mut e = engine(
            200,
            140.0,
            MECH,
            mc(MoveScheme::Collective { fraction: 0.05 }, 1.0, 0.5),
            seed,
        );
        for _ in 0..5000 {
            e.step();
        }
        let t = e.tessellation();
        let pos: Vec<(u64, u64)> = t
            .ids()
            .iter()
            .map(|&id| {
                let p = t.position(id).unwrap();
                (p.x.to_bits(), p.y.to_bits())
            })
            .collect();
        (e.total_energy().to_bits(), pos, *e.stats())
    };
    assert_eq!(run(7), run(7));
    assert_ne!(run(7).0, run(8).0);
}

/// A move that leaves the box is rejected and counted.
#[test]
fn moves_out_of_the_domain_are_rejected_and_counted() {
    // Huge steps in a small box: most proposals leave the domain.
    let mut e = engine(20, 20.0, MECH, mc(MoveScheme::Single, 1.0, 50.0), 3);
    let mut outside = 0;
    for _ in 0..2000 {
        if e.step() == Outcome::RejectedOutside {
            outside += 1;
        }
    }
    assert!(outside > 1000);
    assert_eq!(e.stats().rejected_outside, outside);
    let d = e.domain().clone();
    for &id in e.tessellation().ids() {
        assert!(d.contains(e.tessellation().position(id).unwrap()));
    }
}

/// Every single-cell move that reaches the tessellation is counted once,
/// as made in place or re-triangulated; tiny steps keep the connectivity far
/// more often than large ones. (In the benchmark tissue the shares are
/// about 0.96 at 0.02 µm and 0.62 at 0.5 µm; the bounds below leave wide
/// room for the smaller tissue and shorter run here.)
#[test]
fn moves_are_counted_as_in_place_or_retriangulated() {
    let share = |step: f64| {
        let mut e = engine(400, 200.0, MECH, mc(MoveScheme::Single, 10.0, step), 4);
        let mut reached = 0;
        for _ in 0..4000 {
            if e.step() != Outcome::RejectedOutside {
                reached += 1;
            }
        }
        let c = e.tessellation().move_counts();
        assert_eq!(c.in_place + c.retriangulated, reached, "step {step}");
        c.in_place_share().unwrap()
    };
    let (tiny, large) = (share(0.01), share(2.0));
    assert!(tiny > 0.9, "in place at 0.01 µm: {tiny}");
    assert!(large < 0.5, "in place at 2 µm: {large}");
}

/// How many cells one accepted collective proposal moved, counted from the
/// generators that changed (at k_BT = 10⁹ every proposal inside the domain
/// is accepted).
fn moved_per_proposal(n: usize, count: CollectiveCount, proposals: usize, seed: u64) -> Vec<usize> {
    let mut cfg = mc(MoveScheme::Collective { fraction: 0.01 }, 1e9, 0.05);
    cfg.collective_count = count;
    let mut e = engine(n, 10.0 * (n as f64).sqrt(), MECH, cfg, seed);
    let mut out = Vec::new();
    for _ in 0..proposals {
        let before: Vec<_> = e
            .tessellation()
            .ids()
            .iter()
            .map(|&id| e.tessellation().position(id))
            .collect();
        if e.step() == Outcome::Accepted {
            let after = e
                .tessellation()
                .ids()
                .iter()
                .map(|&id| e.tessellation().position(id));
            out.push(before.into_iter().zip(after).filter(|(b, a)| b != a).count());
        }
    }
    out
}

/// `collective_count`: `rounded` moves round(0.01 N) cells (8 just below
/// N = 850, 9 at 850); `stochastic` moves ⌊fN⌋ or ⌊fN⌋ + 1 with mean fN.
/// At N = 870 (fN = 8.7) over 2 000 accepted proposals the stochastic mean's
/// standard error is √(0.7 · 0.3 / 2 000) ≈ 0.010, so 8.7 ± 0.05 is a 5σ
/// band; `rounded` gives exactly 9 every time, 0.3 outside it.
#[test]
fn collective_count_rounded_is_the_nearest_integer_and_stochastic_has_mean_f_n() {
    let rounded = moved_per_proposal(849, CollectiveCount::Rounded, 200, 1);
    assert!(
        rounded.len() > 150 && rounded.iter().all(|&m| m == 8),
        "N 849: {rounded:?}"
    );
    let rounded = moved_per_proposal(850, CollectiveCount::Rounded, 200, 1);
    assert!(
        rounded.len() > 150 && rounded.iter().all(|&m| m == 9),
        "N 850: {rounded:?}"
    );
    let s = moved_per_proposal(870, CollectiveCount::Stochastic, 2_100, 2);
    assert!(s.len() > 2_000, "{} accepted", s.len());
    assert!(s.iter().all(|&m| m == 8 || m == 9), "only ⌊fN⌋ or ⌊fN⌋ + 1");
    let mean = s.iter().sum::<usize>() as f64 / s.len() as f64;
    assert!((mean - 8.7).abs() < 0.05, "stochastic mean {mean}, want 8.7");
}

/// The identity behind the book's argument that no parameter choice puts
/// the interior mean area above 100 µm² (Calibration, "What does not
/// match"): with one cell type, adhesion lost on wall edges sums to the
/// constant ½γ × (domain perimeter), so Eq. 1 is a sum of the same function
/// of (P, A) for wall and interior cells plus that constant. Checked on a
/// partly relaxed tissue to 1e-9 relative; it fails if a wall edge adhered
/// or if the cells did not cover the whole wall.
#[test]
fn wall_adhesion_is_a_constant_of_the_tissue() {
    let mut e = engine(400, 200.0, MECH, mc(MoveScheme::Single, 10.0, 0.5), 5);
    for _ in 0..5000 {
        e.step();
    }
    let (k, gamma, lambda) = (MECH.stiffness, MECH.adhesion, MECH.pressure);
    let a0 = e.reference_area();
    let t = e.tessellation();
    let mut sum = 0.0;
    let mut wall = 0.0;
    for &id in t.ids() {
        let g = t.geometry(id);
        let (p, a) = (g.perimeter, g.area);
        sum += 0.5 * k * (p - 2.0 * (std::f64::consts::PI * a).sqrt()).powi(2)
            - 0.5 * gamma * p
            - lambda * (a / a0).ln();
        wall += g
            .edges()
            .filter(|x| matches!(x.neighbor, tessera_core::geometry::Neighbor::Wall(_)))
            .map(|x| x.length)
            .sum::<f64>();
    }
    assert!((wall - 800.0).abs() < 1e-9 * 800.0, "wall length covered: {wall}");
    let total = e.recompute_total_energy();
    let identity = sum + 0.5 * gamma * 800.0;
    assert!(
        (total - identity).abs() <= 1e-9 * total.abs(),
        "Eq. 1 total {total} against Σ f(P, A) + ½γL = {identity}"
    );
}

// ---------------------------------------------------------------------------
// Stationary distribution
// ---------------------------------------------------------------------------

const SIDE: f64 = 10.0;
const KT: f64 = 2.0;
const BINS: usize = 10;
const MECH2: Mechanics = Mechanics {
    stiffness: 0.3,
    adhesion: 2.0,
    pressure: 3.0,
};

/// Energy of a two-cell configuration, computed directly from the clipped
/// cells and the Eq. 1 terms (no engine, no spade).
fn two_cell_energy(p: [Vec2; 2], out: &mut [CellGeometry; 2]) -> f64 {
    let domain = Polygon::rectangle(0.0, 0.0, SIDE, SIDE).unwrap();
    clip_cell(&domain, p[0], &[(1, p[1])], &mut out[0]);
    clip_cell(&domain, p[1], &[(0, p[0])], &mut out[1]);
    let mech = [MECH2, MECH2];
    let a0 = SIDE * SIDE / 2.0;
    let terms = eq1();
    (0..2)
        .map(|i| {
            let ctx = EnergyContext::new(i as u32, &out[i], &mech, a0);
            terms.iter().map(|t| t.cell_energy(&ctx)).sum::<f64>()
        })
        .sum()
}

fn bin_of(area0: f64) -> usize {
    ((area0 / (SIDE * SIDE) * BINS as f64) as usize).min(BINS - 1)
}

/// Boltzmann histogram of cell 0's area by midpoint quadrature over the
/// 4-D configuration space (both generators on a `g × g` grid each).
fn quadrature_histogram(g: usize, kt: f64) -> [f64; BINS] {
    let h = SIDE / g as f64;
    let pts: Vec<Vec2> = (0..g * g)
        .map(|k| Vec2::new((k % g) as f64 * h + h / 2.0, (k / g) as f64 * h + h / 2.0))
        .collect();
    let mut out = [CellGeometry::default(), CellGeometry::default()];
    let mut hist = [0.0; BINS];
    let mut z = 0.0;
    // Use the Boltzmann weight relative to a fixed offset to avoid overflow.
    for (i, &a) in pts.iter().enumerate() {
        for (j, &b) in pts.iter().enumerate() {
            if i == j {
                continue;
            }
            let e = two_cell_energy([a, b], &mut out);
            let w = (-(e + 20.0) / kt).exp();
            hist[bin_of(out[0].area)] += w;
            z += w;
        }
    }
    hist.map(|x| x / z)
}

/// The sampler's stationary distribution is Boltzmann: two cells in a
/// 10 × 10 µm box with all three Eq. 1 terms; the histogram of cell 0's area
/// over a long single-move chain matches numerical integration of
/// exp(−E/kT) over the 4-D configuration space.
#[test]
fn stationary_distribution_is_boltzmann() {
    boltzmann(TessellationKind::Spade, PickOrder::Uniform);
}

/// The same with the kinetic tessellation.
#[test]
fn stationary_distribution_is_boltzmann_with_the_kinetic_tessellation() {
    boltzmann(TessellationKind::Kinetic, PickOrder::Uniform);
}

/// The same with cells taking turns (a systematic scan: each step is a
/// Metropolis step of a cell chosen independently of the state, so each
/// leaves the distribution invariant, and so does their sequence).
#[test]
fn stationary_distribution_is_boltzmann_with_sweeps() {
    boltzmann(TessellationKind::Kinetic, PickOrder::Sweep);
}

fn boltzmann(kind: TessellationKind, order: PickOrder) {
    let reference = quadrature_histogram(36, KT);
    // Quadrature error: the 36-point grid differs from a 48-point grid by at
    // most 1.6e-3 per bin (`quadrature_grid_convergence`, below); we allow 3e-3.
    let quad_err = 3e-3;

    let mut e = engine(2, SIDE, MECH2, mc(MoveScheme::Single, KT, 1.5), 11);
    e.set_tessellation(kind).unwrap();
    e.set_pick_order(order);
    let burn = 20_000;
    for _ in 0..burn {
        e.step();
    }
    // Batch means: 40 batches of 50 000 iterations each.
    let batches = 40;
    let per = 50_000;
    let mut batch_hists = vec![[0.0f64; BINS]; batches];
    let id0 = e.tessellation().ids()[0];
    for hist in batch_hists.iter_mut() {
        for _ in 0..per {
            e.step();
            hist[bin_of(e.tessellation().geometry(id0).area)] += 1.0 / per as f64;
        }
    }
    let mut worst = 0.0f64;
    for b in 0..BINS {
        let xs: Vec<f64> = batch_hists.iter().map(|h| h[b]).collect();
        let mean = xs.iter().sum::<f64>() / batches as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (batches - 1) as f64;
        let se = (var / batches as f64).sqrt();
        // 4.5 standard errors of the batch mean (two-sided p ≈ 7e-6 per bin,
        // < 1e-4 over ten bins) plus the quadrature error.
        let tol = 4.5 * se + quad_err;
        let dev = (mean - reference[b]).abs();
        worst = worst.max(dev / tol);
        assert!(
            dev < tol,
            "{kind:?}, {order:?}: bin {b}: chain {mean:.4} vs Boltzmann {:.4} (se {se:.4})",
            reference[b]
        );
        // The test is only meaningful if the chain resolves the bins well.
        assert!(
            se < 0.01,
            "bin {b}: standard error {se} too large to test anything"
        );
    }
    // Power check: the histogram at twice the temperature is clearly different,
    // so a sampler at the wrong temperature would fail the comparison above.
    let hot = quadrature_histogram(36, 2.0 * KT);
    let diff = (0..BINS)
        .map(|b| (hot[b] - reference[b]).abs())
        .fold(0.0, f64::max);
    assert!(
        diff > 0.02,
        "reference distribution is too flat to test the sampler ({diff})"
    );
    eprintln!("worst deviation / tolerance = {worst:.2}");
}

/// Measures the quadrature error quoted in `stationary_distribution_is_boltzmann`
/// (run with `cargo test --release --test suite engine:: -- --ignored --nocapture`).
#[test]
#[ignore]
fn quadrature_grid_convergence() {
    let a = quadrature_histogram(36, KT);
    let b = quadrature_histogram(48, KT);
    let d = (0..BINS).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
    eprintln!("36 vs 48 grid: max bin difference {d:.2e}; histogram {b:?}");
    assert!(d < 3e-3);
}

#[test]
fn full_rebuild_is_the_same_markov_chain() {
    full_rebuild_chain(TessellationKind::Spade);
}

#[test]
fn full_rebuild_is_the_same_markov_chain_with_the_kinetic_tessellation() {
    full_rebuild_chain(TessellationKind::Kinetic);
}

fn full_rebuild_chain(kind: TessellationKind) {
    // Re-triangulating everything on every proposal must change the cost,
    // not the chain: same seed, same decisions, same energies. ΔE is summed
    // over all cells instead of the affected ones, so a decision could flip
    // only if u landed within ~1e-12 of exp(−ΔE/kT); over 3000 proposals the
    // chance is negligible, and any flip would show as differing counters.
    for scheme in [MoveScheme::Single, MoveScheme::Collective { fraction: 0.05 }] {
        let mut fast = engine(80, 90.0, MECH, mc(scheme, 10.0, 0.5), 17);
        let mut slow = engine(80, 90.0, MECH, mc(scheme, 10.0, 0.5), 17);
        fast.set_tessellation(kind).unwrap();
        slow.set_tessellation(kind).unwrap();
        slow.set_full_rebuild(true);
        for _ in 0..3000 {
            assert_eq!(fast.step(), slow.step());
        }
        assert_eq!(fast.stats(), slow.stats());
        let rel = ((fast.total_energy() - slow.total_energy()) / fast.total_energy()).abs();
        assert!(rel < 1e-9, "{} vs {}", fast.total_energy(), slow.total_energy());
        for &id in fast.tessellation().ids() {
            assert_eq!(fast.tessellation().position(id), slow.tessellation().position(id));
        }
        let fresh = slow.recompute_total_energy_from_scratch().unwrap();
        assert!(((fresh - slow.total_energy()) / fresh).abs() < 1e-9);
    }
}
