//! Labelled Sutherland–Hodgman clipping of the domain polygon by the
//! bisector half-planes of a generator's neighbours.

use super::polygon::Polygon;
use super::vec2::Vec2;
use super::{CellGeometry, CellId, Edge, Neighbor};
use std::cell::RefCell;

/// Edges shorter than `EDGE_TOL × L` (µm) are dropped, with `L` the
/// bounding-box diagonal of the domain ([`Polygon::scale`]). This removes the
/// zero-length Voronoi edges of cocircular generators (lattices) and rounding
/// slivers.
pub const EDGE_TOL: f64 = 1e-12;

/// Two antiparallel edges whose endpoints are within `BRIDGE_TOL × L` (µm)
/// of each other's line are treated as collinear when cancelling the
/// zero-area bridges of non-convex domains.
pub const BRIDGE_TOL: f64 = 1e-10;

/// One ring vertex: position, label of the edge that starts at it, and for
/// [`Neighbor::Cell`] labels the neighbour's generator (µm).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RingVertex {
    pub(crate) p: Vec2,
    pub(crate) label: Neighbor,
    pub(crate) gen: Vec2,
}

/// Reusable buffers for [`clip_cell`]; avoids allocation once warmed up.
#[derive(Debug, Default, Clone)]
pub(crate) struct ClipScratch {
    a: Vec<RingVertex>,
    b: Vec<RingVertex>,
}

thread_local! {
    static SCRATCH: RefCell<ClipScratch> = RefCell::new(ClipScratch::default());
}

/// Clipped Voronoi cell of `site`: the domain intersected with the bisector
/// half-planes of all `neighbors` (positions in µm), written into `out`
/// (its allocations are reused).
///
/// ```math
/// C_i = D \cap \bigcap_j \{\mathbf x : (\mathbf x - \mathbf m_{ij}) \cdot (\mathbf p_j - \mathbf p_i) \le 0\},
/// \qquad \mathbf m_{ij} = \tfrac12 (\mathbf p_i + \mathbf p_j)
/// ```
///
/// The pair `(i, j)` always uses the same line in floating point (the
/// side value for cell `j` is the exact negation of that for cell `i`).
/// New vertices are computed canonically, independent of which cell computes
/// them: the crossing of two bisectors is the circumcentre of the three
/// generators (evaluated from the lexicographically sorted triple, with the
/// origin on the shortest side, so near-duplicate generators stay accurate),
/// and the crossing of a bisector with wall `k` is interpolated along the full
/// domain edge `k`. Neighbouring cells therefore share bit-identical
/// vertices and tile the domain. Edges are counter-clockwise; those across
/// the domain boundary carry [`Neighbor::Wall`]`(k)` (domain edge `k`), those
/// on a bisector [`Neighbor::Cell`]`(j)`. For a non-convex domain the cell
/// may consist of several pieces; the zero-area bridges that
/// Sutherland–Hodgman creates between them are cancelled, so edge lengths and
/// the perimeter are the true boundary. Edges shorter than [`EDGE_TOL`] ×
/// [`Polygon::scale`] are dropped. `out.area` is the shoelace area (µm²) and
/// `out.perimeter` the sum of the edge lengths (µm).
pub fn clip_cell(domain: &Polygon, site: Vec2, neighbors: &[(CellId, Vec2)], out: &mut CellGeometry) {
    SCRATCH.with(|s| {
        let mut s = s.borrow_mut();
        clip_cell_with(&mut s, domain, site, neighbors.iter().copied(), out);
    });
}

/// [`clip_cell`] with explicit scratch buffers and any neighbour iterator.
pub(crate) fn clip_cell_with<I>(
    scratch: &mut ClipScratch,
    domain: &Polygon,
    site: Vec2,
    neighbors: I,
    out: &mut CellGeometry,
) where
    I: IntoIterator<Item = (CellId, Vec2)>,
{
    let ClipScratch { a: cur, b: next } = scratch;
    cur.clear();
    cur.extend(domain.vertices().iter().enumerate().map(|(k, &v)| RingVertex {
        p: v,
        label: Neighbor::Wall(k as u32),
        gen: Vec2::ZERO,
    }));
    let walls = domain.vertices();
    for (j, pj) in neighbors {
        if cur.is_empty() {
            break;
        }
        clip_half_plane(cur, next, walls, site, pj, Neighbor::Cell(j));
        std::mem::swap(cur, next);
    }
    finish(domain, cur, out);
}

