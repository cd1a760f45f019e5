//! The mesh against independent checks: brute-force empty circumcircles,
//! spade's Delaunay edges, and bit-exact undo.

use super::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn build(points: &[Vec2], lo: Vec2, hi: Vec2) -> Mesh {
    let mut m = Mesh::new(sentinels(lo, hi));
    let mut hint = 0;
    for &p in points {
        let v = m.push_vertex(p);
        m.insert_vertex(v, hint).unwrap();
        hint = rt(m.vtri[v as usize]);
    }
    m.refresh_all();
    m
}

/// No vertex lies strictly inside any triangle's circumcircle (O(V·T)).
fn brute_force_delaunay(m: &Mesh) {
    for (t, tt) in m.tri.iter().enumerate() {
        if tt.is_free() {
            continue;
        }
        let [a, b, c] = tt.v.map(|v| m.pos[v as usize]);
        for v in 0..m.pos.len() {
            if m.vtri[v] == NIL || tt.v.contains(&(v as u32)) {
                continue;
            }
            assert!(
                incircle(a, b, c, m.pos[v]) <= 0.0,
                "vertex {v} inside circle of {t}"
            );
        }
    }
}

fn real_edges(m: &Mesh) -> Vec<(Vec2, Vec2)> {
    let mut e = Vec::new();
    for tt in &m.tri {
        if tt.is_free() {
            continue;
        }
        for i in 0..3 {
            let (a, b) = (tt.v[i], tt.v[next(i)]);
            if a >= SENTINELS && b >= SENTINELS && a < b {
                e.push(key(m.pos[a as usize], m.pos[b as usize]));
            }
        }
    }
    e.sort_by(cmp_edge);
    e
}

fn key(a: Vec2, b: Vec2) -> (Vec2, Vec2) {
    if (a.x, a.y) < (b.x, b.y) {
        (a, b)
    } else {
        (b, a)
    }
}

fn cmp_edge(x: &(Vec2, Vec2), y: &(Vec2, Vec2)) -> std::cmp::Ordering {
    let k = |e: &(Vec2, Vec2)| [e.0.x, e.0.y, e.1.x, e.1.y];
    k(x).partial_cmp(&k(y)).unwrap()
}

fn random_points(rng: &mut ChaCha8Rng, n: usize, l: f64) -> Vec<Vec2> {
    (0..n)
        .map(|_| Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l)))
        .collect()
}

#[test]
fn builds_the_delaunay_triangulation_of_random_points() {
    use spade::{DelaunayTriangulation, Point2, Triangulation};
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for n in [0usize, 1, 2, 3, 10, 300] {
        let pts = random_points(&mut rng, n, 100.0);
        let m = build(&pts, Vec2::ZERO, Vec2::new(100.0, 100.0));
        m.check().unwrap();
        brute_force_delaunay(&m);
        // Every real edge is one of spade's (the sentinels can only remove
        // edges), and every edge of spade's that is missing has its Voronoi
        // edge outside the domain: along the part of the bisector inside the
        // box, some other generator is closer (sampled at 1000 points).
        let mut dt = DelaunayTriangulation::<Point2<f64>>::new();
        for p in &pts {
            dt.insert(Point2::new(p.x, p.y)).unwrap();
        }
        let mut spade_edges: Vec<(Vec2, Vec2)> = dt
            .undirected_edges()
            .map(|e| {
                let [a, b] = e.positions();
                key(Vec2::new(a.x, a.y), Vec2::new(b.x, b.y))
            })
            .collect();
        spade_edges.sort_by(cmp_edge);
        let ours = real_edges(&m);
        for e in &ours {
            assert!(
                spade_edges.binary_search_by(|x| cmp_edge(x, e)).is_ok(),
                "n={n}: extra edge {e:?}"
            );
        }
        let mut missing = 0;
        for e in &spade_edges {
            if ours.binary_search_by(|x| cmp_edge(x, e)).is_ok() {
                continue;
            }
            missing += 1;
            let (a, b) = *e;
            let mid = (a + b) * 0.5;
            let dir = Vec2::new(a.y - b.y, b.x - a.x);
            let dir = dir * (1.0 / dir.norm());
            for k in -1000..=1000 {
                let x = mid + dir * (k as f64 * 0.15);
                if !(0.0..=100.0).contains(&x.x) || !(0.0..=100.0).contains(&x.y) {
                    continue;
                }
                let d = (x - a).norm();
                assert!(
                    pts.iter().any(|&p| p != a && p != b && (x - p).norm() < d - 1e-9),
                    "n={n}: missing edge {e:?} has a Voronoi edge at {x:?} in the domain"
                );
            }
        }
        assert!(missing <= ours.len() / 10, "n={n}: {missing} edges missing");
    }
}

#[test]
fn lattices_and_collinear_rows_are_valid() {
    let mut sq = Vec::new();
    for i in 0..12 {
        for j in 0..12 {
            sq.push(Vec2::new(5.0 + 10.0 * i as f64, 5.0 + 10.0 * j as f64));
        }
    }
    let m = build(&sq, Vec2::ZERO, Vec2::new(120.0, 120.0));
    m.check().unwrap();
    brute_force_delaunay(&m);
    let row: Vec<Vec2> = (0..30).map(|i| Vec2::new(10.0 * i as f64, 150.0)).collect();
    let m = build(&row, Vec2::ZERO, Vec2::new(300.0, 300.0));
    m.check().unwrap();
    // Near-duplicates 1e-9 apart.
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut p = Vec::new();
    for b in random_points(&mut rng, 50, 300.0) {
        p.push(b);
        p.push(b + Vec2::new(1e-9, 0.0));
    }
    let m = build(&p, Vec2::ZERO, Vec2::new(300.0, 300.0));
    m.check().unwrap();
    brute_force_delaunay(&m);
}

