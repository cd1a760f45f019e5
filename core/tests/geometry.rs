//! Geometry tests: the clipped Voronoi tessellation against a slow,
//! independent reference (no spade, no `clip_cell`), transactional
//! behaviour and polygon validation.
//!
//! Tolerance policy: `close(a, r)` means |a − r| ≤ 1e-9 · max(|r|, 1), i.e.
//! relative 1e-9 for values above 1 (µm or µm²) and absolute 1e-9 for tiny
//! cells/edges.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tessera_core::geometry::{
    clip_cell, CellGeometry, CellId, MoveError, Neighbor, Polygon, PolygonError, Tessellation,
    TessellationKind, Vec2,
};

// ---------------------------------------------------------------------------
// Independent reference
// ---------------------------------------------------------------------------

/// Reference edge label: domain wall, internal split of the convex
/// decomposition, or the bisector with another generator.
#[derive(Clone, Copy, Debug, PartialEq)]
enum RL {
    Wall,
    Split,
    Cell(u32),
}

type RPoly = Vec<(Vec2, RL)>;

/// Plain Sutherland–Hodgman for a convex polygon: keep `f(x) <= 0`.
fn clip_convex(poly: &RPoly, f: impl Fn(Vec2) -> f64, label: RL) -> RPoly {
    let n = poly.len();
    let mut out = Vec::with_capacity(n + 2);
    for k in 0..n {
        let (a, la) = poly[k];
        let (b, _) = poly[(k + 1) % n];
        let fa = f(a);
        let fb = f(b);
        let ia = fa <= 0.0;
        let ib = fb <= 0.0;
        if ia {
            if ib {
                out.push((a, la));
            } else {
                out.push((a, la));
                let t = fa / (fa - fb);
                out.push((Vec2::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)), label));
            }
        } else if ib {
            let t = fa / (fa - fb);
            out.push((Vec2::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)), la));
        }
    }
    out
}

/// Circumcentre with the origin at an endpoint of the shortest side.
fn circumcentre_ref(a: Vec2, b: Vec2, c: Vec2) -> Option<Vec2> {
    let d2 = |p: Vec2, q: Vec2| (p.x - q.x).powi(2) + (p.y - q.y).powi(2);
    let (o, u, v) = if d2(a, b) <= d2(b, c) && d2(a, b) <= d2(c, a) {
        (a, b, c)
    } else if d2(b, c) <= d2(c, a) {
        (b, c, a)
    } else {
        (c, a, b)
    };
    let (bx, by, cx, cy) = (u.x - o.x, u.y - o.y, v.x - o.x, v.y - o.y);
    let d = 2.0 * (bx * cy - by * cx);
    if d == 0.0 {
        return None;
    }
    let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
    Some(Vec2::new(
        o.x + (cy * b2 - by * c2) / d,
        o.y + (bx * c2 - cx * b2) / d,
    ))
}

fn shoelace(p: &RPoly) -> f64 {
    let n = p.len();
    let mut s = 0.0;
    for k in 0..n {
        let a = p[k].0;
        let b = p[(k + 1) % n].0;
        s += a.x * b.y - a.y * b.x;
    }
    0.5 * s
}

/// Rectangle piece with the given edge labels (bottom, right, top, left).
fn rect_piece(x0: f64, y0: f64, x1: f64, y1: f64, l: [RL; 4]) -> RPoly {
    vec![
        (Vec2::new(x0, y0), l[0]),
        (Vec2::new(x1, y0), l[1]),
        (Vec2::new(x1, y1), l[2]),
        (Vec2::new(x0, y1), l[3]),
    ]
}

#[derive(Debug, Default)]
struct RefCell {
    area: f64,
    perimeter: f64,
    wall: f64,
    per_nb: Vec<(u32, f64)>,
}

/// Reference cell `i`: every convex piece of the domain clipped by the
/// bisectors of ALL other generators (written as (x − p_i)·d ≤ |d|²/2).
fn reference(pieces: &[RPoly], pts: &[(CellId, Vec2)], i: usize) -> RefCell {
    let pi = pts[i].1;
    let mut r = RefCell::default();
    for piece in pieces {
        let mut poly = piece.clone();
        for (j, &(idj, pj)) in pts.iter().enumerate() {
            if j == i || poly.is_empty() {
                continue;
            }
            let d = Vec2::new(pj.x - pi.x, pj.y - pi.y);
            let h = 0.5 * (d.x * d.x + d.y * d.y);
            poly = clip_convex(
                &poly,
                |x| (x.x - pi.x) * d.x + (x.y - pi.y) * d.y - h,
                RL::Cell(idj),
            );
        }
        if poly.len() < 3 {
            continue;
        }
        // Vertices where two bisectors meet are the circumcentres of three
        // generators; recompute them accurately (the plain line crossing is
        // ill-conditioned for near-duplicate generators).
        let n = poly.len();
        let snapped: Vec<Vec2> = (0..n)
            .map(|k| match (poly[(k + n - 1) % n].1, poly[k].1) {
                (RL::Cell(a), RL::Cell(b)) if a != b => {
                    let pa = pts.iter().find(|q| q.0 == a).unwrap().1;
                    let pb = pts.iter().find(|q| q.0 == b).unwrap().1;
                    circumcentre_ref(pi, pa, pb).unwrap_or(poly[k].0)
                }
                _ => poly[k].0,
            })
            .collect();
        for (v, q) in poly.iter_mut().zip(snapped) {
            v.0 = q;
        }
        r.area += shoelace(&poly);
        let n = poly.len();
        for k in 0..n {
            let (a, l) = poly[k];
            let b = poly[(k + 1) % n].0;
            let len = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
            match l {
                RL::Split => {}
                RL::Wall => {
                    r.wall += len;
                    r.perimeter += len;
                }
                RL::Cell(j) => {
                    r.perimeter += len;
                    match r.per_nb.iter_mut().find(|e| e.0 == j) {
                        Some(e) => e.1 += len,
                        None => r.per_nb.push((j, len)),
                    }
                }
            }
        }
    }
    r
}