/// Circumcentre of three generators, evaluated canonically (independent of
/// argument order). `None` if they are collinear.
///
/// ```math
/// \mathbf c = \mathbf o + \frac{1}{2\,\mathbf b \times \mathbf c'}
///   \big(c'_y |\mathbf b|^2 - b_y |\mathbf c'|^2,\; b_x |\mathbf c'|^2 - c'_x |\mathbf b|^2\big)
/// ```
/// with `b`, `c'` the other two points relative to the origin vertex `o`.
#[inline]
pub(crate) fn circumcentre(p0: Vec2, p1: Vec2, p2: Vec2) -> Option<Vec2> {
    let lt = |a: Vec2, b: Vec2| a.x < b.x || (a.x == b.x && a.y < b.y);
    let (mut q0, mut q1, mut q2) = (p0, p1, p2);
    if lt(q1, q0) {
        std::mem::swap(&mut q0, &mut q1);
    }
    if lt(q2, q1) {
        std::mem::swap(&mut q1, &mut q2);
        if lt(q1, q0) {
            std::mem::swap(&mut q0, &mut q1);
        }
    }
    let l01 = (q1 - q0).norm2();
    let l12 = (q2 - q1).norm2();
    let l20 = (q0 - q2).norm2();
    let (o, b, c) = if l01 <= l12 && l01 <= l20 {
        (q0, q1, q2)
    } else if l12 <= l20 {
        (q1, q2, q0)
    } else {
        (q0, q2, q1)
    };
    let b = b - o;
    let c = c - o;
    let d = 2.0 * b.cross(c);
    if d == 0.0 {
        return None;
    }
    let bb = b.norm2();
    let cc = c.norm2();
    let u = Vec2::new((c.y * bb - b.y * cc) / d, (b.x * cc - c.x * bb) / d);
    let r = o + u;
    r.is_finite().then_some(r)
}

/// The bisector of the generator pair `(pi, pj)`.
#[derive(Clone, Copy)]
struct Bisector {
    pi: Vec2,
    pj: Vec2,
    m: Vec2,
    d: Vec2,
}

impl Bisector {
    #[inline]
    fn new(pi: Vec2, pj: Vec2) -> Bisector {
        Bisector {
            pi,
            pj,
            m: (pi + pj) * 0.5,
            d: pj - pi,
        }
    }

    /// Side value `(x − m)·d` (µm²): ≤ 0 on the kept side.
    #[inline]
    fn side(&self, x: Vec2) -> f64 {
        (x - self.m).dot(self.d)
    }
}

/// Crossing of the bisector with the ring edge `a → b`.
#[inline]
fn crossing(a: &RingVertex, b: &RingVertex, sa: f64, sb: f64, walls: &[Vec2], bis: &Bisector) -> Vec2 {
    match a.label {
        Neighbor::Cell(_) => {
            if let Some(c) = circumcentre(bis.pi, bis.pj, a.gen) {
                return c;
            }
        }
        Neighbor::Wall(k) => {
            let k = k as usize;
            let w0 = walls[k];
            let w1 = walls[if k + 1 == walls.len() { 0 } else { k + 1 }];
            let s0 = bis.side(w0);
            let s1 = bis.side(w1);
            if (s0 <= 0.0 && s1 > 0.0) || (s0 > 0.0 && s1 <= 0.0) {
                return along_wall(w0, w1, s0, s1);
            }
        }
    }
    let t = sa / (sa - sb);
    a.p + (b.p - a.p) * t
}

/// Where a line with side values `s0`, `s1` at the wall ends `w0`, `w1`
/// crosses the wall's line, interpolated from the lexicographically smaller
/// end (canonical: both cells of a pair get the same point).
#[inline]
fn along_wall(w0: Vec2, w1: Vec2, s0: f64, s1: f64) -> Vec2 {
    let (u0, u1, t0, t1) = if w0.x < w1.x || (w0.x == w1.x && w0.y < w1.y) {
        (w0, w1, s0, s1)
    } else {
        (w1, w0, s1, s0)
    };
    let t = t0 / (t0 - t1);
    u0 + (u1 - u0) * t
}

