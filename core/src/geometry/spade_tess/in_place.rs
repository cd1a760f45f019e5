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
    let n = g.edges.len();
    if n < 3 {
        return None;
    }
    let edge = g.edges.iter().position(|e| e.neighbor == Neighbor::Cell(moved))?;
    let prev = if edge == 0 { n - 1 } else { edge - 1 };
    let next = if edge + 1 == n { 0 } else { edge + 1 };
    let (ep, ee, en) = (&g.edges[prev], &g.edges[edge], &g.edges[next]);
    // Both patched vertices must be circumcentres: between two cell edges
    // (not where a bisector meets a wall), with no dropped edge in between.
    // Wall edges elsewhere are unchanged (the new vertices lie inside the
    // convex domain, so the boundary still cuts the cell in the same place).
    if !matches!(ep.neighbor, Neighbor::Cell(_)) || !matches!(en.neighbor, Neighbor::Cell(_)) {
        return None;
    }
    if ep.b != ee.a || en.a != ee.b {
        return None;
    }
    let len_prev = (new_a - ep.a).norm2().sqrt();
    let len_edge = (new_b - new_a).norm2().sqrt();
    let len_next = (en.b - new_b).norm2().sqrt();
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
        {
            let e = &mut g.edges[self.prev];
            e.b = new_a;
            e.length = self.len_prev;
        }
        {
            let e = &mut g.edges[self.edge];
            e.a = new_a;
            e.b = new_b;
            e.length = self.len_edge;
        }
        {
            let e = &mut g.edges[self.next];
            e.a = new_b;
            e.length = self.len_next;
        }
        let o = g.edges[0].a;
        let mut area2 = 0.0;
        for e in &g.edges {
            area2 += (e.a - o).cross(e.b - o);
        }
        g.area = (0.5 * area2).max(0.0);
        g.perimeter = g.edges.iter().map(|e| e.length).sum();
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
            if let Some(e) = cells[k].geom.edges.first() {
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
