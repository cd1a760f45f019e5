//! The spade backend of [`SpadeTessellation`](super::SpadeTessellation): a spade
//! Delaunay triangulation, vertices moved in place when a certified test
//! allows it and removed and re-inserted otherwise.

use super::change::{check_generators, MoveCounts, MoveError};
use super::clip::{
    circumcentre, clip_cell_with, direct_from_vertices, vertex_inside, voronoi_direct, ClipScratch, EDGE_TOL,
};
use super::polygon::Polygon;
use super::vec2::Vec2;
use super::{CellGeometry, CellId};
use serde::{Deserialize, Serialize};
use spade::handles::FixedVertexHandle;
use spade::{DelaunayTriangulation, HasPosition, Point2, PositionInTriangulation, Triangulation};

mod in_place;
#[cfg(test)]
mod tests;

use in_place::{links_stay_delaunay, patch_slot, slot_of, touch_geometry, Link};

/// Vertex data stored in the Delaunay triangulation.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct Site {
    /// Position handed to spade (underflow-mitigated copy of `pos`).
    spade: Point2<f64>,
    /// The true generator position (µm).
    pos: Vec2,
    id: CellId,
}

impl HasPosition for Site {
    type Scalar = f64;
    #[inline]
    fn position(&self) -> Point2<f64> {
        self.spade
    }
}

impl Site {
    fn new(id: CellId, pos: Vec2) -> Site {
        Site {
            spade: spade_point(pos),
            pos,
            id,
        }
    }
}

#[inline]
fn spade_point(p: Vec2) -> Point2<f64> {
    spade::mitigate_underflow(Point2::new(p.x, p.y))
}

type Dt = DelaunayTriangulation<Site>;

#[derive(Clone, Debug, Serialize, Deserialize)]
struct CellData {
    id: CellId,
    pos: Vec2,
    handle: FixedVertexHandle,
    geom: CellGeometry,
    /// Whether the geometry at the last commit is already in `saved`.
    saved: bool,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
enum Undo {
    Moved { id: CellId, old: Vec2 },
    Inserted { id: CellId },
    Removed { id: CellId, pos: Vec2 },
    Domain(Polygon),
}

const NONE: u32 = u32::MAX;

/// Below this many cells the data fit the caches and a periodic re-layout of
/// the triangulation ([`SpadeTessellation::commit`]) costs more than it saves
/// (measured: neutral to −4 % at 10⁴ cells, +10 % at 10⁵).
const RELAYOUT_MIN_CELLS: usize = 32_768;

/// Domain-clipped Voronoi tessellation of a set of generators (µm), kept up
/// to date under moves, insertions and removals, with transactional
/// [`commit`](SpadeTessellation::commit) / [`revert`](SpadeTessellation::revert).
///
/// The cell of generator `i` is
///
/// ```math
/// C_i = D \cap \{\mathbf x : |\mathbf x - \mathbf p_i| \le |\mathbf x - \mathbf p_j|\ \forall j\},
/// ```
///
/// computed by clipping the domain `D` with the bisectors of the Delaunay
/// neighbours of `i` (see [`clip_cell`](super::clip_cell)).
///
/// Internally a spade Delaunay triangulation carries the ids; maps from id
/// to cell data are `Vec`-indexed (memory grows with the largest id ever
/// used, 4 bytes per id), no hashing, so everything is deterministic.
///
/// It serialises (for checkpoints) with spade's arrays as they are, so a
/// restored tessellation walks its triangulation in the same order and
/// computes bit-identical geometry; scratch buffers are not saved.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct SpadeTessellation {
    domain: Polygon,
    dt: Dt,
    cells: Vec<CellData>,
    index_of: Vec<u32>,
    ids: Vec<CellId>,
    journal: Vec<Undo>,
    saved: Vec<(CellId, CellGeometry)>,
    #[serde(skip)]
    pool: Vec<CellGeometry>,
    affected: Vec<CellId>,
    #[serde(skip)]
    pending: Vec<CellId>,
    #[serde(skip)]
    scratch: ClipScratch,
    #[serde(skip)]
    nbuf: Vec<(CellId, Vec2)>,
    /// Neighbours and circumcentres of the star of an in-place move (see
    /// `recompute_in_place`; `compute` uses `nbuf`).
    #[serde(skip)]
    star: Vec<(CellId, Vec2)>,
    #[serde(skip)]
    cbuf: Vec<Vec2>,
    /// The star of a move being tested (see `star_stays_delaunay`).
    #[serde(skip)]
    links: Vec<Link>,
    /// spade removals/insertions since the triangulation was last laid out
    /// in id order (see [`SpadeTessellation::commit`]).
    churn: usize,
    /// How the moves of [`SpadeTessellation::move_cells`] went (diagnostics; not
    /// part of the state, so not saved).
    #[serde(skip)]
    move_counts: MoveCounts,
}