type State = (Vec<Tri>, Vec<(u64, u64)>, Vec<u32>, Vec<(u64, u64)>, Vec<u32>);

fn state(m: &Mesh) -> State {
    let bits = |v: &Vec<Vec2>| v.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect();
    (
        m.tri.clone(),
        bits(&m.pos),
        m.vtri.clone(),
        bits(&m.cc),
        m.free.clone(),
    )
}

/// Moves (small, large, onto lattice-like positions), removals and
/// insertions in transactions: the mesh stays a valid Delaunay
/// triangulation, and a revert puts back every array bit for bit.
#[test]
fn random_transactions_keep_a_valid_mesh_and_revert_exactly() {
    let l = 100.0;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let pts = random_points(&mut rng, 120, l);
    let mut m = build(&pts, Vec2::ZERO, Vec2::new(l, l));
    m.start_recording();
    let mut attached: Vec<u32> = (SENTINELS..SENTINELS + pts.len() as u32).collect();
    let mut detached: Vec<u32> = Vec::new();
    let (mut moved, mut flipped, mut reinserted) = (0, 0, 0);
    for step in 0..3000 {
        let before = state(&m);
        let before_attached = attached.clone();
        let before_detached = detached.clone();
        for _ in 0..rng.random_range(1..4usize) {
            let op = rng.random_range(0..10u32);
            let mark = m.mark();
            if op < 7 && !attached.is_empty() {
                let v = attached[rng.random_range(0..attached.len())];
                let p = m.pos[v as usize];
                let scale = [0.05, 0.5, 3.0, 30.0][rng.random_range(0..4usize)];
                let mut q = p + Vec2::new(rng.random_range(-scale..scale), rng.random_range(-scale..scale));
                if rng.random_bool(0.05) {
                    // Onto a lattice point: cocircular with earlier ones.
                    q = Vec2::new((q.x / 5.0).round() * 5.0, (q.y / 5.0).round() * 5.0);
                }
                let q = Vec2::new(q.x.clamp(0.0, l), q.y.clamp(0.0, l));
                match m.move_vertex(v, q) {
                    Ok(Moved::InPlace) => moved += 1,
                    Ok(Moved::Flipped) => flipped += 1,
                    Ok(Moved::Reinserted) => reinserted += 1,
                    Err(MeshError::Coincident(_)) => m.rollback(mark),
                    Err(e) => panic!("step {step}: {e:?}"),
                }
            } else if op < 9 || attached.len() < 4 {
                let q = Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l));
                let v = match detached.pop() {
                    Some(v) => {
                        m.set_pos(v, q);
                        v
                    }
                    None => m.push_vertex(q),
                };
                let hint = m.triangle_near(attached[0]);
                match m.insert_vertex(v, hint) {
                    Ok(()) => attached.push(v),
                    Err(e) => panic!("step {step}: {e:?}"),
                }
            } else {
                let k = rng.random_range(0..attached.len());
                let v = attached.swap_remove(k);
                m.remove_vertex(v).unwrap();
                detached.push(v);
            }
        }
        m.refresh_dirty(|_| {});
        m.check().unwrap_or_else(|e| panic!("step {step}: {e}"));
        if step % 100 == 0 {
            brute_force_delaunay(&m);
        }
        if rng.random_bool(0.5) {
            m.revert();
            attached = before_attached;
            detached = before_detached;
            let after = state(&m);
            // Vertex slots pushed in the transaction are gone again.
            assert_eq!(after, before, "step {step}: revert is not exact");
        } else {
            m.commit();
        }
        // Every circumcentre is that of its triangle.
        for t in 0..m.tri.len() {
            if !m.tri[t].is_free() {
                let c = m.circumcentre_of(t);
                assert_eq!(
                    (c.x.to_bits(), c.y.to_bits()),
                    (m.cc[t].x.to_bits(), m.cc[t].y.to_bits())
                );
            }
        }
    }
    assert!(
        moved > 500 && flipped > 200 && reinserted > 100,
        "{moved} {flipped} {reinserted}"
    );
}

#[test]
fn check_finds_broken_meshes() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pts = random_points(&mut rng, 40, 50.0);
    let good = build(&pts, Vec2::ZERO, Vec2::new(50.0, 50.0));
    good.check().unwrap();
    let t = (0..good.tri.len())
        .find(|&t| good.tri[t].v.iter().all(|&v| v >= SENTINELS))
        .unwrap();
    let mut m = good.clone();
    m.tri[t].v.swap(0, 1);
    assert!(m.check().is_err(), "clockwise triangle");
    let mut m = good.clone();
    m.tri[t].n[0] = mk(t, 0);
    assert!(m.check().is_err(), "asymmetric neighbour");
    let mut m = good.clone();
    let v = m.tri[t].v[0] as usize;
    m.pos[v] += Vec2::new(20.0, 14.0);
    assert!(m.check().is_err(), "moved vertex: inverted or not Delaunay");
    let mut m = good.clone();
    m.vtri[v] = mk(t, 1);
    assert!(m.check().is_err(), "wrong corner");
    let mut m = good;
    m.free.push(t as u32);
    assert!(m.check().is_err(), "live triangle on the free list");
}
