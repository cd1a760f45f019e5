//! A cell's clipped Voronoi polygon from its star in the mesh, the two fast
//! ways (the general clipping of the domain by the neighbours' bisectors
//! is the fallback, in the caller).

use super::mesh::{rt, Mesh, NIL, SENTINELS};
use crate::geometry::clip::{clip_ring_by_walls, vertex_inside, ClipScratch, RingVertex, EDGE_TOL};
use crate::geometry::{CellGeometry, CellId, Edge, Neighbor, Polygon, Vec2};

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
pub(super) fn direct(mesh: &Mesh, vid: &[CellId], domain: &Polygon, v: u32, out: &mut CellGeometry) -> bool {
    let rect = domain.is_rectangle();
    let (lo, hi) = domain.bounding_box();
    let inside = |c| vertex_inside(domain, rect, true, lo, hi, c);
    let tol = EDGE_TOL * domain.scale();
    out.edges.clear();
    let r0 = mesh.vtri[v as usize];
    let c0 = mesh.cc[rt(r0)];
    if !inside(c0) {
        return false;
    }
    let (mut r, mut ca) = (r0, c0);
    let (mut area2, mut perimeter) = (0.0, 0.0);
    loop {
        let b = mesh.link_b(r);
        if b < SENTINELS {
            return false;
        }
        let rn = mesh.ccw(r);
        let cb = mesh.cc[rt(rn)];
        if rn != r0 && !inside(cb) {
            return false;
        }
        area2 += (ca - c0).cross(cb - c0);
        let length = (cb - ca).norm2().sqrt();
        if length > tol {
            out.edges.push(Edge {
                neighbor: Neighbor::Cell(vid[b as usize]),
                a: ca,
                b: cb,
                length,
            });
            perimeter += length;
        }
        if rn == r0 {
            break;
        }
        (r, ca) = (rn, cb);
    }
    out.area = (0.5 * area2).max(0.0);
    out.perimeter = perimeter;
    true
}

/// The cell of `v` as the Voronoi polygon of its star (bounded, thanks to
/// the sentinels) clipped by the walls of the convex `domain`. Returns
/// `false` if a circumcentre is not finite or an edge shared with a
/// sentinel survives the clipping (neither happens to a valid mesh in
/// exact arithmetic; the caller then clips the domain in full).
pub(super) fn wall_clipped(
    mesh: &Mesh,
    vid: &[CellId],
    domain: &Polygon,
    scratch: &mut ClipScratch,
    v: u32,
    out: &mut CellGeometry,
) -> bool {
    let ring = scratch.ring();
    let r0 = mesh.vtri[v as usize];
    let mut r = r0;
    loop {
        let c = mesh.cc[rt(r)];
        if !c.is_finite() {
            return false;
        }
        let b = mesh.link_b(r);
        let id = if b < SENTINELS { NIL } else { vid[b as usize] };
        ring.push(RingVertex {
            p: c,
            label: Neighbor::Cell(id),
            gen: mesh.pos[b as usize],
        });
        r = mesh.ccw(r);
        if r == r0 {
            break;
        }
    }
    clip_ring_by_walls(scratch, domain, mesh.pos[v as usize], out);
    !out.edges.iter().any(|e| e.neighbor == Neighbor::Cell(NIL))
}

/// What [`patch`] overwrote: the three edges from index `e - 1`, area and
/// perimeter.
#[derive(Clone, Debug)]
pub(super) struct PatchUndo {
    e: u32,
    edges: [Edge; 3],
    area: f64,
    perimeter: f64,
}

impl PatchUndo {
    /// Puts the polygon back as it was before the patch.
    pub(super) fn undo(&self, g: &mut CellGeometry) {
        let n = g.edges.len();
        let e = self.e as usize;
        let ep = if e == 0 { n - 1 } else { e - 1 };
        let en = if e + 1 == n { 0 } else { e + 1 };
        g.edges[ep] = self.edges[0];
        g.edges[e] = self.edges[1];
        g.edges[en] = self.edges[2];
        g.area = self.area;
        g.perimeter = self.perimeter;
    }
}

/// Patches the polygon `g` of a neighbour of the moved cell `moved` after
/// an in-place move: its edge with `moved` becomes `new_a → new_b`, the
/// edges before and after it end and start there. Done only when the
/// result is bit for bit what [`direct`] would build from the mesh: `g` is
/// a closed ring of cell edges with every vertex strictly inside the convex
/// domain (each edge ending where the next starts, so it was built by
/// `direct` and dropped no edge of non-zero length), both new vertices lie
/// strictly inside too, and the three new lengths exceed the edge
/// tolerance; area and perimeter are then summed again over all edges in
/// `direct`'s order. Returns what it overwrote, or `None`, having changed
/// nothing, when it does not apply.
pub(super) fn patch(
    domain: &Polygon,
    g: &mut CellGeometry,
    moved: CellId,
    new_a: Vec2,
    new_b: Vec2,
) -> Option<PatchUndo> {
    let n = g.edges.len();
    if n < 3 {
        return None;
    }
    let rect = domain.is_rectangle();
    let (lo, hi) = domain.bounding_box();
    let inside = |c| vertex_inside(domain, rect, true, lo, hi, c);
    if !inside(new_a) || !inside(new_b) {
        return None;
    }
    let mut e = n;
    let mut prev = g.edges[n - 1].b;
    for (k, x) in g.edges.iter().enumerate() {
        match x.neighbor {
            Neighbor::Cell(j) if prev == x.a && inside(x.a) => {
                if j == moved {
                    e = k;
                }
            }
            _ => return None,
        }
        prev = x.b;
    }
    if e == n {
        return None;
    }
    let ep = if e == 0 { n - 1 } else { e - 1 };
    let en = if e + 1 == n { 0 } else { e + 1 };
    let tol = EDGE_TOL * domain.scale();
    let len_p = (new_a - g.edges[ep].a).norm2().sqrt();
    let len_e = (new_b - new_a).norm2().sqrt();
    let len_n = (g.edges[en].b - new_b).norm2().sqrt();
    if !(len_p > tol && len_e > tol && len_n > tol) {
        return None;
    }
    let undo = PatchUndo {
        e: e as u32,
        edges: [g.edges[ep], g.edges[e], g.edges[en]],
        area: g.area,
        perimeter: g.perimeter,
    };
    g.edges[ep].b = new_a;
    g.edges[ep].length = len_p;
    g.edges[e].a = new_a;
    g.edges[e].b = new_b;
    g.edges[e].length = len_e;
    g.edges[en].a = new_b;
    g.edges[en].length = len_n;
    let o = g.edges[0].a;
    let (mut area2, mut perimeter) = (0.0, 0.0);
    for x in &g.edges {
        area2 += (x.a - o).cross(x.b - o);
        perimeter += x.length;
    }
    g.area = (0.5 * area2).max(0.0);
    g.perimeter = perimeter;
    Some(undo)
}
