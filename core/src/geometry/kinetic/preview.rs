//! A single move decided before it is written
//! ([`KineticTessellation::propose_move`]): the new circumcentres and
//! polygons of a certified in-place move go into a [`Preview`], the engine
//! decides on them, and only an accepted move is written
//! ([`KineticTessellation::apply_preview`]).

use super::cell;
use super::mesh::{self, Moved, NIL, SENTINELS};
use super::KineticTessellation;
use crate::geometry::change::{MoveError, PreviewCells, Proposal};
use crate::geometry::clip::ClipScratch;
use crate::geometry::vec2::Vec2;
use crate::geometry::{CellGeometry, CellId};

/// A single move decided before it is written ([`KineticTessellation::propose_move`]):
/// the moved slot and its target, its star triangles and their new
/// circumcentres, and the new polygons of the cells that change (the moved
/// cell and its neighbours), ascending by id. The buffers are kept from one
/// proposal to the next, so a proposal allocates nothing once they have
/// grown to the largest star.
#[derive(Clone, Debug, Default)]
pub(super) struct Preview {
    /// Whether the buffers hold a move not yet written or dropped.
    pub(super) ready: bool,
    v: u32,
    q: Vec2,
    tris: Vec<u32>,
    cc: Vec<Vec2>,
    /// The first `len` entries are the new polygons (the moved cell, then
    /// its neighbours counter-clockwise); the rest are spare buffers.
    cells: Vec<(CellId, CellGeometry)>,
    /// The first `len` cells' ids with their indices, ascending by id.
    order: Vec<(CellId, u32)>,
    slots: Vec<u32>,
    /// Per cell: the edge a patch centred on, or `NIL` (computed whole).
    patched: Vec<u32>,
    len: usize,
}

impl KineticTessellation {
    /// The single move of `id` to `p`, decided before it is written where
    /// it can be: when the move is certified in place in a convex domain
    /// and every changed polygon is one the fast paths compute (the moved
    /// cell straight from the circumcentres or clipped by the walls, each
    /// neighbour patched or likewise), nothing is changed; the new
    /// circumcentres and polygons go into the preview (bit for bit what
    /// [`move_cells`](Self::move_cells) would store), and
    /// [`apply_preview`](Self::apply_preview) writes them. Otherwise the
    /// move is made as `move_cells` makes it, reusing the classification.
    /// Errors as `move_cells`, with nothing changed.
    pub(crate) fn propose_move(&mut self, id: CellId, p: Vec2) -> Result<Proposal, MoveError> {
        self.preview.ready = false;
        let Some(v) = self.slot(id) else {
            return Err(MoveError::UnknownCell { id });
        };
        self.check_target(id, p)?;
        let q = mesh::mitigate(p);
        if self.mesh.pos[v as usize] == q {
            return self
                .move_cells_classified(&[(id, p)], None)
                .map(|()| Proposal::Moved);
        }
        let class = self.mesh.classify_move(v, q);
        let ok = class == Moved::InPlace
            && self.domain.is_convex()
            && self.journal.is_empty()
            && !self.mesh.is_dirty()
            && self.preview_in_place(id, v, q);
        if ok {
            self.counts.in_place += 1;
            self.preview.ready = true;
            return Ok(Proposal::Previewed);
        }
        self.move_cells_classified(&[(id, p)], Some(class))
            .map(|()| Proposal::Moved)
    }