impl SpadeTessellation {
    /// Builds the tessellation of `generators` (id, position in µm) in
    /// `domain`. All positions must be finite, inside the closed domain and
    /// pairwise distinct; ids must be distinct (they may be sparse).
    pub fn new(domain: Polygon, generators: &[(CellId, Vec2)]) -> Result<SpadeTessellation, MoveError> {
        check_generators(&domain, generators)?;
        let mut by_id: Vec<CellId> = generators.iter().map(|g| g.0).collect();
        by_id.sort_unstable();
        let mut by_pos: Vec<Site> = generators.iter().map(|&(id, p)| Site::new(id, p)).collect();
        by_pos.sort_unstable_by(|a, b| {
            a.spade
                .x
                .total_cmp(&b.spade.x)
                .then(a.spade.y.total_cmp(&b.spade.y))
                .then(a.id.cmp(&b.id))
        });
        if let Some(w) = by_pos.windows(2).find(|w| w[0].spade == w[1].spade) {
            return Err(MoveError::Coincident {
                id: w[1].id,
                other: w[0].id,
            });
        }
        let mut t = SpadeTessellation {
            domain,
            dt: Dt::new(),
            cells: Vec::with_capacity(generators.len()),
            index_of: Vec::new(),
            ids: by_id,
            journal: Vec::new(),
            saved: Vec::new(),
            pool: Vec::new(),
            affected: Vec::new(),
            pending: Vec::new(),
            scratch: ClipScratch::default(),
            nbuf: Vec::new(),
            star: Vec::new(),
            cbuf: Vec::new(),
            links: Vec::new(),
            churn: 0,
            move_counts: MoveCounts::default(),
        };
        let max_id = t.ids.last().copied();
        if let Some(m) = max_id {
            t.index_of = vec![NONE; m as usize + 1];
        }
        for &(id, pos) in generators {
            t.index_of[id as usize] = t.cells.len() as u32;
            t.cells.push(CellData {
                id,
                pos,
                handle: FixedVertexHandle::from_index(0),
                geom: CellGeometry::default(),
                saved: false,
            });
        }
        t.triangulate().map_err(|_| {
            let id = generators
                .iter()
                .find(|g| spade::validate_vertex(&spade_point(g.1)).is_err())
                .map_or(0, |g| g.0);
            MoveError::NonFinite { id }
        })?;
        for k in 0..t.cells.len() {
            t.compute(k);
        }
        Ok(t)
    }

    /// (Re)builds the triangulation from the cells in ascending id order.
    fn triangulate(&mut self) -> Result<(), spade::InsertionError> {
        let sites: Vec<Site> = self
            .ids
            .iter()
            .map(|&id| {
                let c = &self.cells[self.index_of[id as usize] as usize];
                Site::new(id, c.pos)
            })
            .collect();
        // Incremental insertion in id order, each hinted by its predecessor:
        // linear time for spatially sorted ids, and spade's edge and face
        // arrays then follow the same order (cache-friendly).
        let mut dt = Dt::with_capacity(sites.len(), 3 * sites.len(), 2 * sites.len());
        let mut last: Option<FixedVertexHandle> = None;
        for site in sites {
            last = Some(match last {
                Some(h) => dt.insert_with_hint(site, h)?,
                None => dt.insert(site)?,
            });
        }
        self.dt = dt;
        for v in self.dt.fixed_vertices() {
            let id = self.dt.vertex(v).data().id;
            let k = self.index_of[id as usize] as usize;
            self.cells[k].handle = v;
        }
        Ok(())
    }

