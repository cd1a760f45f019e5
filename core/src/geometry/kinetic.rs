//! The kinetic backend of [`Tessellation`](super::Tessellation): our own
//! Delaunay triangulation ([`mesh`]), moved vertex by vertex.
//!
//! A move whose star stays valid and Delaunay (CGAL's
//! `is_delaunay_after_displacement` criterion: every star triangle stays
//! counter-clockwise, every spoke and link edge passes the in-circle test)
//! moves the vertex and nothing else; one that stays in its star's kernel
//! is followed by Lawson flips from a local stack; one that leaves it
//! removes the vertex (ear clipping) and inserts it again. No move is ever
//! refused for how it was made: only states that are invalid in themselves
//! (a generator on another one, or outside the domain) are errors.
//!
//! After the mesh changes, the circumcentres of the changed triangles are
//! recomputed once, and the polygon of every cell with a changed triangle
//! in its star is rebuilt from its star: straight from the cached
//! circumcentres when they all lie inside a convex domain, by clipping the
//! domain with the neighbours' bisectors otherwise (the cells at the walls,
//! and every cell of a non-convex domain the direct polygon does not
//! certify). A cell's polygon is a function of the mesh alone, so a
//! checkpoint stores the mesh and recomputes the polygons.

mod cell;
mod mesh;
mod preview;
#[cfg(test)]
mod tests;
mod wire;

use super::change::{check_generators, KineticCounts, MoveCounts, MoveError};
use super::clip::{clip_cell_with, voronoi_direct, ClipScratch};
use super::polygon::Polygon;
use super::vec2::Vec2;
use super::{CellGeometry, CellId};
use mesh::{Mark, Mesh, MeshError, Moved, NIL, SENTINELS};
use preview::Preview;

/// A polygon's undo record.
#[derive(Clone, Debug)]
enum GeomUndo {
    /// A copy of the whole committed polygon of a slot (in a pooled
    /// buffer: a cell keeps its own buffer, sized to its own polygons).
    Whole(u32, CellGeometry),
    /// The three edges around edge `e`, area and perimeter of a slot before
    /// a patch ([`cell::plan_patch`]).
    Patch(u32, cell::PatchUndo),
}

#[derive(Clone, Debug)]
enum Undo {
    /// A vertex slot was given to cell `id` (`fresh`: appended).
    Alloc {
        v: u32,
        fresh: bool,
        id: CellId,
    },
    /// Cell `id` left slot `v`.
    Free {
        v: u32,
        id: CellId,
    },
    Domain(Polygon),
    /// The mesh was replaced; this is the old one, with its journal.
    Mesh(Box<Mesh>),
}

/// The kinetic tessellation (see the module documentation).
#[derive(Clone, Debug)]
pub(crate) struct KineticTessellation {
    domain: Polygon,
    mesh: Mesh,
    /// Cell id of each vertex slot (`NIL` for sentinels and free slots).
    vid: Vec<CellId>,
    /// Clipped Voronoi cell of each vertex slot.
    geom: Vec<CellGeometry>,
    /// Per slot: the `call` that last rebuilt its geometry, or `call + 1`
    /// if it last patched it.
    gstamp: Vec<u32>,
    /// Per slot: `txn_start` when its whole polygon was saved (swapped out).
    gswap: Vec<u32>,
    /// Free vertex slots (a stack).
    vfree: Vec<u32>,
    index_of: Vec<u32>,
    ids: Vec<CellId>,
    journal: Vec<Undo>,
    /// How to put the polygons back as they were at the last commit, in
    /// the order the changes were made.
    gjournal: Vec<GeomUndo>,
    pool: Vec<CellGeometry>,
    /// Slots whose geometry was saved in this transaction.
    touched: Vec<u32>,
    affected: Vec<CellId>,
    /// Counts the geometry updates in steps of two (one per changing
    /// call); `txn_start` is its value when the transaction began.
    call: u32,
    txn_start: u32,
    scratch: ClipScratch,
    nbuf: Vec<(CellId, Vec2)>,
    star: Vec<u32>,
    vbuf: Vec<u32>,
    moved: Vec<u32>,
    counts: KineticCounts,
    preview: Preview,
    /// Why a decoded tessellation was refused (it is then empty).
    invalid: Option<String>,
    /// Cells inserted or removed since the slots were last laid out along
    /// the Hilbert curve (see [`KineticTessellation::relayout`]).
    churn: usize,
}