fn close(a: f64, r: f64) -> bool {
    (a - r).abs() <= 1e-9 * r.abs().max(1.0)
}

/// Checks every cell of `t` against the reference built on `pieces`.
fn check_reference(t: &Tessellation, pieces: &[RPoly], what: &str) {
    let pts: Vec<(CellId, Vec2)> = t.ids().iter().map(|&id| (id, t.position(id).unwrap())).collect();
    let mut total = 0.0;
    for (i, &(id, _)) in pts.iter().enumerate() {
        let g = t.geometry(id);
        let r = reference(pieces, &pts, i);
        assert!(
            close(g.area, r.area),
            "{what}: cell {id} area {} vs ref {}",
            g.area,
            r.area
        );
        assert!(
            close(g.perimeter, r.perimeter),
            "{what}: cell {id} perimeter {} vs ref {}",
            g.perimeter,
            r.perimeter
        );
        let sum: f64 = g.edges().map(|e| e.length).sum();
        assert!(close(sum, g.perimeter), "{what}: perimeter is not the edge sum");
        let wall: f64 = g
            .edges()
            .filter(|e| matches!(e.neighbor, Neighbor::Wall(_)))
            .map(|e| e.length)
            .sum();
        assert!(
            close(wall, r.wall),
            "{what}: cell {id} wall {wall} vs ref {}",
            r.wall
        );
        // Per-neighbour lengths, both directions.
        for &(j, len) in &r.per_nb {
            let got: f64 = g
                .edges()
                .filter(|e| e.neighbor == Neighbor::Cell(j))
                .map(|e| e.length)
                .sum();
            assert!(
                close(got, len),
                "{what}: cell {id} edge to {j}: {got} vs ref {len}"
            );
        }
        for e in g.edges() {
            assert!(e.length > 0.0);
            if let Neighbor::Cell(j) = e.neighbor {
                assert!(
                    r.per_nb.iter().any(|x| x.0 == j),
                    "{what}: cell {id} has an edge to {j} the reference lacks ({})",
                    e.length
                );
            }
        }
        total += g.area;
    }
    if !pts.is_empty() {
        let a = t.domain().area();
        assert!(
            (total - a).abs() <= 1e-9 * a,
            "{what}: area sum {total} vs domain {a}"
        );
    }
}

fn box_domain(l: f64) -> Polygon {
    Polygon::rectangle(0.0, 0.0, l, l).unwrap()
}

fn box_pieces(l: f64) -> Vec<RPoly> {
    vec![rect_piece(0.0, 0.0, l, l, [RL::Wall; 4])]
}

/// 300×300 box with a 100-wide, 60-long channel on the right side.
fn channel_domain() -> Polygon {
    Polygon::new(vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(300.0, 0.0),
        Vec2::new(300.0, 100.0),
        Vec2::new(360.0, 100.0),
        Vec2::new(360.0, 200.0),
        Vec2::new(300.0, 200.0),
        Vec2::new(300.0, 300.0),
        Vec2::new(0.0, 300.0),
    ])
    .unwrap()
}

/// Convex decomposition of the channel domain: three horizontal slabs of the
/// box plus the channel; internal edges are `Split`. (Test generators avoid
/// bisectors lying exactly on the split lines.)
fn channel_pieces() -> Vec<RPoly> {
    use RL::{Split as S, Wall as W};
    vec![
        rect_piece(0.0, 0.0, 300.0, 100.0, [W, W, S, W]),
        rect_piece(0.0, 100.0, 300.0, 200.0, [S, S, S, W]),
        rect_piece(0.0, 200.0, 300.0, 300.0, [S, W, W, W]),
        rect_piece(300.0, 100.0, 360.0, 200.0, [W, W, W, S]),
    ]
}

fn with_ids(p: &[Vec2]) -> Vec<(CellId, Vec2)> {
    // Sparse ids on purpose.
    p.iter()
        .enumerate()
        .map(|(k, &v)| (3 * k as u32 + 7, v))
        .collect()
}