    /// Consistency of a deserialised tessellation (a checkpoint): the id
    /// tables agree with each other and with spade's vertices, and no
    /// transaction is open. Corruption beyond this is caught by the
    /// checkpoint's checksum.
    pub fn validate(&self) -> Result<(), String> {
        if !self.journal.is_empty() {
            return Err("a transaction is open".into());
        }
        if self.cells.len() != self.ids.len() || self.dt.num_vertices() != self.cells.len() {
            return Err(format!(
                "{} cells, {} ids, {} triangulation vertices",
                self.cells.len(),
                self.ids.len(),
                self.dt.num_vertices()
            ));
        }
        for (k, c) in self.cells.iter().enumerate() {
            if slot_of(&self.index_of, c.id) != Some(k) {
                return Err(format!("cell {} is not indexed", c.id));
            }
            if c.handle.index() >= self.dt.num_vertices() || self.dt.vertex(c.handle).data().id != c.id {
                return Err(format!("cell {} has a stale triangulation handle", c.id));
            }
        }
        if self.ids.windows(2).any(|w| w[0] >= w[1]) {
            return Err("ids are not strictly ascending".into());
        }
        Ok(())
    }

    /// The domain polygon.
    pub fn domain(&self) -> &Polygon {
        &self.domain
    }

    /// Number of live cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    #[inline]
    fn slot(&self, id: CellId) -> Option<usize> {
        match self.index_of.get(id as usize) {
            Some(&k) if k != NONE => Some(k as usize),
            _ => None,
        }
    }

    /// Whether `id` is a live cell.
    pub fn contains(&self, id: CellId) -> bool {
        self.slot(id).is_some()
    }

    /// Generator position of `id` (µm), `None` if unknown.
    pub fn position(&self, id: CellId) -> Option<Vec2> {
        self.slot(id).map(|k| self.cells[k].pos)
    }

    /// Live ids, ascending.
    pub fn ids(&self) -> &[CellId] {
        &self.ids
    }

    /// The cached clipped Voronoi cell of `id`; always up to date.
    ///
    /// # Panics
    /// If `id` is not a live cell.
    pub fn geometry(&self, id: CellId) -> &CellGeometry {
        let k = self
            .slot(id)
            .unwrap_or_else(|| panic!("SpadeTessellation::geometry: unknown cell {id}"));
        &self.cells[k].geom
    }

    /// Delaunay neighbours of `id` (counter-clockwise around it), written into
    /// `out` after clearing it. Empty for an unknown id. For cocircular
    /// generators this may include neighbours sharing only a Voronoi vertex.
    pub fn neighbors(&self, id: CellId, out: &mut Vec<CellId>) {
        out.clear();
        if let Some(k) = self.slot(id) {
            let v = self.dt.vertex(self.cells[k].handle);
            out.extend(v.out_edges().map(|e| e.to().data().id));
        }
    }

    /// Live cells whose geometry was recomputed by the changes since the last
    /// [`commit`](Self::commit) / [`revert`](Self::revert): ascending, without
    /// duplicates; removed cells are not listed. Every cell whose geometry
    /// changed is listed.
    pub fn affected(&self) -> &[CellId] {
        &self.affected
    }