/// Clips ring `src` by `{x : (x − m)·d ≤ 0}` with `d = pj − pi`,
/// `m = (pi + pj)/2`, writing the result into `dst`.
#[inline]
fn clip_half_plane(
    src: &[RingVertex],
    dst: &mut Vec<RingVertex>,
    walls: &[Vec2],
    pi: Vec2,
    pj: Vec2,
    label: Neighbor,
) {
    dst.clear();
    let n = src.len();
    if n == 0 {
        return;
    }
    let bis = Bisector::new(pi, pj);
    let side = |x: Vec2| bis.side(x);
    let mut prev = src[n - 1];
    let mut sp = side(prev.p);
    for &cur in src {
        let sc = side(cur.p);
        if sp <= 0.0 {
            if sc <= 0.0 {
                dst.push(prev);
            } else if sp < 0.0 {
                // Leaving: keep prev, then the exit point starts a bisector edge.
                dst.push(prev);
                let x = crossing(&prev, &cur, sp, sc, walls, &bis);
                dst.push(RingVertex { p: x, label, gen: pj });
            } else {
                // prev exactly on the line, leaving: its edge runs along the line.
                dst.push(RingVertex {
                    p: prev.p,
                    label,
                    gen: pj,
                });
            }
        } else if sc < 0.0 {
            // Entering strictly: the entry point continues prev's edge.
            let x = crossing(&prev, &cur, sp, sc, walls, &bis);
            dst.push(RingVertex { p: x, ..prev });
        }
        prev = cur;
        sp = sc;
    }
}

/// Fast path for a generator whose Delaunay neighbours surround it
/// (`neighbors` in counter-clockwise order, every triangle `(site, n_k,
/// n_{k+1})` a Delaunay face): the unclipped Voronoi cell is the polygon of
/// circumcentres. If that polygon lies inside the domain it is the clipped
/// cell; it is written into `out` and `true` returned. Otherwise `out` is
/// left in an unspecified state and `false` returned (use clipping). The
/// circumcentres are computed by the same canonical routine as in clipping,
/// so the result agrees with [`clip_cell`] to rounding and shares vertices
/// bit-identically with neighbouring cells.
pub(crate) fn voronoi_direct(
    scratch: &mut ClipScratch,
    domain: &Polygon,
    site: Vec2,
    neighbors: &[(CellId, Vec2)],
    out: &mut CellGeometry,
) -> bool {
    let d = neighbors.len();
    if d < 3 {
        return false;
    }
    let ring = &mut scratch.a;
    ring.clear();
    let walls = domain.vertices();
    let convex = domain.is_convex();
    let rect = domain.is_rectangle();
    let (lo, hi) = domain.bounding_box();
    for k in 0..d {
        let (id, g) = neighbors[if k + 1 == d { 0 } else { k + 1 }];
        let Some(c) = circumcentre(site, neighbors[k].1, g) else {
            return false;
        };
        if !vertex_inside(domain, rect, convex, lo, hi, c) {
            return false;
        }
        // Vertex between the edges shared with n_k and n_{k+1}; the edge
        // starting here is shared with n_{k+1}.
        ring.push(RingVertex {
            p: c,
            label: Neighbor::Cell(id),
            gen: g,
        });
    }
    if !convex {
        // A domain vertex inside the (convex) cell means the boundary cuts it.
        for &q in walls {
            if (0..d).all(|k| {
                let a = ring[k].p;
                let b = ring[if k + 1 == d { 0 } else { k + 1 }].p;
                (b - a).cross(q - a) >= 0.0
            }) {
                return false;
            }
        }
    }
    let ring = std::mem::take(&mut scratch.a);
    finish(domain, &ring, out);
    scratch.a = ring;
    out.area > 0.0
}

/// Whether a Voronoi vertex `c` lies strictly inside the domain, as tested by
/// [`voronoi_direct`] (`rect`, `convex`, `lo`, `hi` are the domain's cached
/// properties, passed in so callers can hoist them out of loops).
#[inline]
pub(crate) fn vertex_inside(domain: &Polygon, rect: bool, convex: bool, lo: Vec2, hi: Vec2, c: Vec2) -> bool {
    if rect {
        c.x > lo.x && c.x < hi.x && c.y > lo.y && c.y < hi.y
    } else if convex {
        let walls = domain.vertices();
        let nw = walls.len();
        for w in 0..nw {
            let a = walls[w];
            let b = walls[if w + 1 == nw { 0 } else { w + 1 }];
            if (b - a).cross(c - a) <= 0.0 {
                return false;
            }
        }
        true
    } else {
        domain.contains(c)
    }
}

