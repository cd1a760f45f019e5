//! The in-place move test of the spade backend (certified, filtered
//! predicates) and the patch of a neighbour's polygon after such a move.

use super::{CellData, NONE};
use crate::geometry::predicates::incircle_terms;
use crate::geometry::{CellGeometry, CellId, Neighbor, Vec2};
use spade::Point2;

/// One star triangle's link edge `(a, b)` and the vertex across it, if any.
pub(super) type Link = (Point2<f64>, Point2<f64>, Option<Point2<f64>>);

/// The test of [`SpadeTessellation::star_stays_delaunay`] on the gathered star:
/// `links[k] = (a_k, b_k, apex_k)`, the link edge of the k-th triangle
/// `(q, a_k, b_k)` (counter-clockwise, `a_{k+1} = b_k`) and the vertex across
/// it. Every triangle stays counter-clockwise, every link edge keeps its
/// apex outside, and every spoke `(q, a_k)` keeps the previous triangle's far
/// vertex `a_{k-1}` outside.
pub(super) fn links_stay_delaunay(q: Point2<f64>, links: &[Link]) -> bool {
    let d = links.len();
    if d < 3 {
        return false;
    }
    for (k, &(a, b, apex)) in links.iter().enumerate() {
        if !orient_ccw_certain(q, a, b) {
            return false;
        }
        if let Some(apex) = apex {
            if !outside_certain(q, a, b, apex) {
                return false;
            }
        }
        let pa = links[if k == 0 { d - 1 } else { k - 1 }].0;
        if !outside_certain(q, a, b, pa) {
            return false;
        }
    }
    true
}

/// `true` only if `(a, b, c)` is certainly counter-clockwise
/// (Shewchuk's `ccwerrboundA` filter).
#[inline]
fn orient_ccw_certain(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>) -> bool {
    let detl = (a.x - c.x) * (b.y - c.y);
    let detr = (a.y - c.y) * (b.x - c.x);
    let det = detl - detr;
    det > 3.330_669_073_875_471_6e-16 * (detl.abs() + detr.abs())
}

/// `true` only if `d` lies certainly strictly outside the circumcircle of
/// the counter-clockwise triangle `(a, b, c)` (Shewchuk's `iccerrboundA`).
#[inline]
fn outside_certain(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>, d: Point2<f64>) -> bool {
    let v = |p: Point2<f64>| Vec2::new(p.x, p.y);
    let (det, permanent) = incircle_terms(v(a), v(b), v(c), v(d));
    det < -1.110_223_024_625_156_6e-15 * permanent
}

/// Where and how to patch a neighbour's polygon after an in-place move
/// (see [`SpadeTessellation::recompute_in_place`]).
pub(super) struct Patch {
    /// Corner indices (in [`CellGeometry::corners`]) of the edge before the
    /// one with the moved cell, of that edge and of the edge after it.
    prev: usize,
    edge: usize,
    next: usize,
    len_prev: f64,
    len_edge: f64,
    len_next: f64,
}

/// Checks that in the polygon `g` of a neighbour of the moved cell `moved`
/// the edge with `moved` and the two edges around it are cell edges, present
/// and contiguous, and that the patched edges (the
/// edge with `moved` becoming `new_a → new_b`) stay longer than `tol`.
#[inline]
pub(super) fn patch_slot(
    g: &CellGeometry,
    moved: CellId,
    new_a: Vec2,
    new_b: Vec2,
    tol: f64,
) -> Option<Patch> {
    if g.edge_count() < 3 {
        return None;
    }
    let c = g.corners();
    let n = c.len();
    let back = |k: usize| if k == 0 { n - 1 } else { k - 1 };
    let fwd = |k: usize| if k + 1 == n { 0 } else { k + 1 };
    let edge = c
        .iter()
        .position(|x| x.neighbor() == Some(Neighbor::Cell(moved)))?;
    // The edges before and after, stepping over a gap corner (which holds
    // the end of the edge before it).
    let mut prev = back(edge);
    if c[prev].is_gap() {
        prev = back(prev);
    }
    let mut next = fwd(edge);
    if c[next].is_gap() {
        next = fwd(next);
    }
    let (ep_a, ep_b) = (c[prev].a, c[fwd(prev)].a);
    let (ee_a, ee_b) = (c[edge].a, c[fwd(edge)].a);
    let (en_a, en_b) = (c[next].a, c[fwd(next)].a);
    // Both patched vertices must be circumcentres: between two cell edges
    // (not where a bisector meets a wall), with no dropped edge in between.
    // Wall edges elsewhere are unchanged (the new vertices lie inside the
    // convex domain, so the boundary still cuts the cell in the same place).
    if !matches!(c[prev].neighbor(), Some(Neighbor::Cell(_)))
        || !matches!(c[next].neighbor(), Some(Neighbor::Cell(_)))
    {
        return None;
    }
    if ep_b != ee_a || en_a != ee_b {
        return None;
    }
    let len_prev = (new_a - ep_a).norm2().sqrt();
    let len_edge = (new_b - new_a).norm2().sqrt();
    let len_next = (en_b - new_b).norm2().sqrt();
    if !(len_prev > tol && len_edge > tol && len_next > tol) {
        return None;
    }
    Some(Patch {
        prev,
        edge,
        next,
        len_prev,
        len_edge,
        len_next,
    })
}

impl Patch {
    /// Writes the patched edges, then area and perimeter as `finish` sums them.
    #[inline]
    pub(super) fn apply(&self, g: &mut CellGeometry, new_a: Vec2, new_b: Vec2) {
        let c = g.corners_mut();
        let n = c.len();
        let fwd = |k: usize| if k + 1 == n { 0 } else { k + 1 };
        // The edge before ends, and the patched one starts, at `new_a`; the
        // patched one ends, and the one after starts, at `new_b` (a gap
        // corner between them, if any, holds the end point).
        c[fwd(self.prev)].a = new_a;
        c[self.prev].length = self.len_prev;
        c[self.edge].a = new_a;
        c[self.edge].length = self.len_edge;
        c[fwd(self.edge)].a = new_b;
        c[self.next].a = new_b;
        c[self.next].length = self.len_next;
        let o = g.edges().next().map_or(Vec2::ZERO, |e| e.a);
        let mut area2 = 0.0;
        for e in g.edges() {
            area2 += (e.a - o).cross(e.b - o);
        }
        g.area = (0.5 * area2).max(0.0);
        g.perimeter = g.edges().map(|e| e.length).sum();
    }
}

/// Reads the first edge of each neighbour's cached polygon, all in one
/// loop, so that their cache misses overlap instead of coming one after
/// another in the patch loop (at 10⁵ cells each is a miss to DRAM: the cell
/// record, then its edge list on the heap). No value is used.
#[inline]
pub(super) fn touch_geometry(index_of: &[u32], cells: &[CellData], star: &[(CellId, Vec2)]) {
    let mut acc = 0.0;
    for &(j, _) in star {
        if let Some(k) = slot_of(index_of, j) {
            if let Some(e) = cells[k].geom.corners().first() {
                acc += e.length;
            }
        }
    }
    std::hint::black_box(acc);
}

#[inline]
pub(super) fn slot_of(index_of: &[u32], id: CellId) -> Option<usize> {
    match index_of.get(id as usize) {
        Some(&k) if k != NONE => Some(k as usize),
        _ => None,
    }
}