fn random_points(rng: &mut ChaCha8Rng, n: usize, lo: Vec2, hi: Vec2) -> Vec<Vec2> {
    (0..n)
        .map(|_| Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y)))
        .collect()
}

fn check_box(kind: TessellationKind, points: &[Vec2], l: f64, what: &str) -> Tessellation {
    let t = Tessellation::with_kind(kind, box_domain(l), &with_ids(points)).unwrap();
    check_reference(&t, &box_pieces(l), what);
    t
}

// ---------------------------------------------------------------------------
// Static configurations
// ---------------------------------------------------------------------------

fn square_lattice_centres(kind: TessellationKind) {
    let mut p = Vec::new();
    for i in 0..30 {
        for j in 0..30 {
            p.push(Vec2::new(5.0 + 10.0 * i as f64, 5.0 + 10.0 * j as f64));
        }
    }
    let t = check_box(kind, &p, 300.0, "square lattice");
    for &id in t.ids() {
        let g = t.geometry(id);
        assert!((g.area - 100.0).abs() < 1e-9);
        assert!((g.perimeter - 40.0).abs() < 1e-9);
        assert!(g.edge_count() == 4, "zero-length edges must be dropped");
    }
}

fn square_lattice_on_walls_and_corners(kind: TessellationKind) {
    let mut p = Vec::new();
    for i in 0..=30 {
        for j in 0..=30 {
            p.push(Vec2::new(10.0 * i as f64, 10.0 * j as f64));
        }
    }
    check_box(kind, &p, 300.0, "wall lattice");
}

fn hexagonal_lattice(kind: TessellationKind) {
    let h = 10.0 * 3f64.sqrt() / 2.0;
    let mut p = Vec::new();
    for k in 0..34 {
        for i in 0..30 {
            let x = 5.0 + 10.0 * i as f64 + if k % 2 == 1 { 5.0 } else { 0.0 };
            let y = 3.0 + h * k as f64;
            if x <= 300.0 && y <= 300.0 {
                p.push(Vec2::new(x, y));
            }
        }
    }
    check_box(kind, &p, 300.0, "hex lattice");
}

fn collinear_generators(kind: TessellationKind) {
    let row: Vec<Vec2> = (0..30).map(|i| Vec2::new(5.0 + 10.0 * i as f64, 150.0)).collect();
    check_box(kind, &row, 300.0, "one row");
    let diag: Vec<Vec2> = (0..20)
        .map(|i| Vec2::new(7.0 + 14.0 * i as f64, 7.0 + 14.0 * i as f64))
        .collect();
    check_box(kind, &diag, 300.0, "diagonal row");
    let mut rows = Vec::new();
    for y in [100.0, 150.0, 210.0] {
        for i in 0..30 {
            rows.push(Vec2::new(5.0 + 10.0 * i as f64, y));
        }
    }
    check_box(kind, &rows, 300.0, "parallel rows");
    // Two points only, and the collinear row on the wall.
    let wall: Vec<Vec2> = (0..=10).map(|i| Vec2::new(30.0 * i as f64, 0.0)).collect();
    check_box(kind, &wall, 300.0, "row on wall");
}

fn near_duplicates(kind: TessellationKind) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let base = random_points(&mut rng, 60, Vec2::new(1.0, 1.0), Vec2::new(299.0, 299.0));
    let mut p = Vec::new();
    for (k, b) in base.iter().enumerate() {
        p.push(*b);
        let off = if k % 2 == 0 {
            Vec2::new(1e-9, 0.0)
        } else {
            Vec2::new(0.0, 1e-9)
        };
        p.push(*b + off);
    }
    check_box(kind, &p, 300.0, "near duplicates");
}

fn generators_on_walls_and_corners(kind: TessellationKind) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut p = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(300.0, 0.0),
        Vec2::new(300.0, 300.0),
        Vec2::new(0.0, 300.0),
        Vec2::new(150.0, 0.0),
        Vec2::new(300.0, 77.0),
        Vec2::new(13.0, 300.0),
        Vec2::new(0.0, 150.0),
    ];
    p.extend(random_points(
        &mut rng,
        40,
        Vec2::new(0.0, 0.0),
        Vec2::new(300.0, 300.0),
    ));
    check_box(kind, &p, 300.0, "walls and corners");
}

fn random_sets(kind: TessellationKind) {
    for seed in [1u64, 2, 3] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = [50, 200, 400][seed as usize - 1];
        let p = random_points(&mut rng, n, Vec2::new(0.0, 0.0), Vec2::new(300.0, 300.0));
        check_box(kind, &p, 300.0, &format!("random seed {seed}"));
    }
}