/// [`voronoi_direct`] for a convex domain with the circumcentres already
/// computed: `verts[k]` is the circumcentre of `(site, n_k, n_{k+1})` (by
/// [`circumcentre`]) and lies inside the domain ([`vertex_inside`]). Writes
/// the same polygon `voronoi_direct` would and returns `out.area > 0`.
pub(crate) fn direct_from_vertices(
    scratch: &mut ClipScratch,
    domain: &Polygon,
    verts: &[Vec2],
    neighbors: &[(CellId, Vec2)],
    out: &mut CellGeometry,
) -> bool {
    let d = neighbors.len();
    debug_assert!(domain.is_convex() && verts.len() == d && d >= 3);
    let mut ring = std::mem::take(&mut scratch.a);
    ring.clear();
    for k in 0..d {
        let (id, g) = neighbors[if k + 1 == d { 0 } else { k + 1 }];
        ring.push(RingVertex {
            p: verts[k],
            label: Neighbor::Cell(id),
            gen: g,
        });
    }
    finish(domain, &ring, out);
    scratch.a = ring;
    out.area > 0.0
}

impl ClipScratch {
    /// The ring [`clip_ring_by_walls`] clips, emptied.
    pub(crate) fn ring(&mut self) -> &mut Vec<RingVertex> {
        self.a.clear();
        &mut self.a
    }
}

/// Clips the convex polygon in [`ClipScratch::ring`] (a Voronoi cell: each
/// vertex with the label of the edge starting at it and, for
/// [`Neighbor::Cell`] labels, the neighbour's generator) by the walls of the
/// convex `domain` whose bit is set in `walls` (bit `k`: domain edge `k`;
/// the caller may leave out walls no vertex lies beyond), and writes the
/// clipped cell of `site` into `out` as [`clip_cell`] does. A wall no
/// vertex lies beyond is skipped. Where a
/// cell edge crosses a wall the point is computed canonically from the
/// bisector and the wall (as in clipping), where a wall edge meets the next
/// wall it is the domain's vertex, so neighbouring cells share their
/// vertices bit for bit.
///
/// ```math
/// C_i = V_i \cap \bigcap_k \{\mathbf x : (\mathbf x - \mathbf w_k) \times (\mathbf w_{k+1} - \mathbf w_k) \le 0\}
/// ```
pub(crate) fn clip_ring_by_walls(
    scratch: &mut ClipScratch,
    domain: &Polygon,
    site: Vec2,
    mask: u64,
    out: &mut CellGeometry,
) {
    debug_assert!(domain.is_convex());
    let walls = domain.vertices();
    let nw = walls.len();
    let ClipScratch { a: cur, b: next } = scratch;
    for k in 0..nw {
        if cur.is_empty() {
            break;
        }
        if k < 64 && mask & (1 << k) == 0 {
            continue;
        }
        let w0 = walls[k];
        let e = walls[if k + 1 == nw { 0 } else { k + 1 }] - w0;
        let side = |x: Vec2| (x - w0).cross(e);
        if cur.iter().all(|r| side(r.p) <= 0.0) {
            continue;
        }
        next.clear();
        let label = Neighbor::Wall(k as u32);
        let mut prev = cur[cur.len() - 1];
        let mut sp = side(prev.p);
        for &c in cur.iter() {
            let sc = side(c.p);
            if sp <= 0.0 {
                if sc <= 0.0 {
                    next.push(prev);
                } else if sp < 0.0 {
                    next.push(prev);
                    let x = wall_crossing(&prev, &c, sp, sc, k, walls, site);
                    next.push(RingVertex {
                        p: x,
                        label,
                        gen: Vec2::ZERO,
                    });
                } else {
                    next.push(RingVertex { label, ..prev });
                }
            } else if sc < 0.0 {
                let x = wall_crossing(&prev, &c, sp, sc, k, walls, site);
                next.push(RingVertex { p: x, ..prev });
            }
            prev = c;
            sp = sc;
        }
        std::mem::swap(cur, next);
    }
    finish(domain, cur, out);
}

