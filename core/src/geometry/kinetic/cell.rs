//! A cell's clipped Voronoi polygon from its star in the mesh, the two fast
//! ways (the general clipping of the domain by the neighbours' bisectors
//! is the fallback, in the caller).

use super::mesh::{rt, Mesh, NIL, SENTINELS};
use crate::geometry::clip::{
    bisector_meets_walls_alone, clip_ring_by_walls, vertex_inside, ClipScratch, RingVertex, EDGE_TOL,
};
use crate::geometry::ring::{same_bits, Corner};
use crate::geometry::{CellGeometry, CellId, Neighbor, Polygon, Vec2};

/// Where a polygon computation reads the circumcentres (by triangle) and
/// the generator positions (by vertex slot): the mesh itself, or the mesh
/// with one vertex displaced ([`Displaced`]) before the move is written.
pub(super) trait Points {
    fn cc(&self, t: usize) -> Vec2;
    fn pos(&self, v: u32) -> Vec2;
}

impl Points for Mesh {
    #[inline(always)]
    fn cc(&self, t: usize) -> Vec2 {
        self.cc[t]
    }
    #[inline(always)]
    fn pos(&self, v: u32) -> Vec2 {
        self.pos[v as usize]
    }
}

/// The mesh with vertex `v` at `q` and the triangles `tris` (its star)
/// with the circumcentres `cc`: what a certified in-place move would write.
pub(super) struct Displaced<'a> {
    pub(super) mesh: &'a Mesh,
    pub(super) v: u32,
    pub(super) q: Vec2,
    pub(super) tris: &'a [u32],
    pub(super) cc: &'a [Vec2],
}

impl Points for Displaced<'_> {
    #[inline(always)]
    fn cc(&self, t: usize) -> Vec2 {
        match self.tris.iter().position(|&x| x as usize == t) {
            Some(k) => self.cc[k],
            None => self.mesh.cc[t],
        }
    }
    #[inline(always)]
    fn pos(&self, v: u32) -> Vec2 {
        if v == self.v {
            self.q
        } else {
            self.mesh.pos[v as usize]
        }
    }
}

/// Whether `c` lies strictly inside the convex `domain` (as
/// [`vertex_inside`] decides), with the rectangle's four comparisons
/// written out.
#[inline(always)]
fn strictly_inside(domain: &Polygon, lo: Vec2, hi: Vec2, c: Vec2) -> bool {
    if domain.is_rectangle() {
        c.x > lo.x && c.x < hi.x && c.y > lo.y && c.y < hi.y
    } else {
        vertex_inside(domain, false, true, lo, hi, c)
    }
}

/// The cell of `v` straight from the circumcentres of its star, if they all
/// lie strictly inside the convex `domain` and no neighbour is a sentinel:
/// the edge between the circumcentres of star triangles `k` and `k + 1` is
/// shared with the vertex between them; edges shorter than
/// [`EDGE_TOL`] × [`Polygon::scale`] (cocircular generators) are dropped,
/// the area is the shoelace sum over the whole ring. Returns `false`, with
/// `out` unspecified, if the cell needs clipping.
///
/// ```math
/// A = \tfrac12 \sum_k (\mathbf c_k - \mathbf c_0) \times (\mathbf c_{k+1} - \mathbf c_0),
/// \qquad P = \sum_k |\mathbf c_{k+1} - \mathbf c_k|
/// ```
pub(super) fn direct(
    mesh: &Mesh,
    at: &impl Points,
    vid: &[CellId],
    domain: &Polygon,
    v: u32,
    out: &mut CellGeometry,
) -> bool {
    let (lo, hi) = domain.bounding_box();
    let inside = |c| strictly_inside(domain, lo, hi, c);
    let tol = EDGE_TOL * domain.scale();
    let r0 = mesh.vtri[v as usize];
    let c0 = at.cc(rt(r0));
    if !inside(c0) {
        return false;
    }
    let (mut r, mut ca) = (r0, c0);
    let (mut area2, mut perimeter) = (0.0, 0.0);
    // The ring written as `RingWriter` writes it: consecutive edges meet at
    // the same circumcentre (one variable), so only after a dropped edge
    // can a gap corner be needed.
    let ring = out.ring_mut();
    let (mut dropped, mut end) = (false, c0);
    loop {
        let b = mesh.link_b(r);
        if b < SENTINELS {
            return false;
        }
        let rn = mesh.ccw(r);
        let cb = at.cc(rt(rn));
        if rn != r0 && !inside(cb) {
            return false;
        }
        area2 += (ca - c0).cross(cb - c0);
        let length = (cb - ca).norm2().sqrt();
        if length > tol {
            if dropped && !ring.is_empty() && !same_bits(end, ca) {
                push_one(ring, Corner::gap(end));
            }
            push_one(ring, Corner::cell(vid[b as usize], ca, length));
            (dropped, end) = (false, cb);
            perimeter += length;
        } else {
            dropped = true;
        }
        if rn == r0 {
            break;
        }
        (r, ca) = (rn, cb);
    }
    if let Some(first) = ring.first() {
        if !same_bits(end, first.a) {
            push_one(ring, Corner::gap(end));
        }
    }
    out.area = (0.5 * area2).max(0.0);
    out.perimeter = perimeter;
    true
}