    /// Computes the preview of the certified in-place move of slot `v`
    /// (cell `id`) to `q` (the star is [`Mesh::star`]); `false` if a
    /// polygon needs more than the fast paths.
    fn preview_in_place(&mut self, id: CellId, v: u32, q: Vec2) -> bool {
        let KineticTessellation {
            domain,
            mesh,
            vid,
            geom,
            scratch,
            preview: pv,
            ..
        } = self;
        let star = mesh.star();
        pv.tris.clear();
        pv.cc.clear();
        for &r in star.iter() {
            let t = mesh::rt(r);
            pv.tris.push(t as u32);
            pv.cc.push(mesh.circumcentre_at(t, v, q));
        }
        let at = cell::Displaced {
            mesh,
            v,
            q,
            tris: &pv.tris,
            cc: &pv.cc,
        };
        pv.len = 0;
        pv.slots.clear();
        let next = |pv_cells: &mut Vec<(CellId, CellGeometry)>, len: &mut usize, cid: CellId| {
            if *len == pv_cells.len() {
                pv_cells.push((cid, CellGeometry::default()));
            }
            pv_cells[*len].0 = cid;
            *len += 1;
            *len - 1
        };
        let k0 = next(&mut pv.cells, &mut pv.len, id);
        pv.slots.push(v);
        pv.patched.clear();
        pv.patched.push(NIL);
        let fast = |out: &mut CellGeometry, scratch: &mut ClipScratch, x: u32| {
            cell::direct(mesh, &at, vid, domain, x, out)
                || cell::wall_clipped(mesh, &at, vid, domain, scratch, x, out)
        };
        if !fast(&mut pv.cells[k0].1, scratch, v) {
            return false;
        }
        let d = star.len();
        let slot_id = |x: u32| if x < SENTINELS { NIL } else { vid[x as usize] };
        for k in 0..d {
            let j = mesh.link_a(star[k]);
            if j < SENTINELS {
                continue;
            }
            let km = if k == 0 { d - 1 } else { k - 1 };
            let (before, after) = (mesh.link_b(star[k]), mesh.link_a(star[km]));
            let around = cell::Around {
                ids: [slot_id(before), id, slot_id(after)],
                slots: [j, before, after],
                pos: &mesh.pos,
            };
            let kj = next(&mut pv.cells, &mut pv.len, vid[j as usize]);
            pv.slots.push(j);
            let out = &mut pv.cells[kj].1;
            match cell::patch_copy(domain, &geom[j as usize], out, around, pv.cc[k], pv.cc[km]) {
                Some(e) => pv.patched.push(e as u32),
                None if fast(out, scratch, j) => pv.patched.push(NIL),
                None => return false,
            }
        }
        // Ascending ids, the order in which the engine sums the changes
        // (an insertion sort of the few (id, index) pairs).
        pv.order.clear();
        for (k, c) in pv.cells[..pv.len].iter().enumerate() {
            pv.order.push((c.0, k as u32));
            let mut i = k;
            while i > 0 && pv.order[i - 1].0 > pv.order[i].0 {
                pv.order.swap(i - 1, i);
                i -= 1;
            }
        }
        pv.v = v;
        pv.q = q;
        true
    }

    /// The polygons of the previewed move (ascending ids; empty if none).
    pub(crate) fn preview(&self) -> PreviewCells<'_> {
        if self.preview.ready {
            PreviewCells::new(&self.preview.cells, &self.preview.order)
        } else {
            PreviewCells::none()
        }
    }

    /// Writes the previewed move: the generator, its star's circumcentres
    /// and the changed polygons (each copied into the cell's own buffer,
    /// kept within two edges of its polygon). Committed at once: there is
    /// nothing to revert.
    pub(crate) fn apply_preview(&mut self) {
        let pv = &mut self.preview;
        if !std::mem::take(&mut pv.ready) {
            return;
        }
        self.mesh.place(pv.v, pv.q, &pv.tris, &pv.cc);
        for (k, &slot) in pv.slots.iter().enumerate() {
            let to = &mut self.geom[slot as usize];
            let from = &pv.cells[k].1;
            match pv.patched[k] {
                // A patch changed three edges, the area and the perimeter.
                NIL => {
                    to.copy_exact(from);
                    to.trim();
                }
                e => cell::PatchUndo::copy_patch(e as usize, from, to),
            }
        }
    }
}