fn few_cells(kind: TessellationKind) {
    let t = Tessellation::with_kind(kind, box_domain(300.0), &[]).unwrap();
    assert!(t.is_empty());
    assert_eq!(t.len(), 0);
    let one = check_box(kind, &[Vec2::new(10.0, 20.0)], 300.0, "N=1");
    let g = one.geometry(one.ids()[0]);
    assert!((g.area - 90000.0).abs() < 1e-9 && (g.perimeter - 1200.0).abs() < 1e-9);
    check_box(
        kind,
        &[Vec2::new(10.0, 20.0), Vec2::new(200.0, 250.0)],
        300.0,
        "N=2",
    );
    check_box(
        kind,
        &[
            Vec2::new(10.0, 20.0),
            Vec2::new(200.0, 250.0),
            Vec2::new(290.0, 5.0),
        ],
        300.0,
        "N=3",
    );
    check_box(
        kind,
        &[
            Vec2::new(10.0, 20.0),
            Vec2::new(20.0, 40.0),
            Vec2::new(30.0, 60.0),
        ],
        300.0,
        "N=3 collinear",
    );
    // Grow from empty.
    let mut t = Tessellation::with_kind(kind, box_domain(300.0), &[]).unwrap();
    t.insert_cell(4, Vec2::new(1.0, 2.0)).unwrap();
    assert_eq!(t.affected(), &[4]);
    assert!((t.geometry(4).area - 90000.0).abs() < 1e-9);
    t.insert_cell(9, Vec2::new(100.0, 2.0)).unwrap();
    check_reference(&t, &box_pieces(300.0), "grown N=2");
    t.remove_cell(4).unwrap();
    t.remove_cell(9).unwrap();
    assert!(t.is_empty());
    assert!(t.affected().is_empty());
    t.revert();
    assert!(t.is_empty());
}

fn non_convex_channel(kind: TessellationKind) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut p = random_points(&mut rng, 60, Vec2::new(0.0, 0.0), Vec2::new(300.0, 300.0));
    p.extend(random_points(
        &mut rng,
        8,
        Vec2::new(300.0, 100.0),
        Vec2::new(360.0, 200.0),
    ));
    p.push(Vec2::new(300.0, 100.0)); // reflex corner of the mouth
    p.push(Vec2::new(360.0, 200.0)); // channel corner
    let t = Tessellation::with_kind(kind, channel_domain(), &with_ids(&p)).unwrap();
    check_reference(&t, &channel_pieces(), "channel random");

    // Only box generators: the channel is shared among box cells.
    let p = random_points(&mut rng, 30, Vec2::new(0.0, 0.0), Vec2::new(300.0, 300.0));
    let t = Tessellation::with_kind(kind, channel_domain(), &with_ids(&p)).unwrap();
    check_reference(&t, &channel_pieces(), "channel empty");
}

fn non_convex_two_piece_cell(kind: TessellationKind) {
    // Bisector 2x − y = 550 cuts the box corner and the channel tip off
    // for A: A's cell has two pieces (a bridge in Sutherland–Hodgman).
    let a = Vec2::new(295.0, 5.0);
    let b = Vec2::new(267.0, 19.0);
    let t = Tessellation::with_kind(kind, channel_domain(), &[(0, a), (1, b)]).unwrap();
    check_reference(&t, &channel_pieces(), "two pieces");
    let g = t.geometry(0);
    assert!((g.area - 1850.0).abs() < 1e-9);
    let shared: Vec<f64> = g
        .edges()
        .filter(|e| e.neighbor == Neighbor::Cell(1))
        .map(|e| e.length)
        .collect();
    assert_eq!(shared.len(), 2, "{:?}", g.edges().collect::<Vec<_>>());
    // Add a few more generators far away; the corner cell keeps two pieces.
    let more = [
        (0, a),
        (1, b),
        (2, Vec2::new(50.0, 250.0)),
        (3, Vec2::new(60.0, 40.0)),
        (4, Vec2::new(150.0, 160.0)),
    ];
    let t = Tessellation::with_kind(kind, channel_domain(), &more).unwrap();
    check_reference(&t, &channel_pieces(), "two pieces + more");
    // The same through the free function.
    let t2 = Tessellation::with_kind(kind, channel_domain(), &[(0, a), (1, b)]).unwrap();
    let mut g = CellGeometry::default();
    clip_cell(&channel_domain(), a, &[(1, b)], &mut g);
    assert_eq!(&g, t2.geometry(0));
}

// ---------------------------------------------------------------------------
// Transactions
// ---------------------------------------------------------------------------

type Snap = Vec<(CellId, Vec2, CellGeometry)>;

fn snapshot(t: &Tessellation) -> Snap {
    t.ids()
        .iter()
        .map(|&id| (id, t.position(id).unwrap(), t.geometry(id).clone()))
        .collect()
}

fn points_of(t: &Tessellation) -> Vec<(CellId, Vec2)> {
    t.ids().iter().map(|&id| (id, t.position(id).unwrap())).collect()
}

/// Cached geometry equals a fresh build to 1e-9.
fn check_fresh(t: &Tessellation, what: &str) {
    let fresh = Tessellation::with_kind(TessellationKind::Spade, t.domain().clone(), &points_of(t)).unwrap();
    assert_eq!(fresh.ids(), t.ids());
    for &id in t.ids() {
        let (g, f) = (t.geometry(id), fresh.geometry(id));
        assert!(
            close(g.area, f.area),
            "{what}: cell {id} area {} vs fresh {}",
            g.area,
            f.area
        );
        assert!(
            close(g.perimeter, f.perimeter),
            "{what}: cell {id} perimeter {} vs fresh {}",
            g.perimeter,
            f.perimeter
        );
    }
}