    /// Moves generators, in order (µm). Affected cells are the moved cells
    /// and their Delaunay neighbours before and after each move. Geometry is
    /// recomputed once at the end. On error nothing changed (moves already
    /// applied by this call are rolled back). Moves are applied in sequence,
    /// so a target equal to the current position of a cell moved later in the
    /// same call is [`MoveError::Coincident`].
    pub fn move_cells(&mut self, moves: &[(CellId, Vec2)]) -> Result<(), MoveError> {
        for &(id, p) in moves {
            if self.slot(id).is_none() {
                return Err(MoveError::UnknownCell { id });
            }
            if !p.is_finite() {
                return Err(MoveError::NonFinite { id });
            }
            if !self.domain.contains(p) {
                return Err(MoveError::OutsideDomain { id, x: p.x, y: p.y });
            }
        }
        let mark = self.journal.len();
        let mut in_place = false;
        for &(id, p) in moves {
            let old = self.cells[self.index_of[id as usize] as usize].pos;
            match self.raw_move(id, p, true) {
                Ok(same) => {
                    in_place = same;
                    if same {
                        self.move_counts.in_place += 1;
                    } else {
                        self.move_counts.retriangulated += 1;
                    }
                }
                Err(e) => {
                    while self.journal.len() > mark {
                        if let Some(u) = self.journal.pop() {
                            self.raw_undo(u);
                        }
                    }
                    self.pending.clear();
                    return Err(e);
                }
            }
            self.journal.push(Undo::Moved { id, old });
        }
        if moves.len() == 1 && in_place && self.recompute_in_place(moves[0].0) {
            return Ok(());
        }
        self.recompute_pending();
        Ok(())
    }

    /// How the moves made so far went (see [`MoveCounts`]).
    pub fn move_counts(&self) -> MoveCounts {
        self.move_counts
    }

    /// Adds a cell with generator at `pos` (µm). Affected: the new cell and its
    /// Delaunay neighbours.
    pub fn insert_cell(&mut self, id: CellId, pos: Vec2) -> Result<(), MoveError> {
        if self.slot(id).is_some() {
            return Err(MoveError::DuplicateId { id });
        }
        if !pos.is_finite() {
            return Err(MoveError::NonFinite { id });
        }
        if !self.domain.contains(pos) {
            return Err(MoveError::OutsideDomain {
                id,
                x: pos.x,
                y: pos.y,
            });
        }
        self.raw_insert(id, pos, true)?;
        self.journal.push(Undo::Inserted { id });
        self.recompute_pending();
        Ok(())
    }

    /// Removes a cell. Affected: its former Delaunay neighbours.
    pub fn remove_cell(&mut self, id: CellId) -> Result<(), MoveError> {
        let Some(k) = self.slot(id) else {
            return Err(MoveError::UnknownCell { id });
        };
        let pos = self.cells[k].pos;
        self.raw_remove(id, true);
        self.journal.push(Undo::Removed { id, pos });
        self.recompute_pending();
        Ok(())
    }

    /// Accepts all changes since the last commit/revert; clears
    /// [`affected`](Self::affected).
    pub fn commit(&mut self) {
        self.journal.clear();
        self.maybe_relayout();
        for (id, g) in self.saved.drain(..) {
            if let Some(k) = slot_of(&self.index_of, id) {
                self.cells[k].saved = false;
            }
            self.pool.push(g);
        }
        self.affected.clear();
    }

    /// Undoes every change since the last commit. Afterwards positions, ids
    /// and every cached [`CellGeometry`] are bit-identical to the state at the
    /// last commit (saved copies are restored, nothing is recomputed). The
    /// Delaunay triangulation may differ in the choice of diagonals of
    /// cocircular generators.
    pub fn revert(&mut self) {
        while let Some(u) = self.journal.pop() {
            self.raw_undo(u);
        }
        self.pending.clear();
        while let Some((id, mut g)) = self.saved.pop() {
            if let Some(k) = slot_of(&self.index_of, id) {
                std::mem::swap(&mut self.cells[k].geom, &mut g);
                self.cells[k].saved = false;
            }
            self.pool.push(g);
        }
        self.affected.clear();
    }

    /// Replaces the domain (e.g. a moving wall) and recomputes every cell
    /// (all become affected). Part of the current transaction: `revert`
    /// restores the old domain. Errs, with nothing changed, if a generator
    /// would lie outside the new domain (the lowest such id is reported).
    pub fn set_domain(&mut self, domain: Polygon) -> Result<(), MoveError> {
        for &id in &self.ids {
            let p = self.cells[self.index_of[id as usize] as usize].pos;
            if !domain.contains(p) {
                return Err(MoveError::OutsideDomain { id, x: p.x, y: p.y });
            }
        }
        let old = std::mem::replace(&mut self.domain, domain);
        self.journal.push(Undo::Domain(old));
        self.pending.extend_from_slice(&self.ids);
        self.recompute_pending();
        Ok(())
    }