/// Below this many cells the tables fit the caches and no re-layout is made.
const RELAYOUT_MIN_CELLS: usize = 4096;

impl KineticTessellation {
    /// See [`Tessellation::new`](super::Tessellation::new).
    pub(crate) fn new(
        domain: Polygon,
        generators: &[(CellId, Vec2)],
    ) -> Result<KineticTessellation, MoveError> {
        check_generators(&domain, generators)?;
        let mut gens: Vec<(CellId, Vec2)> = generators
            .iter()
            .map(|&(id, p)| (id, mesh::mitigate(p)))
            .collect();
        let mut by_pos = gens.clone();
        by_pos.sort_unstable_by(|a, b| {
            a.1.x
                .total_cmp(&b.1.x)
                .then(a.1.y.total_cmp(&b.1.y))
                .then(a.0.cmp(&b.0))
        });
        if let Some(w) = by_pos.windows(2).find(|w| w[0].1 == w[1].1) {
            return Err(MoveError::Coincident {
                id: w[1].0,
                other: w[0].0,
            });
        }
        // The copies go as soon as they have served (24 B a cell each,
        // 24 MB of the peak at 10⁶ cells if they lived on).
        drop(by_pos);
        let (lo, hi) = domain.bounding_box();
        let s = mesh::sentinels(lo, hi);
        if s.iter().any(|p| !(p.x.abs() < 1e50 && p.y.abs() < 1e50)) {
            return Err(MoveError::NonFinite {
                id: generators.first().map_or(0, |g| g.0),
            });
        }
        // Vertex slots along a Hilbert curve over the domain, so that
        // neighbouring cells are neighbours in memory.
        super::hilbert::sort_hilbert_by(&mut gens, lo, hi, |g| g.1);
        let mut pos: Vec<Vec2> = s.to_vec();
        pos.extend(gens.iter().map(|g| g.1));
        let mesh = Mesh::build(pos, (SENTINELS..SENTINELS + gens.len() as u32).collect()).map_err(|_| {
            MoveError::NonFinite {
                id: generators.first().map_or(0, |g| g.0),
            }
        })?;
        let mut vid = vec![NIL; SENTINELS as usize];
        vid.extend(gens.iter().map(|g| g.0));
        drop(gens);
        let mut t = KineticTessellation::from_parts(domain, mesh, vid, Vec::new());
        t.recompute_all_geometry();
        Ok(t)
    }

    /// Assembles a tessellation from a mesh and its slot table (geometry not
    /// yet computed).
    fn from_parts(domain: Polygon, mut mesh: Mesh, vid: Vec<CellId>, vfree: Vec<u32>) -> KineticTessellation {
        mesh.start_recording();
        let n = vid.len();
        let mut ids: Vec<CellId> = vid.iter().copied().filter(|&id| id != NIL).collect();
        ids.sort_unstable();
        let mut index_of = vec![NIL; ids.last().map_or(0, |&m| m as usize + 1)];
        for (v, &id) in vid.iter().enumerate() {
            if id != NIL {
                index_of[id as usize] = v as u32;
            }
        }
        // (A decoded slot table's ids are bounded by its own id index,
        // checked before this.)
        KineticTessellation {
            domain,
            mesh,
            vid,
            geom: vec![CellGeometry::default(); n],
            gstamp: vec![0; n],
            gswap: vec![0; n],
            vfree,
            index_of,
            ids,
            journal: Vec::new(),
            gjournal: Vec::new(),
            pool: Vec::new(),
            touched: Vec::new(),
            affected: Vec::new(),
            call: 2,
            txn_start: 2,
            scratch: ClipScratch::default(),
            nbuf: Vec::new(),
            star: Vec::new(),
            vbuf: Vec::new(),
            moved: Vec::new(),
            counts: KineticCounts::default(),
            preview: Preview::default(),
            invalid: None,
            churn: 0,
        }
    }