/// Every cell whose geometry differs from `before` (or is new) is affected.
fn check_affected(t: &Tessellation, before: &Snap, what: &str) {
    let aff = t.affected();
    assert!(
        aff.windows(2).all(|w| w[0] < w[1]),
        "{what}: affected not ascending/dedup"
    );
    for &id in aff {
        assert!(t.contains(id), "{what}: removed cell {id} listed as affected");
    }
    for &id in t.ids() {
        let old = before.iter().find(|s| s.0 == id);
        let changed = match old {
            None => true,
            Some(s) => &s.2 != t.geometry(id),
        };
        if changed {
            assert!(
                aff.binary_search(&id).is_ok(),
                "{what}: cell {id} changed but not affected"
            );
        }
    }
}

fn run_random_sequence(kind: TessellationKind, domain: Polygon, seed: u64, n: usize, steps: usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = domain.bounding_box();
    let mut pts = Vec::new();
    while pts.len() < n {
        let p = Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        if domain.contains(p) {
            pts.push(p);
        }
    }
    let mut t = Tessellation::with_kind(kind, domain.clone(), &with_ids(&pts)).unwrap();
    let mut next_id = 10_000u32;
    let mut committed = snapshot(&t);
    for step in 0..steps {
        let what = format!("seed {seed} step {step}");
        let before = snapshot(&t);
        // A transaction of 1–3 random operations.
        for _ in 0..rng.random_range(1..4usize) {
            let ids = t.ids().to_vec();
            let op = rng.random_range(0..10u32);
            if op < 6 && !ids.is_empty() {
                let k = rng.random_range(1..3usize.min(ids.len()) + 1);
                let mut moves = Vec::new();
                for _ in 0..k {
                    let id = ids[rng.random_range(0..ids.len())];
                    let p = t.position(id).unwrap();
                    let to = if rng.random_bool(0.7) {
                        p + Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0))
                    } else {
                        Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y))
                    };
                    moves.push((id, to));
                }
                let snap = snapshot(&t);
                let aff = t.affected().to_vec();
                match t.move_cells(&moves) {
                    Ok(()) => {}
                    Err(MoveError::OutsideDomain { .. }) | Err(MoveError::Coincident { .. }) => {
                        assert_eq!(snapshot(&t), snap, "{what}: failed move changed state");
                        assert_eq!(t.affected(), &aff[..]);
                    }
                    Err(e) => panic!("{what}: unexpected {e}"),
                }
            } else if op < 8 || ids.len() < 3 {
                let p = Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
                let r = t.insert_cell(next_id, p);
                if domain.contains(p) {
                    r.unwrap();
                    next_id += 1;
                } else {
                    assert!(matches!(r, Err(MoveError::OutsideDomain { .. })));
                }
            } else {
                let id = ids[rng.random_range(0..ids.len())];
                t.remove_cell(id).unwrap();
            }
        }
        check_affected(&t, &before, &what);
        if rng.random_bool(0.5) {
            t.revert();
            assert_eq!(snapshot(&t), committed, "{what}: revert not bit-identical");
        } else {
            t.commit();
            committed = snapshot(&t);
        }
        assert!(t.affected().is_empty());
        if step % 10 == 0 {
            check_fresh(&t, &what);
        }
    }
    check_fresh(&t, "final");
}

fn random_transactions_box(kind: TessellationKind) {
    run_random_sequence(kind, box_domain(300.0), 7, 80, 300);
}

fn random_transactions_channel(kind: TessellationKind) {
    run_random_sequence(kind, channel_domain(), 8, 60, 300);
}

fn random_transactions_tiny(kind: TessellationKind) {
    // Few cells: N passes through 0..5 repeatedly.
    run_random_sequence(kind, box_domain(50.0), 9, 2, 300);
}

fn moves_match_reference(kind: TessellationKind) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let p = random_points(&mut rng, 60, Vec2::new(0.0, 0.0), Vec2::new(300.0, 300.0));
    let mut t = Tessellation::with_kind(kind, box_domain(300.0), &with_ids(&p)).unwrap();
    for _ in 0..200 {
        let ids = t.ids().to_vec();
        let id = ids[rng.random_range(0..ids.len())];
        let to = Vec2::new(rng.random_range(0.0..300.0), rng.random_range(0.0..300.0));
        t.move_cells(&[(id, to)]).unwrap();
        t.commit();
    }
    check_reference(&t, &box_pieces(300.0), "after moves");
    // Move onto walls and into corners.
    let ids = t.ids().to_vec();
    t.move_cells(&[
        (ids[0], Vec2::new(0.0, 0.0)),
        (ids[1], Vec2::new(300.0, 123.0)),
        (ids[2], Vec2::new(300.0, 300.0)),
    ])
    .unwrap();
    check_reference(&t, &box_pieces(300.0), "moved to walls");
    check_fresh(&t, "moved to walls");
}