    /// Re-triangulates from scratch and recomputes every cell (all become
    /// affected; `revert` restores the previous cached geometry).
    pub fn rebuild(&mut self) {
        if self.triangulate().is_err() {
            // Unreachable: every stored position was accepted by spade before.
            tracing::error!("SpadeTessellation::rebuild: re-triangulation failed");
            return;
        }
        self.pending.extend_from_slice(&self.ids);
        self.recompute_pending();
    }

    // ----- internals -------------------------------------------------------

    /// spade stores vertices, edges and faces in arrays that removal fills by
    /// swapping in the last element and insertion appends to, so after many
    /// re-insertions neighbouring generators lie far apart in memory and
    /// every proposal misses the cache. For tessellations too large for the
    /// caches anyway, once the churn exceeds twice the number of cells,
    /// re-triangulate in id order (ids are assigned
    /// along a space-filling curve by [`crate::placement::uniform_random`]).
    /// Between transactions only, so nothing needs undoing; cached geometry is
    /// kept (it depends on the positions only). The schedule depends only on
    /// the sequence of operations, so runs stay reproducible.
    fn maybe_relayout(&mut self) {
        if self.cells.len() < RELAYOUT_MIN_CELLS || self.churn <= 2 * self.cells.len() {
            return;
        }
        self.churn = 0;
        if self.triangulate().is_err() {
            // Unreachable: every stored position was accepted by spade before.
            tracing::error!("SpadeTessellation: re-triangulation failed");
        }
    }

    /// Pushes the Delaunay neighbours of the vertex `h` onto `pending`.
    fn push_neighbors(&mut self, h: FixedVertexHandle) {
        let v = self.dt.vertex(h);
        self.pending.extend(v.out_edges().map(|e| e.to().data().id));
    }

    /// Removes the spade vertex of slot `k`, fixing the handle of the vertex
    /// spade swaps into the freed slot.
    fn dt_remove(&mut self, k: usize) {
        self.churn += 1;
        let h = self.cells[k].handle;
        self.dt.remove(h);
        if h.index() < self.dt.num_vertices() {
            let moved = self.dt.vertex(h).data().id;
            let km = self.index_of[moved as usize] as usize;
            self.cells[km].handle = h;
        }
    }

    /// Inserts a site; `hint` must be a valid handle or `None`.
    fn dt_insert(&mut self, site: Site, hint: Option<FixedVertexHandle>) -> FixedVertexHandle {
        self.churn += 1;
        let r = match hint {
            Some(h) => self.dt.insert_with_hint(site, h),
            None => self.dt.insert(site),
        };
        // Positions were validated (and found free) before.
        r.unwrap_or_else(|e| panic!("SpadeTessellation: spade insertion failed: {e:?}"))
    }

    /// A vertex near a located position, other than `avoid`, as an id.
    fn near_id(&self, loc: PositionInTriangulation, avoid: Option<FixedVertexHandle>) -> Option<CellId> {
        let pick = |hs: &[FixedVertexHandle]| hs.iter().copied().find(|&h| Some(h) != avoid);
        let h = match loc {
            PositionInTriangulation::OnFace(f) => {
                let vs = self.dt.face(f).vertices().map(|v| v.fix());
                pick(&vs)
            }
            PositionInTriangulation::OnEdge(e) | PositionInTriangulation::OutsideOfConvexHull(e) => {
                let vs = self.dt.directed_edge(e).vertices().map(|v| v.fix());
                pick(&vs)
            }
            PositionInTriangulation::OnVertex(v) => pick(&[v]),
            PositionInTriangulation::NoTriangulation => None,
        };
        h.map(|h| self.dt.vertex(h).data().id)
    }