/// Whether every crossing of the bisector of `site` and `gen` with a wall
/// that [`clip_ring_by_walls`] can compute is the bisector's own, found
/// from the generators and the wall alone: for every wall, the bisector's
/// side values at its two ends differ and their difference is finite
/// (otherwise [`wall_crossing`] interpolates along the ring's edge, whose
/// ends may move). A polygon's vertex made that way is unchanged by a move
/// of any vertex of the ring but the edge's own ends.
pub(crate) fn bisector_meets_walls_alone(domain: &Polygon, site: Vec2, gen: Vec2) -> bool {
    let bis = Bisector::new(site, gen);
    let walls = domain.vertices();
    let mut s0 = bis.side(walls[walls.len() - 1]);
    walls.iter().all(|&w| {
        let s1 = bis.side(w);
        let ok = s0 != s1 && (s0 - s1).is_finite();
        s0 = s1;
        ok
    })
}

/// Where the ring edge `a → b` (side values `sa`, `sb` against wall `k`)
/// crosses wall `k`'s line: for a cell edge the crossing of the bisector
/// with the wall, interpolated along the whole wall from its
/// lexicographically smaller end; for an edge along the adjacent wall their
/// shared vertex; otherwise along the edge.
fn wall_crossing(
    a: &RingVertex,
    b: &RingVertex,
    sa: f64,
    sb: f64,
    k: usize,
    walls: &[Vec2],
    site: Vec2,
) -> Vec2 {
    let nw = walls.len();
    let kn = if k + 1 == nw { 0 } else { k + 1 };
    match a.label {
        Neighbor::Cell(_) => {
            let bis = Bisector::new(site, a.gen);
            let (w0, w1) = (walls[k], walls[kn]);
            let (s0, s1) = (bis.side(w0), bis.side(w1));
            if s0 != s1 && (s0 - s1).is_finite() {
                return along_wall(w0, w1, s0, s1);
            }
        }
        Neighbor::Wall(j) => {
            let j = j as usize;
            if (j + 1) % nw == k {
                return walls[k];
            }
            if (k + 1) % nw == j {
                return walls[kn];
            }
        }
    }
    let t = sa / (sa - sb);
    a.p + (b.p - a.p) * t
}

/// Area, edges (bridges cancelled, tiny edges dropped) and perimeter.
fn finish(domain: &Polygon, ring: &[RingVertex], out: &mut CellGeometry) {
    out.area = 0.0;
    out.perimeter = 0.0;
    let n = ring.len();
    let mut w = out.writer();
    if n < 3 {
        return;
    }
    w.reserve(n);
    let scale = domain.scale();
    let tol = EDGE_TOL * scale;
    let o = ring[0].p;
    let mut area2 = 0.0;
    // A non-convex domain's bridges are cancelled in a list of edges first.
    let convex = domain.is_convex();
    let mut list = Vec::new();
    for k in 0..n {
        let RingVertex { p: a, label, .. } = ring[k];
        let b = ring[if k + 1 == n { 0 } else { k + 1 }].p;
        area2 += (a - o).cross(b - o);
        let length = (b - a).norm2().sqrt();
        if length > tol {
            let e = Edge {
                neighbor: label,
                a,
                b,
                length,
            };
            if convex {
                w.push(e);
            } else {
                list.push(e);
            }
        }
    }
    if !convex {
        cancel_bridges(&mut list, tol, BRIDGE_TOL * scale);
        for &e in &list {
            w.push(e);
        }
    }
    w.finish();
    out.area = (0.5 * area2).max(0.0);
    out.perimeter = out
        .corners()
        .iter()
        .filter(|c| !c.is_gap())
        .map(|c| c.length)
        .sum();
}

/// Cancels antiparallel overlapping edge pairs (bridges of a non-convex domain).
fn cancel_bridges(edges: &mut Vec<Edge>, tol: f64, tol_line: f64) {
    loop {
        let m = edges.len();
        let mut found = None;
        'outer: for i in 0..m {
            for j in (i + 1)..m {
                if let Some(p) = cancel_pair(&edges[i], &edges[j], tol, tol_line) {
                    found = Some((i, j, p));
                    break 'outer;
                }
            }
        }
        let Some((i, j, (pe, pf))) = found else {
            return;
        };
        // Replace j first (higher index) so that i stays valid.
        edges.remove(j);
        for (k, e) in pf.into_iter().flatten().enumerate() {
            edges.insert(j + k, e);
        }
        edges.remove(i);
        for (k, e) in pe.into_iter().flatten().enumerate() {
            edges.insert(i + k, e);
        }
    }
}