    /// Computes every live cell's geometry outside any transaction.
    ///
    /// Each polygon is computed in a scratch buffer and copied into one
    /// allocation of its exact size, not grown an edge at a time in its own
    /// (which left the heap fragmented at 10⁶ cells); the values are the
    /// same.
    fn recompute_all_geometry(&mut self) {
        let mut scratch = CellGeometry::default();
        for v in SENTINELS..self.vid.len() as u32 {
            let vu = v as usize;
            if self.vid[vu] != NIL {
                std::mem::swap(&mut self.geom[vu], &mut scratch);
                self.compute(v);
                std::mem::swap(&mut self.geom[vu], &mut scratch);
                self.geom[vu].copy_exact(&scratch);
            }
        }
    }

    pub(crate) fn validate(&self) -> Result<(), String> {
        if let Some(e) = &self.invalid {
            return Err(e.clone());
        }
        if !self.journal.is_empty() || self.mesh.is_dirty() {
            return Err("a transaction is open".into());
        }
        self.check_tables()?;
        self.mesh.check()
    }

    /// The slot table agrees with the id tables and the mesh, and the
    /// sentinels keep clear of the domain.
    fn check_tables(&self) -> Result<(), String> {
        let nv = self.mesh.pos.len();
        if self.vid.len() != nv || self.geom.len() != nv || self.gstamp.len() != nv || self.gswap.len() != nv
        {
            return Err("slot tables of different lengths".into());
        }
        if self.vid[..SENTINELS as usize].iter().any(|&id| id != NIL) {
            return Err("a sentinel slot holds a cell".into());
        }
        let mut free = vec![false; nv];
        for &v in &self.vfree {
            let v = v as usize;
            if v < SENTINELS as usize || v >= nv || free[v] || self.vid[v] != NIL {
                return Err(format!("bad free vertex slot {v}"));
            }
            free[v] = true;
        }
        for (v, &is_free) in free.iter().enumerate().skip(SENTINELS as usize) {
            let live = self.vid[v] != NIL;
            if live == is_free {
                return Err(format!("vertex slot {v} is neither live nor free"));
            }
            if live != (self.mesh.vtri[v] != NIL) {
                return Err(format!("vertex slot {v}: cell and mesh disagree"));
            }
            if live && !self.domain.contains(self.mesh.pos[v]) {
                return Err(format!("cell {} lies outside the domain", self.vid[v]));
            }
        }
        if self.ids.windows(2).any(|w| w[0] >= w[1]) {
            return Err("ids are not unique".into());
        }
        let (lo, hi) = self.domain.bounding_box();
        if !mesh::sentinels_clear(&self.mesh.pos[..SENTINELS as usize], lo, hi) {
            return Err("the sentinels are too close to the domain".into());
        }
        Ok(())
    }

    pub(crate) fn domain(&self) -> &Polygon {
        &self.domain
    }