    /// Moves the generator of `id` (live, target validated) in the
    /// triangulation. With `track`, affected ids are pushed onto `pending`.
    /// Returns whether the vertex was moved in place (connectivity unchanged;
    /// `pending` then holds `id` followed by its neighbours, counter-clockwise).
    fn raw_move(&mut self, id: CellId, to: Vec2, track: bool) -> Result<bool, MoveError> {
        let k = self.index_of[id as usize] as usize;
        let h = self.cells[k].handle;
        let p = spade_point(to);
        let mark = self.pending.len();
        if track {
            self.pending.push(id);
            self.push_neighbors(h);
        }
        if p == self.dt.vertex(h).data().spade || self.star_stays_delaunay(h, p) {
            // Connectivity unchanged: just move the vertex.
            self.cells[k].pos = to;
            *self.dt.vertex_data_mut(h) = Site::new(id, to);
            return Ok(true);
        }
        // Undo (`!track`) returns to a position known to be free: no check.
        let loc = if track {
            let loc = self.dt.locate_with_hint(p, h);
            if let PositionInTriangulation::OnVertex(v) = loc {
                let other = self.dt.vertex(v).data().id;
                self.pending.truncate(mark);
                return Err(MoveError::Coincident { id, other });
            }
            loc
        } else {
            PositionInTriangulation::NoTriangulation
        };
        let hint_id = self
            .near_id(loc, Some(h))
            .or_else(|| self.dt.vertex(h).out_edges().next().map(|e| e.to().data().id));
        self.dt_remove(k);
        let hint = hint_id.map(|hid| self.cells[self.index_of[hid as usize] as usize].handle);
        let nh = self.dt_insert(Site::new(id, to), hint);
        self.cells[k].handle = nh;
        self.cells[k].pos = to;
        if track {
            self.push_neighbors(nh);
        }
        Ok(false)
    }

    /// Whether moving the interior vertex `h` to `q` keeps the triangulation
    /// valid and Delaunay without any flip: every triangle of its star stays
    /// counter-clockwise and every star/link edge stays locally Delaunay.
    /// Uses floating-point predicates with Shewchuk's static error bounds, so
    /// `true` is certain; uncertain (e.g. cocircular) cases return `false` and
    /// the caller re-triangulates.
    fn star_stays_delaunay(&mut self, h: FixedVertexHandle, q: Point2<f64>) -> bool {
        // First gather the link (a_k, b_k) of each star triangle and the apex
        // across its link edge, then test: the gathering loop has no branch
        // on the positions, so at large N its cache misses (the apexes are
        // second-ring vertices) overlap. The result is the conjunction of
        // the same predicates either way.
        let mut links = std::mem::take(&mut self.links);
        links.clear();
        let v = self.dt.vertex(h);
        for e in v.out_edges() {
            if e.face().is_outer() {
                self.links = links;
                return false; // hull vertex
            }
            let link = e.next();
            let twin = link.rev();
            let apex = twin.face().as_inner().map(|_| twin.next().to().position());
            links.push((link.from().position(), link.to().position(), apex));
        }
        let ok = links_stay_delaunay(q, &links);
        self.links = links;
        ok
    }

    /// Inserts a new cell (id free, position validated); errs only on
    /// coincidence, with nothing changed.
    fn raw_insert(&mut self, id: CellId, pos: Vec2, track: bool) -> Result<(), MoveError> {
        let p = spade_point(pos);
        if spade::validate_vertex(&p).is_err() {
            return Err(MoveError::NonFinite { id });
        }
        let loc = self.dt.locate(p);
        if let PositionInTriangulation::OnVertex(v) = loc {
            let other = self.dt.vertex(v).data().id;
            return Err(MoveError::Coincident { id, other });
        }
        let hint_id = self.near_id(loc, None);
        let hint = hint_id.map(|hid| self.cells[self.index_of[hid as usize] as usize].handle);
        let nh = self.dt_insert(Site::new(id, pos), hint);
        if id as usize >= self.index_of.len() {
            self.index_of.resize(id as usize + 1, NONE);
        }
        self.index_of[id as usize] = self.cells.len() as u32;
        let geom = self.pool.pop().unwrap_or_default();
        self.cells.push(CellData {
            id,
            pos,
            handle: nh,
            geom,
            saved: false,
        });
        let at = self.ids.partition_point(|&x| x < id);
        self.ids.insert(at, id);
        if track {
            self.pending.push(id);
            self.push_neighbors(nh);
        }
        Ok(())
    }