type Pieces = [Option<Edge>; 2];

fn piece(a: Vec2, b: Vec2, neighbor: Neighbor, tol: f64) -> Option<Edge> {
    let length = (b - a).norm2().sqrt();
    (length > tol).then_some(Edge {
        neighbor,
        a,
        b,
        length,
    })
}

/// If `e` and `f` run in opposite directions along the same line and
/// overlap by more than `tol`, returns their remaining pieces.
fn cancel_pair(e: &Edge, f: &Edge, tol: f64, tol_line: f64) -> Option<(Pieces, Pieces)> {
    let de = e.b - e.a;
    let df = f.b - f.a;
    if de.dot(df) >= 0.0 {
        return None;
    }
    let le = e.length;
    if de.cross(f.a - e.a).abs() > tol_line * le || de.cross(f.b - e.a).abs() > tol_line * le {
        return None;
    }
    let ta = (f.a - e.a).dot(de) / le;
    let tb = (f.b - e.a).dot(de) / le;
    let lo = tb.max(0.0);
    let hi = ta.min(le);
    if hi - lo <= tol {
        return None;
    }
    let p_lo = if tb > 0.0 { f.b } else { e.a };
    let p_hi = if ta < le { f.a } else { e.b };
    Some((
        [
            piece(e.a, p_lo, e.neighbor, tol),
            piece(p_hi, e.b, e.neighbor, tol),
        ],
        [
            piece(f.a, p_hi, f.neighbor, tol),
            piece(p_lo, f.b, f.neighbor, tol),
        ],
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_site_is_domain() {
        let d = Polygon::rectangle(0.0, 0.0, 10.0, 5.0).unwrap();
        let mut g = CellGeometry::default();
        clip_cell(&d, Vec2::new(1.0, 1.0), &[], &mut g);
        assert_eq!(g.area, 50.0);
        assert_eq!(g.perimeter, 30.0);
        assert_eq!(g.edge_count(), 4);
        assert!(g.edges().all(|e| matches!(e.neighbor, Neighbor::Wall(_))));
    }

    #[test]
    fn two_sites_split() {
        let d = Polygon::rectangle(0.0, 0.0, 10.0, 5.0).unwrap();
        let mut g = CellGeometry::default();
        clip_cell(&d, Vec2::new(2.0, 1.0), &[(7, Vec2::new(8.0, 1.0))], &mut g);
        assert!((g.area - 25.0).abs() < 1e-12);
        assert!((g.perimeter - 20.0).abs() < 1e-12);
        let shared: f64 = g
            .edges()
            .filter(|e| e.neighbor == Neighbor::Cell(7))
            .map(|e| e.length)
            .sum();
        assert!((shared - 5.0).abs() < 1e-12);
    }

    #[test]
    fn bridge_cancelled() {
        // Box with a channel on the right; the half-plane 2x − y ≥ 550 cuts
        // the box corner and the channel tip into two pieces.
        let d = Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(300.0, 0.0),
            Vec2::new(300.0, 100.0),
            Vec2::new(360.0, 100.0),
            Vec2::new(360.0, 200.0),
            Vec2::new(300.0, 200.0),
            Vec2::new(300.0, 300.0),
            Vec2::new(0.0, 300.0),
        ])
        .unwrap();
        let a = Vec2::new(295.0, 5.0);
        let b = Vec2::new(267.0, 19.0);
        let mut g = CellGeometry::default();
        clip_cell(&d, a, &[(1, b)], &mut g);
        // Box piece: triangle (275,0),(300,0),(300,50): area 625.
        // Channel piece: (325,100),(360,100),(360,170): area 1225.
        assert!((g.area - 1850.0).abs() < 1e-9, "{}", g.area);
        let l1 = 25f64.hypot(50.0);
        let l2 = 35f64.hypot(70.0);
        let expect = (25.0 + 50.0 + l1) + (35.0 + 70.0 + l2);
        assert!((g.perimeter - expect).abs() < 1e-9, "{} vs {expect}", g.perimeter);
        let shared: f64 = g
            .edges()
            .filter(|e| e.neighbor == Neighbor::Cell(1))
            .map(|e| e.length)
            .sum();
        assert!((shared - l1 - l2).abs() < 1e-9);
    }
}