fn errors_leave_state_unchanged(kind: TessellationKind) {
    let p = [
        Vec2::new(10.0, 10.0),
        Vec2::new(50.0, 60.0),
        Vec2::new(200.0, 100.0),
        Vec2::new(120.0, 250.0),
    ];
    let mut t = Tessellation::with_kind(kind, box_domain(300.0), &with_ids(&p)).unwrap();
    let ids = t.ids().to_vec();
    let snap = snapshot(&t);
    let target = t.position(ids[1]).unwrap();
    assert_eq!(
        t.move_cells(&[(ids[0], target)]),
        Err(MoveError::Coincident {
            id: ids[0],
            other: ids[1]
        })
    );
    assert_eq!(snapshot(&t), snap);
    assert!(t.affected().is_empty());
    // Second move fails: the first is rolled back.
    assert_eq!(
        t.move_cells(&[(ids[0], Vec2::new(20.0, 20.0)), (ids[2], target)]),
        Err(MoveError::Coincident {
            id: ids[2],
            other: ids[1]
        })
    );
    assert_eq!(snapshot(&t), snap);
    assert!(t.affected().is_empty());
    assert!(matches!(
        t.move_cells(&[(ids[0], Vec2::new(20.0, 20.0)), (ids[2], Vec2::new(301.0, 5.0))]),
        Err(MoveError::OutsideDomain { .. })
    ));
    assert_eq!(
        t.move_cells(&[(ids[0], Vec2::new(f64::NAN, 1.0))]),
        Err(MoveError::NonFinite { id: ids[0] })
    );
    assert_eq!(
        t.move_cells(&[(999, Vec2::new(1.0, 1.0))]),
        Err(MoveError::UnknownCell { id: 999 })
    );
    assert_eq!(
        t.insert_cell(500, target),
        Err(MoveError::Coincident {
            id: 500,
            other: ids[1]
        })
    );
    assert_eq!(
        t.insert_cell(ids[3], Vec2::new(1.0, 1.0)),
        Err(MoveError::DuplicateId { id: ids[3] })
    );
    assert!(matches!(
        t.insert_cell(501, Vec2::new(-1.0, 1.0)),
        Err(MoveError::OutsideDomain { .. })
    ));
    assert_eq!(t.remove_cell(998), Err(MoveError::UnknownCell { id: 998 }));
    assert_eq!(snapshot(&t), snap);
    assert!(t.affected().is_empty());
    assert!(!t.contains(500));

    // Errors in the middle of a pending transaction keep the pending part.
    t.move_cells(&[(ids[0], Vec2::new(30.0, 30.0))]).unwrap();
    let mid = snapshot(&t);
    let aff = t.affected().to_vec();
    assert!(t.move_cells(&[(ids[0], target)]).is_err());
    assert_eq!(snapshot(&t), mid);
    assert_eq!(t.affected(), &aff[..]);
    t.revert();
    assert_eq!(snapshot(&t), snap);

    // Moving a cell onto its own position is fine.
    t.move_cells(&[(ids[0], t.position(ids[0]).unwrap())]).unwrap();
    t.commit();
    check_fresh(&t, "self move");
    assert_eq!(points_of(&t), snap.iter().map(|s| (s.0, s.1)).collect::<Vec<_>>());

    // Constructor errors.
    let d = box_domain(300.0);
    assert_eq!(
        Tessellation::with_kind(
            kind,
            d.clone(),
            &[(1, Vec2::new(1.0, 1.0)), (2, Vec2::new(1.0, 1.0))]
        )
        .err(),
        Some(MoveError::Coincident { id: 2, other: 1 })
    );
    assert_eq!(
        Tessellation::with_kind(
            kind,
            d.clone(),
            &[(1, Vec2::new(1.0, 1.0)), (1, Vec2::new(2.0, 1.0))]
        )
        .err(),
        Some(MoveError::DuplicateId { id: 1 })
    );
    assert!(matches!(
        Tessellation::with_kind(kind, d.clone(), &[(1, Vec2::new(1.0, 400.0))]),
        Err(MoveError::OutsideDomain { id: 1, .. })
    ));
    assert_eq!(
        Tessellation::with_kind(kind, d, &[(1, Vec2::new(f64::INFINITY, 1.0))]).err(),
        Some(MoveError::NonFinite { id: 1 })
    );
}