    pub(crate) fn len(&self) -> usize {
        self.ids.len()
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    #[inline]
    fn slot(&self, id: CellId) -> Option<u32> {
        match self.index_of.get(id as usize) {
            Some(&v) if v != NIL => Some(v),
            _ => None,
        }
    }

    pub(crate) fn contains(&self, id: CellId) -> bool {
        self.slot(id).is_some()
    }

    pub(crate) fn position(&self, id: CellId) -> Option<Vec2> {
        self.slot(id).map(|v| self.mesh.pos[v as usize])
    }

    pub(crate) fn ids(&self) -> &[CellId] {
        &self.ids
    }

    pub(crate) fn geometry(&self, id: CellId) -> &CellGeometry {
        let v = self
            .slot(id)
            .unwrap_or_else(|| panic!("Tessellation::geometry: unknown cell {id}"));
        &self.geom[v as usize]
    }

    pub(crate) fn neighbors(&self, id: CellId, out: &mut Vec<CellId>) {
        out.clear();
        if let Some(v) = self.slot(id) {
            let mut star = Vec::new();
            self.mesh.star_of(v, &mut star);
            for &r in &star {
                let a = self.mesh.link_a(r);
                if a >= SENTINELS {
                    out.push(self.vid[a as usize]);
                }
            }
        }
    }

    pub(crate) fn affected(&self) -> &[CellId] {
        &self.affected
    }

    pub(crate) fn move_counts(&self) -> MoveCounts {
        MoveCounts {
            in_place: self.counts.in_place,
            retriangulated: self.counts.flipped + self.counts.reinserted,
        }
    }

    pub(crate) fn kinetic_counts(&self) -> KineticCounts {
        KineticCounts {
            flips: self.mesh.flips,
            ..self.counts
        }
    }

    fn check_target(&self, id: CellId, p: Vec2) -> Result<(), MoveError> {
        if !p.is_finite() {
            return Err(MoveError::NonFinite { id });
        }
        if !self.domain.contains(p) {
            return Err(MoveError::OutsideDomain { id, x: p.x, y: p.y });
        }
        Ok(())
    }

    /// Undoes the mesh and slot changes since the marks. A mesh replaced
    /// since then is rolled back whole and the one before it restored,
    /// whose journal then holds the rest.
    fn rollback(&mut self, mark: (Mark, usize)) {
        while self.journal.len() > mark.1 {
            if let Some(u) = self.journal.pop() {
                self.undo(u);
            }
        }
        self.mesh.rollback(mark.0);
    }

    fn marks(&mut self) -> (Mark, usize) {
        (self.mesh.mark(), self.journal.len())
    }

    pub(crate) fn move_cells(&mut self, moves: &[(CellId, Vec2)]) -> Result<(), MoveError> {
        self.preview.ready = false;
        self.move_cells_classified(moves, None)
    }

    /// [`move_cells`](Self::move_cells), the first move already classified
    /// by [`Mesh::classify_move`] as `first` (if given; nothing changed since).
    fn move_cells_classified(
        &mut self,
        moves: &[(CellId, Vec2)],
        first: Option<Moved>,
    ) -> Result<(), MoveError> {
        for &(id, p) in moves {
            if self.slot(id).is_none() {
                return Err(MoveError::UnknownCell { id });
            }
            self.check_target(id, p)?;
        }
        let mark = self.marks();
        let before = self.counts;
        let mut moved = std::mem::take(&mut self.moved);
        moved.clear();
        for (k, &(id, p)) in moves.iter().enumerate() {
            let v = self.index_of[id as usize];
            let here = self.mesh.mark();
            let q = mesh::mitigate(p);
            let made = match first {
                Some(class) if k == 0 => self.mesh.finish_move(v, q, class),
                _ => self.mesh.move_vertex(v, q),
            };
            match made {
                Ok(Moved::InPlace) => self.counts.in_place += 1,
                Ok(Moved::Flipped) => self.counts.flipped += 1,
                Ok(Moved::Reinserted) => self.counts.reinserted += 1,
                Err(MeshError::Coincident(w)) => {
                    self.rollback(mark);
                    self.counts = before;
                    self.moved = moved;
                    return Err(MoveError::Coincident {
                        id,
                        other: self.vid[w as usize],
                    });
                }
                Err(MeshError::Degenerate) => {
                    // Unreachable for coordinates inside the predicates'
                    // range: move the generator and rebuild the mesh.
                    self.mesh.rollback(here);
                    self.mesh.set_pos(v, mesh::mitigate(p));
                    self.replace_mesh(None);
                    self.counts.reinserted += 1;
                }
            }
            moved.push(v);
        }
        if self.counts.rebuilds == before.rebuilds {
            self.update_after_moves(&moved);
        } else {
            self.update_all();
        }
        self.moved = moved;
        Ok(())
    }

    pub(crate) fn insert_cell(&mut self, id: CellId, pos: Vec2) -> Result<(), MoveError> {
        self.preview.ready = false;
        if self.slot(id).is_some() {
            return Err(MoveError::DuplicateId { id });
        }
        self.check_target(id, pos)?;
        let pos = mesh::mitigate(pos);
        let mark = self.marks();
        let v = match self.vfree.pop() {
            Some(v) => {
                self.mesh.set_pos(v, pos);
                self.journal.push(Undo::Alloc { v, fresh: false, id });
                v
            }
            None => {
                let v = self.mesh.push_vertex(pos);
                self.vid.push(NIL);
                self.geom.push(CellGeometry::default());
                self.gstamp.push(0);
                self.gswap.push(0);
                self.journal.push(Undo::Alloc { v, fresh: true, id });
                v
            }
        };
        self.attach_id(v, id);
        self.churn += 1;
        let hint = self.mesh.last;
        let here = self.mesh.mark();
        match self.mesh.insert_vertex(v, hint) {
            Ok(()) => {}
            Err(MeshError::Coincident(w)) => {
                let other = self.vid[w as usize];
                self.rollback(mark);
                return Err(MoveError::Coincident { id, other });
            }
            Err(MeshError::Degenerate) => {
                self.mesh.rollback(here);
                self.replace_mesh(None);
                self.update_all();
                return Ok(());
            }
        }
        self.update_geometry();
        Ok(())
    }

    pub(crate) fn remove_cell(&mut self, id: CellId) -> Result<(), MoveError> {
        self.preview.ready = false;
        let Some(v) = self.slot(id) else {
            return Err(MoveError::UnknownCell { id });
        };
        let m = self.mesh.mark();
        if self.mesh.remove_vertex(v).is_err() {
            self.mesh.rollback(m);
            self.detach_id(v, id);
            self.replace_mesh(None);
            self.update_all();
        } else {
            self.detach_id(v, id);
            self.update_geometry();
        }
        Ok(())
    }

    fn attach_id(&mut self, v: u32, id: CellId) {
        self.vid[v as usize] = id;
        if id as usize >= self.index_of.len() {
            self.index_of.resize(id as usize + 1, NIL);
        }
        self.index_of[id as usize] = v;
        let at = self.ids.partition_point(|&x| x < id);
        self.ids.insert(at, id);
    }

    fn detach_id(&mut self, v: u32, id: CellId) {
        self.vid[v as usize] = NIL;
        self.index_of[id as usize] = NIL;
        if let Ok(at) = self.ids.binary_search(&id) {
            self.ids.remove(at);
        }
        self.vfree.push(v);
        self.journal.push(Undo::Free { v, id });
        self.churn += 1;
    }

    fn undo(&mut self, u: Undo) {
        match u {
            Undo::Alloc { v, fresh, id } => {
                self.vid[v as usize] = NIL;
                self.index_of[id as usize] = NIL;
                if let Ok(at) = self.ids.binary_search(&id) {
                    self.ids.remove(at);
                }
                if fresh {
                    self.vid.pop();
                    self.geom.pop();
                    self.gstamp.pop();
                    self.gswap.pop();
                } else {
                    self.vfree.push(v);
                }
            }
            Undo::Free { v, id } => {
                let back = self.vfree.pop();
                debug_assert_eq!(back, Some(v));
                self.vid[v as usize] = id;
                self.index_of[id as usize] = v;
                let at = self.ids.partition_point(|&x| x < id);
                self.ids.insert(at, id);
            }
            Undo::Domain(d) => self.domain = d,
            Undo::Mesh(old) => {
                // The newer mesh's whole journal is later than the swap.
                self.mesh.rollback(Mark::START);
                self.mesh = *old;
            }
        }
    }

    pub(crate) fn commit(&mut self) {
        self.preview.ready = false;
        self.mesh.commit();
        self.journal.clear();
        for u in self.gjournal.drain(..) {
            if let GeomUndo::Whole(_, g) = u {
                self.pool.push(g);
            }
        }
        self.end_transaction();
        if self.len() >= RELAYOUT_MIN_CELLS && 4 * self.churn > self.len() {
            self.relayout();
        }
    }

    /// Lays the vertex slots out along a Hilbert curve over the domain
    /// again (deaths leave free slots, and a daughter takes a free slot
    /// wherever it is) and the triangles after them, dropping free slots.
    /// Nothing computed from the tessellation changes (every star is walked
    /// from the same corner; `tests.rs` checks the bits). Between
    /// transactions only; [`commit`](Self::commit) calls it when a quarter
    /// of the cells were inserted or removed since the last time.
    pub(crate) fn relayout(&mut self) {
        self.preview.ready = false;
        self.churn = 0;
        let nv = self.vid.len();
        let mut live: Vec<u32> = (SENTINELS..nv as u32)
            .filter(|&v| self.vid[v as usize] != NIL)
            .collect();
        let (lo, hi) = self.domain.bounding_box();
        let pos = &self.mesh.pos;
        super::hilbert::sort_hilbert_by(&mut live, lo, hi, |&v| pos[v as usize]);
        let mut vmap = vec![NIL; nv];
        for v in 0..SENTINELS {
            vmap[v as usize] = v;
        }
        for (k, &v) in live.iter().enumerate() {
            vmap[v as usize] = SENTINELS + k as u32;
        }
        let n = SENTINELS as usize + live.len();
        self.mesh.relayout(&vmap, n);
        let mut vid = vec![NIL; n];
        let mut geom = vec![CellGeometry::default(); n];
        for (v, &to) in vmap.iter().enumerate().skip(SENTINELS as usize) {
            if to != NIL {
                vid[to as usize] = self.vid[v];
                geom[to as usize] = std::mem::take(&mut self.geom[v]);
                self.index_of[self.vid[v] as usize] = to;
            }
        }
        self.vid = vid;
        self.geom = geom;
        self.gstamp = vec![0; n];
        self.gswap = vec![0; n];
        self.vfree.clear();
    }

    pub(crate) fn revert(&mut self) {
        self.preview.ready = false;
        while let Some(u) = self.gjournal.pop() {
            match u {
                GeomUndo::Whole(v, g) => {
                    copy_geometry(&g, &mut self.geom[v as usize]);
                    self.pool.push(g);
                }
                GeomUndo::Patch(v, p) => p.undo(&mut self.geom[v as usize]),
            }
        }
        while let Some(u) = self.journal.pop() {
            self.undo(u);
        }
        self.mesh.revert();
        self.end_transaction();
    }

    fn end_transaction(&mut self) {
        self.touched.clear();
        self.affected.clear();
        if self.call > u32::MAX - 1_000_000 {
            self.gstamp.iter_mut().for_each(|s| *s = 0);
            self.gswap.iter_mut().for_each(|s| *s = 0);
            self.call = 2;
        }
        self.call += 2;
        self.txn_start = self.call;
    }

    pub(crate) fn set_domain(&mut self, domain: Polygon) -> Result<(), MoveError> {
        self.preview.ready = false;
        for &id in &self.ids {
            let p = self.mesh.pos[self.index_of[id as usize] as usize];
            if !domain.contains(p) {
                return Err(MoveError::OutsideDomain { id, x: p.x, y: p.y });
            }
        }
        let (lo, hi) = domain.bounding_box();
        let old = std::mem::replace(&mut self.domain, domain);
        self.journal.push(Undo::Domain(old));
        if !mesh::sentinels_clear(&self.mesh.pos[..SENTINELS as usize], lo, hi) {
            self.replace_mesh(Some(mesh::sentinels(lo, hi)));
        }
        self.update_all();
        Ok(())
    }

    pub(crate) fn rebuild(&mut self) {
        self.preview.ready = false;
        self.replace_mesh(None);
        self.update_all();
    }

    /// Builds a fresh mesh of the live slots (with new sentinels, if
    /// given); the old one, with its journal, goes into the journal.
    fn replace_mesh(&mut self, sentinels: Option<[Vec2; 4]>) {
        let mut pos = self.mesh.pos.clone();
        if let Some(s) = sentinels {
            pos[..SENTINELS as usize].copy_from_slice(&s);
        }
        // Inserted along a Hilbert curve by position, ties by id: the
        // order does not depend on the slots.
        let mut live: Vec<u32> = (SENTINELS..self.vid.len() as u32)
            .filter(|&v| self.vid[v as usize] != NIL)
            .collect();
        let vid = &self.vid;
        live.sort_unstable_by_key(|&v| vid[v as usize]);
        let (lo, hi) = self.domain.bounding_box();
        super::hilbert::sort_hilbert_by(&mut live, lo, hi, |&v| pos[v as usize]);
        let mut fresh = match Mesh::build(pos, live) {
            Ok(m) => m,
            Err(e) => panic!("Tessellation: rebuilding the mesh failed ({e:?})"),
        };
        fresh.start_recording();
        let old = std::mem::replace(&mut self.mesh, fresh);
        self.journal.push(Undo::Mesh(Box::new(old)));
        self.counts.rebuilds += 1;
    }

    /// Updates every cell (the circumcentres are up to date).
    fn update_all(&mut self) {
        let mut verts = std::mem::take(&mut self.vbuf);
        verts.clear();
        self.mesh.refresh_dirty(|_| {});
        verts.extend((SENTINELS..self.vid.len() as u32).filter(|&v| self.vid[v as usize] != NIL));
        self.rebuild_cells(&verts);
        self.vbuf = verts;
    }

    /// Recomputes the circumcentres of the changed triangles and rebuilds
    /// the polygon of every live cell with one of them in its star.
    fn update_geometry(&mut self) {
        let mut verts = std::mem::take(&mut self.vbuf);
        verts.clear();
        self.mesh.refresh_dirty(|tv| verts.extend_from_slice(tv));
        self.rebuild_cells(&verts);
        self.vbuf = verts;
    }

    /// Rebuilds the polygons of the live cells among `verts` once each
    /// (saving the committed polygon first), then lists the affected cells.
    fn rebuild_cells(&mut self, verts: &[u32]) {
        self.call += 2;
        self.rebuild_each(verts);
        self.list_affected();
    }

    /// Rebuilds each live slot among `verts` not rebuilt in this call yet.
    fn rebuild_each(&mut self, verts: &[u32]) {
        for &v in verts {
            if v >= SENTINELS && self.vid[v as usize] != NIL && self.gstamp[v as usize] != self.call {
                self.rebuild_cell(v);
            }
        }
    }

    /// Rebuilds the polygon of the live slot `v`, saving a copy of the
    /// committed one first unless it was saved whole already.
    #[inline]
    fn rebuild_cell(&mut self, v: u32) {
        let vu = v as usize;
        if self.gstamp[vu] < self.txn_start {
            self.touched.push(v);
        }
        if self.gswap[vu] != self.txn_start {
            let mut g = self.pool.pop().unwrap_or_default();
            copy_geometry(&self.geom[vu], &mut g);
            self.gjournal.push(GeomUndo::Whole(v, g));
            self.gswap[vu] = self.txn_start;
        }
        self.gstamp[vu] = self.call;
        self.compute(v);
    }

    /// The geometry update after moves of the slots `moved`: the moved
    /// cells and every vertex of a triangle whose vertex set changed (flips,
    /// removals, insertions) are rebuilt; every other neighbour of a moved
    /// cell has kept its star, and only the circumcentres of its triangles
    /// with moved cells changed, so its polygon is patched in the three
    /// edges around the two it shares with each moved neighbour, when
    /// [`cell::plan_patch`] finds it bit for bit as a rebuild would (rebuilt
    /// otherwise).
    fn update_after_moves(&mut self, moved: &[u32]) {
        self.mesh.refresh_dirty(|_| {});
        self.call += 2;
        self.rebuild_each(moved);
        let mut verts = std::mem::take(&mut self.vbuf);
        verts.clear();
        for &t in &self.mesh.reshaped {
            let tri = &self.mesh.tri[t as usize];
            if !tri.is_free() {
                verts.extend_from_slice(&tri.v);
            }
        }
        self.rebuild_each(&verts);
        self.vbuf = verts;
        let convex = self.domain.is_convex();
        let mut star = std::mem::take(&mut self.star);
        for &v in moved {
            let id = self.vid[v as usize];
            self.mesh.star_of(v, &mut star);
            let d = star.len();
            for k in 0..d {
                let j = self.mesh.link_a(star[k]);
                let ju = j as usize;
                if j < SENTINELS || self.gstamp[ju] == self.call {
                    continue;
                }
                // j = a_k between the star triangles (v, a_{k-1}, a_k) and
                // (v, a_k, a_{k+1}); in j's polygon the edge with v runs
                // from the latter's circumcentre to the former's, after
                // the edge with a_{k+1} and before the one with a_{k-1}.
                let km = if k == 0 { d - 1 } else { k - 1 };
                let new_a = self.mesh.cc[mesh::rt(star[k])];
                let new_b = self.mesh.cc[mesh::rt(star[km])];
                let slot_id = |x: u32| if x < SENTINELS { NIL } else { self.vid[x as usize] };
                let (before, after) = (self.mesh.link_b(star[k]), self.mesh.link_a(star[km]));
                let around = cell::Around {
                    ids: [slot_id(before), id, slot_id(after)],
                    slots: [j, before, after],
                    pos: &self.mesh.pos,
                };
                let plan = if convex {
                    cell::plan_patch(&self.domain, &self.geom[ju], around, new_a, new_b)
                } else {
                    None
                };
                match plan {
                    Some(plan) => {
                        if self.gstamp[ju] < self.txn_start {
                            self.touched.push(j);
                        }
                        // Saved unless the whole polygon was saved already.
                        if self.gswap[ju] != self.txn_start {
                            let undo = cell::PatchUndo::of(&self.geom[ju], &plan);
                            self.gjournal.push(GeomUndo::Patch(j, undo));
                        }
                        cell::write_patch(&mut self.geom[ju], &plan, new_a, new_b);
                        self.gstamp[ju] = self.call + 1;
                    }
                    None => self.rebuild_cell(j),
                }
            }
        }
        self.star = star;
        self.list_affected();
    }

    /// The live cells among the slots touched in this transaction, ascending.
    fn list_affected(&mut self) {
        self.affected.clear();
        for &v in &self.touched {
            let id = self.vid[v as usize];
            if id != NIL {
                self.affected.push(id);
            }
        }
        // `touched` has each slot once.
        self.affected.sort_unstable();
    }

    /// The clipped Voronoi cell of slot `v` from its star: straight from
    /// the cached circumcentres when they all lie strictly inside a convex
    /// domain; else, for a convex domain, that polygon clipped by the walls;
    /// else (a non-convex domain, a degenerate circumcentre) the domain
    /// clipped by the neighbours' bisectors.
    fn compute(&mut self, v: u32) {
        self.compute_polygon(v);
        // Keep the edge buffer close to its polygon (the clipping paths
        // grow it by doubling; the direct one by one edge at a time).
        self.geom[v as usize].trim();
    }

    fn compute_polygon(&mut self, v: u32) {
        let KineticTessellation {
            domain,
            mesh,
            vid,
            geom,
            scratch,
            nbuf,
            star,
            ..
        } = self;
        let out = &mut geom[v as usize];
        let site = mesh.pos[v as usize];
        if domain.is_convex() {
            if cell::direct(mesh, mesh, vid, domain, v, out) {
                return;
            }
            if cell::wall_clipped(mesh, mesh, vid, domain, scratch, v, out) {
                return;
            }
        }
        mesh.star_of(v, star);
        nbuf.clear();
        let mut surrounded = true;
        for &r in star.iter() {
            let a = mesh.link_a(r);
            if a < SENTINELS {
                surrounded = false;
            } else {
                nbuf.push((vid[a as usize], mesh.pos[a as usize]));
            }
        }
        if !domain.is_convex() && surrounded && voronoi_direct(scratch, domain, site, nbuf, out) {
            return;
        }
        clip_cell_with(scratch, domain, site, nbuf.iter().copied(), out);
    }
}

/// Copies `from` into `to`, reusing `to`'s buffer.
#[inline]
fn copy_geometry(from: &CellGeometry, to: &mut CellGeometry) {
    to.copy_from(from);
}