    /// Removes a live cell; its geometry goes to `saved` (first time in this
    /// transaction) or back to the pool.
    fn raw_remove(&mut self, id: CellId, track: bool) {
        let k = self.index_of[id as usize] as usize;
        if track {
            self.push_neighbors(self.cells[k].handle);
        }
        self.dt_remove(k);
        let cd = self.cells.swap_remove(k);
        if k < self.cells.len() {
            let moved = self.cells[k].id;
            self.index_of[moved as usize] = k as u32;
        }
        self.index_of[id as usize] = NONE;
        if let Ok(at) = self.ids.binary_search(&id) {
            self.ids.remove(at);
        }
        if cd.saved {
            self.pool.push(cd.geom);
        } else {
            self.saved.push((id, cd.geom));
        }
    }

    /// Undoes one journal entry in the triangulation (geometry untouched).
    fn raw_undo(&mut self, u: Undo) {
        match u {
            Undo::Moved { id, old } => {
                if let Err(e) = self.raw_move(id, old, false) {
                    panic!("SpadeTessellation: undo of a move failed: {e}");
                }
            }
            Undo::Inserted { id } => self.raw_remove(id, false),
            Undo::Removed { id, pos } => {
                if let Err(e) = self.raw_insert(id, pos, false) {
                    panic!("SpadeTessellation: undo of a removal failed: {e}");
                }
            }
            Undo::Domain(d) => self.domain = d,
        }
    }

    /// Recomputes the geometry of slot `k` from its Delaunay neighbours:
    /// directly from circumcentres when the cell is surrounded and inside the
    /// domain, by clipping otherwise.
    fn compute(&mut self, k: usize) {
        let SpadeTessellation {
            domain,
            dt,
            cells,
            scratch,
            nbuf,
            ..
        } = self;
        let c = &mut cells[k];
        let v = dt.vertex(c.handle);
        nbuf.clear();
        let mut surrounded = true;
        for e in v.out_edges() {
            let s = *e.to().data();
            nbuf.push((s.id, s.pos));
            surrounded &= !e.is_outer_edge();
        }
        if surrounded && voronoi_direct(scratch, domain, c.pos, nbuf, &mut c.geom) {
            return;
        }
        clip_cell_with(scratch, domain, c.pos, nbuf.iter().copied(), &mut c.geom);
    }

    /// Keeps the geometry of slot `k` as of the last commit (once per
    /// transaction) by swapping a pooled buffer in (no copy); the slot's
    /// geometry is then unspecified and must be overwritten.
    #[inline]
    fn save_for_overwrite(&mut self, k: usize) {
        if !self.cells[k].saved {
            let mut g = self.pool.pop().unwrap_or_default();
            std::mem::swap(&mut g, &mut self.cells[k].geom);
            self.saved.push((self.cells[k].id, g));
            self.cells[k].saved = true;
        }
    }

    /// Keeps a copy of the geometry of slot `k` as of the last commit (once
    /// per transaction); the slot keeps its geometry, to be patched.
    #[inline]
    fn save_for_patch(&mut self, k: usize) {
        if !self.cells[k].saved {
            let mut g = self.pool.pop().unwrap_or_default();
            // Field by field: the derived `clone_from` would reallocate.
            g.copy_from(&self.cells[k].geom);
            self.saved.push((self.cells[k].id, g));
            self.cells[k].saved = true;
        }
    }