fn neighbors_and_affected(kind: TessellationKind) {
    let mut p = Vec::new();
    for i in 0..5 {
        for j in 0..5 {
            p.push(Vec2::new(
                5.0 + 10.0 * i as f64 + 0.1 * j as f64,
                5.0 + 10.0 * j as f64,
            ));
        }
    }
    let mut t = Tessellation::with_kind(kind, box_domain(50.0), &with_ids(&p)).unwrap();
    let id = t.ids()[12];
    let mut nb = Vec::new();
    t.neighbors(id, &mut nb);
    assert!(nb.len() >= 4);
    // Every geometric neighbour is a Delaunay neighbour.
    for e in t.geometry(id).edges() {
        if let Neighbor::Cell(j) = e.neighbor {
            assert!(nb.contains(&j));
        }
    }
    t.move_cells(&[(id, Vec2::new(26.0, 24.0))]).unwrap();
    let aff = t.affected().to_vec();
    assert!(aff.contains(&id));
    for j in &nb {
        assert!(aff.contains(j));
    }
    t.neighbors(12345, &mut nb);
    assert!(nb.is_empty());
}

fn set_domain_and_rebuild(kind: TessellationKind) {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let p = random_points(&mut rng, 100, Vec2::new(0.0, 0.0), Vec2::new(250.0, 300.0));
    let mut t = Tessellation::with_kind(kind, box_domain(300.0), &with_ids(&p)).unwrap();
    let snap = snapshot(&t);
    let narrow = Polygon::rectangle(0.0, 0.0, 250.0, 300.0).unwrap();
    t.set_domain(narrow.clone()).unwrap();
    assert_eq!(t.affected(), t.ids());
    check_reference(&t, &[rect_piece(0.0, 0.0, 250.0, 300.0, [RL::Wall; 4])], "narrow");
    t.revert();
    assert_eq!(t.domain(), &box_domain(300.0));
    assert_eq!(snapshot(&t), snap);
    let too_narrow = Polygon::rectangle(0.0, 0.0, 100.0, 300.0).unwrap();
    assert!(matches!(
        t.set_domain(too_narrow),
        Err(MoveError::OutsideDomain { .. })
    ));
    assert_eq!(snapshot(&t), snap);
    assert_eq!(t.domain(), &box_domain(300.0));
    t.rebuild();
    check_fresh(&t, "rebuild");
    t.revert();
    assert_eq!(snapshot(&t), snap);
}

// ---------------------------------------------------------------------------
// Polygon
// ---------------------------------------------------------------------------

#[test]
fn polygon_validation() {
    let v = |x: f64, y: f64| Vec2::new(x, y);
    assert_eq!(
        Polygon::new(vec![v(0.0, 0.0), v(1.0, 0.0)]),
        Err(PolygonError::TooFewVertices { count: 2 })
    );
    assert_eq!(
        Polygon::new(vec![v(0.0, 0.0), v(1.0, f64::NAN), v(0.0, 1.0)]),
        Err(PolygonError::NonFinite { index: 1 })
    );
    assert_eq!(
        Polygon::new(vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 0.0), v(0.0, 1.0)]),
        Err(PolygonError::RepeatedVertex { index: 2 })
    );
    assert_eq!(
        Polygon::new(vec![v(0.0, 0.0), v(1.0, 1.0), v(2.0, 2.0)]),
        Err(PolygonError::ZeroArea)
    );
    // Bow-tie.
    assert!(matches!(
        Polygon::new(vec![v(0.0, 0.0), v(2.0, 2.0), v(2.0, 0.0), v(0.0, 1.0)]),
        Err(PolygonError::SelfIntersecting { .. })
    ));
    // Touching: a vertex on a non-adjacent edge.
    assert!(matches!(
        Polygon::new(vec![
            v(0.0, 0.0),
            v(4.0, 0.0),
            v(4.0, 4.0),
            v(2.0, 0.0),
            v(0.0, 4.0)
        ]),
        Err(PolygonError::SelfIntersecting { .. })
    ));
    // Spike folding back.
    assert!(matches!(
        Polygon::new(vec![v(0.0, 0.0), v(4.0, 0.0), v(2.0, 0.0), v(2.0, 3.0)]),
        Err(PolygonError::SelfIntersecting { .. })
    ));
    // Clockwise is reversed.
    let cw = Polygon::new(vec![v(0.0, 0.0), v(0.0, 2.0), v(3.0, 2.0), v(3.0, 0.0)]).unwrap();
    assert_eq!(cw.area(), 6.0);
    let w = cw.vertices();
    let s: f64 = (0..4).map(|k| w[k].cross(w[(k + 1) % 4])).sum();
    assert!(s > 0.0);
    assert_eq!(cw.perimeter(), 10.0);
    assert_eq!(cw.bounding_box(), (v(0.0, 0.0), v(3.0, 2.0)));
    // Messages exist.
    assert!(!PolygonError::ZeroArea.to_string().is_empty());
}