/// Appends a corner, growing the buffer by one, not by doubling (a cell
/// keeps its buffer).
#[inline(always)]
fn push_one(ring: &mut Vec<Corner>, c: Corner) {
    if ring.len() == ring.capacity() {
        ring.reserve_exact(1);
    }
    ring.push(c);
}

/// The cell of `v` as the Voronoi polygon of its star (bounded, thanks to
/// the sentinels) clipped by the walls of the convex `domain`. Returns
/// `false` if a circumcentre is not finite or an edge shared with a
/// sentinel survives the clipping (neither happens to a valid mesh in
/// exact arithmetic; the caller then clips the domain in full).
pub(super) fn wall_clipped(
    mesh: &Mesh,
    at: &impl Points,
    vid: &[CellId],
    domain: &Polygon,
    scratch: &mut ClipScratch,
    v: u32,
    out: &mut CellGeometry,
) -> bool {
    let ring = scratch.ring();
    let r0 = mesh.vtri[v as usize];
    let mut r = r0;
    let (mut lo, mut hi) = (
        Vec2::new(f64::INFINITY, f64::INFINITY),
        Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    loop {
        let c = at.cc(rt(r));
        if !c.is_finite() {
            return false;
        }
        lo = Vec2::new(lo.x.min(c.x), lo.y.min(c.y));
        hi = Vec2::new(hi.x.max(c.x), hi.y.max(c.y));
        let b = mesh.link_b(r);
        let id = if b < SENTINELS { NIL } else { vid[b as usize] };
        ring.push(RingVertex {
            p: c,
            label: Neighbor::Cell(id),
            gen: at.pos(b),
        });
        r = mesh.ccw(r);
        if r == r0 {
            break;
        }
    }
    // The walls the polygon may cross: all, or in a rectangle those its
    // bounding box crosses (edge k of the rectangle: bottom, right, top, left).
    let walls = if domain.is_rectangle() {
        let (dl, dh) = domain.bounding_box();
        let mut m = 0u64;
        for (k, out) in [lo.y < dl.y, hi.x > dh.x, hi.y > dh.y, lo.x < dl.x]
            .into_iter()
            .enumerate()
        {
            if out {
                m |= 1 << k;
            }
        }
        // Vertices in the stored (counter-clockwise) order: find which
        // edge is the bottom one.
        rect_wall_mask(domain, m)
    } else {
        u64::MAX
    };
    clip_ring_by_walls(scratch, domain, at.pos(v), walls, out);
    !out.corners().iter().any(|c| c.is_cell(NIL))
}

/// What a patch ([`plan_patch`], [`write_patch`]) overwrote: the three corners from index `e - 1`, area
/// and perimeter.
#[derive(Clone, Debug)]
pub(super) struct PatchUndo {
    e: u32,
    corners: [Corner; 3],
    area: f64,
    perimeter: f64,
}

/// The corners before and after `e` in a ring of `n`.
#[inline]
fn around(e: usize, n: usize) -> (usize, usize) {
    (
        if e == 0 { n - 1 } else { e - 1 },
        if e + 1 == n { 0 } else { e + 1 },
    )
}

impl PatchUndo {
    /// What the patch `plan` of `g` will overwrite.
    #[inline]
    pub(super) fn of(g: &CellGeometry, plan: &PatchPlan) -> PatchUndo {
        let c = g.corners();
        PatchUndo {
            e: plan.e as u32,
            corners: [c[plan.ep], c[plan.e], c[plan.en]],
            area: g.area,
            perimeter: g.perimeter,
        }
    }

    /// Copies what a patch centred on edge `e` changed (the three corners,
    /// area and perimeter) from `from`, the patched polygon, to `to`, the
    /// polygon it was patched from.
    pub(super) fn copy_patch(e: usize, from: &CellGeometry, to: &mut CellGeometry) {
        let (src, dst) = (from.corners(), to.corners_mut());
        let (ep, en) = around(e, dst.len());
        dst[ep] = src[ep];
        dst[e] = src[e];
        dst[en] = src[en];
        to.area = from.area;
        to.perimeter = from.perimeter;
    }

    /// Puts the polygon back as it was before the patch.
    pub(super) fn undo(&self, g: &mut CellGeometry) {
        let c = g.corners_mut();
        let e = self.e as usize;
        let (ep, en) = around(e, c.len());
        c[ep] = self.corners[0];
        c[e] = self.corners[1];
        c[en] = self.corners[2];
        g.area = self.area;
        g.perimeter = self.perimeter;
    }
}

/// Where a neighbour's polygon is patched ([`plan_patch`]): the ids of the
/// cells across its edges before, at and after the patched one (`before`,
/// the moved cell, `after`), and the vertex slots of the neighbour itself,
/// `before` and `after` with the generator positions `pos` they index.
#[derive(Clone, Copy)]
pub(super) struct Around<'a> {
    pub(super) ids: [CellId; 3],
    pub(super) slots: [u32; 3],
    pub(super) pos: &'a [Vec2],
}