    /// Geometry update after the single in-place move of `id` (connectivity
    /// unchanged; `pending` holds `id` and its neighbours). Only the
    /// circumcentres of the triangles around `id` change: they are computed
    /// once (canonically, so bit-identical to a full recomputation), the
    /// cell of `id` is built from them, and each neighbour's polygon is
    /// patched in its three edges touching them (the other vertices and
    /// edge lengths stay bit-identical), with area and perimeter re-summed
    /// over all edges exactly as [`compute`](Self::compute) does. Cells for
    /// which the patch is not certain (walls, dropped short edges) are
    /// recomputed in full. Returns `false`, having changed nothing, when the
    /// shortcut does not apply (non-convex domain, hull vertex, a vertex
    /// outside the domain); the caller then uses `recompute_pending`.
    fn recompute_in_place(&mut self, id: CellId) -> bool {
        if !self.domain.is_convex() {
            return false;
        }
        let k = self.index_of[id as usize] as usize;
        let rect = self.domain.is_rectangle();
        let (lo, hi) = self.domain.bounding_box();
        let site = self.cells[k].pos;
        // Bit m: circumcentre m lies outside the domain.
        let mut outside: u64 = 0;
        {
            let SpadeTessellation {
                domain,
                dt,
                star,
                cbuf,
                ..
            } = self;
            star.clear();
            for e in dt.vertex(self.cells[k].handle).out_edges() {
                if e.is_outer_edge() {
                    return false;
                }
                let s = *e.to().data();
                star.push((s.id, s.pos));
            }
            let d = star.len();
            if !(3..=64).contains(&d) {
                return false;
            }
            touch_geometry(&self.index_of, &self.cells, star);
            cbuf.clear();
            for m in 0..d {
                let Some(c) = circumcentre(site, star[m].1, star[if m + 1 == d { 0 } else { m + 1 }].1)
                else {
                    return false;
                };
                if !vertex_inside(domain, rect, true, lo, hi, c) {
                    outside |= 1 << m;
                }
                cbuf.push(c);
            }
        }
        // The moved cell (clipped in full when the domain boundary cuts it).
        self.save_for_overwrite(k);
        let SpadeTessellation {
            domain,
            cells,
            scratch,
            star,
            cbuf,
            ..
        } = self;
        if outside != 0 || !direct_from_vertices(scratch, domain, cbuf, star, &mut cells[k].geom) {
            self.compute(k);
        }
        // Its neighbours.
        let tol = EDGE_TOL * self.domain.scale();
        let d = self.star.len();
        for m in 0..d {
            let j = self.star[m].0;
            let kj = self.index_of[j as usize] as usize;
            let mb = if m == 0 { d - 1 } else { m - 1 };
            let new_a = self.cbuf[m];
            let new_b = self.cbuf[mb];
            let patch = if outside & (1 << m | 1 << mb) == 0 {
                patch_slot(&self.cells[kj].geom, id, new_a, new_b, tol)
            } else {
                None
            };
            match patch {
                Some(p) => {
                    self.save_for_patch(kj);
                    let g = &mut self.cells[kj].geom;
                    p.apply(g, new_a, new_b);
                    if g.area <= 0.0 {
                        self.compute(kj);
                    }
                }
                None => {
                    self.save_for_overwrite(kj);
                    self.compute(kj);
                }
            }
        }
        self.pending.sort_unstable();
        self.merge_pending();
        true
    }

    /// Recomputes every live cell in `pending` once (saving the committed
    /// geometry first) and merges them into `affected`.
    fn recompute_pending(&mut self) {
        let mut pending = std::mem::take(&mut self.pending);
        pending.sort_unstable();
        pending.dedup();
        for &id in &pending {
            let Some(k) = slot_of(&self.index_of, id) else {
                continue;
            };
            self.save_for_overwrite(k);
            self.compute(k);
        }
        self.pending = pending;
        self.merge_pending();
    }

    /// Merges the live ids of `pending` (ascending, without duplicates) into
    /// `affected` and clears `pending`.
    fn merge_pending(&mut self) {
        let mut pending = std::mem::take(&mut self.pending);
        let index_of = &self.index_of;
        let live = |id: &CellId| slot_of(index_of, *id).is_some();
        if self.affected.is_empty() {
            self.affected.extend(pending.iter().copied().filter(live));
        } else {
            self.affected.retain(live);
            self.affected.extend(pending.iter().copied().filter(live));
            self.affected.sort_unstable();
            self.affected.dedup();
        }
        pending.clear();
        self.pending = pending;
    }
}