#[test]
fn polygon_contains_non_convex() {
    let d = channel_domain();
    assert!(!d.is_convex());
    assert_eq!(d.area(), 90000.0 + 6000.0);
    assert_eq!(d.perimeter(), 1200.0 + 120.0);
    let v = |x: f64, y: f64| Vec2::new(x, y);
    for p in [
        v(0.0, 0.0),
        v(300.0, 0.0),
        v(300.0, 50.0),
        v(300.0, 100.0),
        v(330.0, 100.0),
        v(360.0, 150.0),
        v(360.0, 200.0),
        v(300.0, 150.0),
        v(150.0, 300.0),
        v(0.0, 300.0),
        v(100.0, 100.0),
        v(340.0, 120.0),
    ] {
        assert!(d.contains(p), "{p:?}");
    }
    for p in [
        v(330.0, 50.0),
        v(300.1, 99.0),
        v(361.0, 150.0),
        v(330.0, 250.0),
        v(-0.1, 5.0),
        v(150.0, 300.1),
    ] {
        assert!(!d.contains(p), "{p:?}");
    }
    // Serialisation round trip as a list of [x, y].
    let s = serde_json::to_string(&d).unwrap();
    assert!(s.starts_with("[[0.0,0.0],[300.0,0.0]"));
    let back: Polygon = serde_json::from_str(&s).unwrap();
    assert_eq!(back, d);
    assert!(serde_json::from_str::<Polygon>("[[0,0],[1,1],[2,2]]").is_err());
}

// ---------------------------------------------------------------------------
// Timing (run with --release --ignored)
// ---------------------------------------------------------------------------

fn time_moves(kind: TessellationKind, n: usize, reps: usize) -> f64 {
    let l = (n as f64).sqrt() * 10.0;
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let p = random_points(&mut rng, n, Vec2::new(0.0, 0.0), Vec2::new(l, l));
    let mut t = Tessellation::with_kind(kind, box_domain(l), &with_ids(&p)).unwrap();
    let ids = t.ids().to_vec();
    let moves: Vec<(CellId, Vec2)> = (0..reps)
        .map(|_| {
            let id = ids[rng.random_range(0..ids.len())];
            let q =
                t.position(id).unwrap() + Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            (id, Vec2::new(q.x.clamp(0.0, l), q.y.clamp(0.0, l)))
        })
        .collect();
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for m in &moves {
        t.move_cells(std::slice::from_ref(m)).unwrap();
        acc += t.affected().len() as f64;
        t.revert();
    }
    let dt = start.elapsed().as_secs_f64() / reps as f64;
    assert!(acc > 0.0);
    dt * 1e6
}

fn timing_move_revert(kind: TessellationKind) {
    for n in [1_000usize, 100_000] {
        let us = time_moves(kind, n, 100_000);
        println!("N = {n}: move_cells + revert = {us:.3} µs per move");
    }
}

fn lattice_moves_stay_exact(kind: TessellationKind) {
    // Cocircular lattice: the in-place (no re-triangulation) move path must
    // refuse uncertain predicates and still give exact cells.
    let mut p = Vec::new();
    for i in 0..12 {
        for j in 0..12 {
            p.push(Vec2::new(5.0 + 10.0 * i as f64, 5.0 + 10.0 * j as f64));
        }
    }
    let mut t = Tessellation::with_kind(kind, box_domain(120.0), &with_ids(&p)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for step in 0..300 {
        let ids = t.ids().to_vec();
        let id = ids[rng.random_range(0..ids.len())];
        let q = t.position(id).unwrap();
        let scale = [1e-9, 1e-3, 1.0][step % 3];
        let to = q + Vec2::new(rng.random_range(-scale..scale), rng.random_range(-scale..scale));
        if t.move_cells(&[(id, to)]).is_ok() {
            if rng.random_bool(0.5) {
                t.commit();
            } else {
                t.revert();
            }
        }
    }
    check_reference(&t, &box_pieces(120.0), "lattice after moves");
    check_fresh(&t, "lattice after moves");
}

// ---------------------------------------------------------------------------
// Every test above, once per backend (the reference and spade are the
// oracles of the kinetic backend)
// ---------------------------------------------------------------------------

macro_rules! per_backend {
    ($kind:ident: $($name:ident),* $(,)?) => {
        #[allow(non_snake_case)]
        mod $kind {
            use super::TessellationKind;
            $(
                #[test]
                fn $name() {
                    super::$name(TessellationKind::$kind);
                }
            )*
            #[test]
            #[ignore]
            fn timing_move_revert() {
                super::timing_move_revert(TessellationKind::$kind);
            }
        }
    };
}

per_backend!(Spade: square_lattice_centres, square_lattice_on_walls_and_corners, hexagonal_lattice, collinear_generators, near_duplicates, generators_on_walls_and_corners, random_sets, few_cells, non_convex_channel, non_convex_two_piece_cell, random_transactions_box, random_transactions_channel, random_transactions_tiny, moves_match_reference, errors_leave_state_unchanged, neighbors_and_affected, set_domain_and_rebuild, lattice_moves_stay_exact);
per_backend!(Kinetic: square_lattice_centres, square_lattice_on_walls_and_corners, hexagonal_lattice, collinear_generators, near_duplicates, generators_on_walls_and_corners, random_sets, few_cells, non_convex_channel, non_convex_two_piece_cell, random_transactions_box, random_transactions_channel, random_transactions_tiny, moves_match_reference, errors_leave_state_unchanged, neighbors_and_affected, set_domain_and_rebuild, lattice_moves_stay_exact);