/// The patch of the polygon `from` (see [`plan_patch`]) written into `out` (`from` unchanged):
/// the index of the edge it centred on, or `None`, with `out` unchanged,
/// when it does not apply. For the preview of a move, which keeps no undo.
pub(super) fn patch_copy(
    domain: &Polygon,
    from: &CellGeometry,
    out: &mut CellGeometry,
    cells: Around<'_>,
    new_a: Vec2,
    new_b: Vec2,
) -> Option<usize> {
    let plan = plan_patch(domain, from, cells, new_a, new_b)?;
    out.copy_from(from);
    write_patch(out, &plan, new_a, new_b);
    Some(plan.e)
}

/// Where a patch applies ([`plan_patch`]): the edge with the moved cell
/// starts at corner `e`, between `ep` and `en`; the three edges' new lengths.
pub(super) struct PatchPlan {
    e: usize,
    ep: usize,
    en: usize,
    len_p: f64,
    len_e: f64,
    len_n: f64,
}

/// Whether a patch applies to the polygon `g` of a neighbour of the moved cell `moved` (whose
/// star kept its triangles): its edge with `moved` becomes
/// `new_a → new_b`, the edges before and after it, shared with `before`
/// and `after` (the neighbours around `moved` in the star), end and start
/// there. Done only when the result is bit for bit what a rebuild from the
/// mesh ([`direct`] or [`wall_clipped`]) would give:
///
/// - `g` is a closed ring (no gap corner: each edge ends where the next
///   starts, so no edge of non-zero length was dropped) and the edges
///   around the one with `moved` are cell edges with `before` and `after`
///   (no zero-length edge was dropped there, which the move could
///   lengthen);
/// - the two vertices of the edge with `moved` and both new vertices lie
///   strictly inside the domain, so that edge crosses no wall before or
///   after; so do the far ends of the edges before and after it, or, in a
///   rectangle, such a far end is where that edge meets a wall, computed
///   from its two generators and the wall alone
///   ([`bisector_meets_walls_alone`] of the cell and `before` or `after`,
///   at the positions [`Around`] gives)
///   and so unchanged; in a rectangle that is enough (the crossings
///   elsewhere lie exactly on the walls and are unchanged, and every
///   vertex that moves stays strictly inside, so the walls clipped and the
///   order of the clipped ring stay those of the rebuild), in another
///   convex domain every vertex must lie strictly inside (no wall edge);
/// - the three new lengths exceed the edge tolerance.
///
/// The edge with `moved` starts at corner `e`, so the patch writes the
/// points of corners `e` and `e + 1` and the lengths of `e - 1`, `e`,
/// `e + 1`. Area and perimeter are then summed again over all edges in the
/// rebuild's order ([`write_patch`]). Returns where and how, or `None`
/// when it does not apply; [`PatchUndo::of`] saves what it will overwrite.
#[inline]
pub(super) fn plan_patch(
    domain: &Polygon,
    g: &CellGeometry,
    cells: Around<'_>,
    new_a: Vec2,
    new_b: Vec2,
) -> Option<PatchPlan> {
    let [before, moved, after] = cells.ids;
    let c = g.corners();
    let n = c.len();
    if n < 3 {
        return None;
    }
    let rect = domain.is_rectangle();
    let (lo, hi) = domain.bounding_box();
    let e = c.iter().position(|x| x.is_cell(moved))?;
    let (ep, en) = around(e, n);
    let enn = if en + 1 == n { 0 } else { en + 1 };
    let (xp, xe, xn) = (&c[ep], &c[e], &c[en]);
    if !xp.is_cell(before) || !xn.is_cell(after) {
        return None;
    }
    // The whole ring closes (a gap anywhere: rebuilt), and outside a
    // rectangle has no wall edge.
    for x in c {
        if x.is_gap() || !(rect || (x.is_cell_edge() && strictly_inside(domain, lo, hi, x.a))) {
            return None;
        }
    }
    let xn_b = c[enn].a;
    for p in [new_a, new_b, xe.a, xn.a] {
        if !strictly_inside(domain, lo, hi, p) {
            return None;
        }
    }
    let (p_in, n_in) = (
        strictly_inside(domain, lo, hi, xp.a),
        strictly_inside(domain, lo, hi, xn_b),
    );
    if !(p_in && n_in || rect && far_ends_at_walls_kept(domain, cells, [p_in, n_in])) {
        return None;
    }
    let tol = EDGE_TOL * domain.scale();
    let len_p = (new_a - xp.a).norm2().sqrt();
    let len_e = (new_b - new_a).norm2().sqrt();
    let len_n = (xn_b - new_b).norm2().sqrt();
    if !(len_p > tol && len_e > tol && len_n > tol) {
        return None;
    }
    Some(PatchPlan {
        e,
        ep,
        en,
        len_p,
        len_e,
        len_n,
    })
}

/// Whether the far ends of the edges before and after the patched one
/// that are not strictly inside the rectangle (`inside`: which are) are
/// crossings a rebuild computes from the cell's and that edge's generators
/// alone (at the positions `cells` gives; see [`plan_patch`]).
/// Out of line: most patches have both far ends inside.
#[cold]
#[inline(never)]
fn far_ends_at_walls_kept(domain: &Polygon, cells: Around<'_>, inside: [bool; 2]) -> bool {
    let Around { pos, slots, .. } = cells;
    let site = pos[slots[0] as usize];
    let kept =
        (0..2).all(|k| inside[k] || bisector_meets_walls_alone(domain, site, pos[slots[k + 1] as usize]));
    #[cfg(test)]
    if kept {
        FAR_ENDS_AT_WALLS.with(|n| n.set(n.get() + 1));
    }
    kept
}

#[cfg(test)]
thread_local! {
    /// Tests: patches planned with a far end at a wall (this thread).
    pub(super) static FAR_ENDS_AT_WALLS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Writes the patch `plan` into `g`: the two new points and three lengths,
/// then area and perimeter summed again over all edges in the rebuild's
/// order (corner 0 the origin, edges from the first).
#[inline]
pub(super) fn write_patch(g: &mut CellGeometry, plan: &PatchPlan, new_a: Vec2, new_b: Vec2) {
    let c = g.corners_mut();
    c[plan.ep].length = plan.len_p;
    c[plan.e].a = new_a;
    c[plan.e].length = plan.len_e;
    c[plan.en].a = new_b;
    c[plan.en].length = plan.len_n;
    let o = c[0].a;
    let (mut area2, mut perimeter) = (0.0, 0.0);
    for w in c.windows(2) {
        area2 += (w[0].a - o).cross(w[1].a - o);
        perimeter += w[0].length;
    }
    let last = &c[c.len() - 1];
    area2 += (last.a - o).cross(c[0].a - o);
    perimeter += last.length;
    g.area = (0.5 * area2).max(0.0);
    g.perimeter = perimeter;
}

/// The domain-edge bitmask of the rectangle's sides in `sides` (bit 0
/// bottom, 1 right, 2 top, 3 left), whatever vertex the rectangle starts at
/// (each edge's side is found once, when the domain is made).
#[inline]
fn rect_wall_mask(domain: &Polygon, sides: u64) -> u64 {
    let mut m = 0u64;
    for (k, &side) in domain.rect_sides().iter().enumerate() {
        if sides & (1 << side) != 0 {
            m |= 1 << k;
        }
    }
    m
}
