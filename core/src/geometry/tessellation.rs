//! The incrementally updated, domain-clipped Voronoi tessellation.

use super::clip::{
    circumcentre, clip_cell_with, direct_from_vertices, vertex_inside, voronoi_direct, ClipScratch, EDGE_TOL,
};
use super::polygon::Polygon;
use super::vec2::Vec2;
use super::{CellGeometry, CellId, Neighbor};
use serde::{Deserialize, Serialize};
use spade::handles::FixedVertexHandle;
use spade::{DelaunayTriangulation, HasPosition, Point2, PositionInTriangulation, Triangulation};

/// Why a change to the tessellation was refused. On error nothing changed.
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum MoveError {
    /// The generator would lie outside the (closed) domain.
    #[error("cell {id}: position ({x}, {y}) µm is outside the domain")]
    OutsideDomain {
        /// The cell.
        id: CellId,
        /// Requested x (µm).
        x: f64,
        /// Requested y (µm).
        y: f64,
    },
    /// The generator would coincide exactly with another generator.
    #[error("cell {id}: position coincides with the generator of cell {other}")]
    Coincident {
        /// The cell.
        id: CellId,
        /// The cell already at that position.
        other: CellId,
    },
    /// A coordinate is NaN or infinite (or beyond spade's range, |x| > 3e60 µm).
    #[error("cell {id}: non-finite position")]
    NonFinite {
        /// The cell.
        id: CellId,
    },
    /// No live cell has this id.
    #[error("unknown cell {id}")]
    UnknownCell {
        /// The id.
        id: CellId,
    },
    /// A live cell already has this id.
    #[error("cell id {id} is already in use")]
    DuplicateId {
        /// The id.
        id: CellId,
    },
}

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
/// the triangulation ([`Tessellation::commit`]) costs more than it saves
/// (measured: neutral to −4 % at 10⁴ cells, +10 % at 10⁵).
const RELAYOUT_MIN_CELLS: usize = 32_768;

/// Domain-clipped Voronoi tessellation of a set of generators (µm), kept up
/// to date under moves, insertions and removals, with transactional
/// [`commit`](Tessellation::commit) / [`revert`](Tessellation::revert).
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
pub struct Tessellation {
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
    /// in id order (see [`Tessellation::commit`]).
    churn: usize,
    /// How the moves of [`Tessellation::move_cells`] went (diagnostics; not
    /// part of the state, so not saved).
    #[serde(skip)]
    move_counts: MoveCounts,
}

/// How the generator moves made through [`Tessellation::move_cells`] went,
/// counted since the tessellation was built: rejected proposals count too
/// (their cost was paid), undo moves do not.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MoveCounts {
    /// Moves that kept the Delaunay connectivity: the vertex moved in place.
    pub in_place: u64,
    /// Moves that changed it: the vertex was removed and re-inserted.
    pub retriangulated: u64,
}

impl MoveCounts {
    /// The share of moves made in place, in [0, 1]; `None` before any move.
    pub fn in_place_share(&self) -> Option<f64> {
        let all = self.in_place + self.retriangulated;
        (all > 0).then(|| self.in_place as f64 / all as f64)
    }
}

impl Tessellation {
    /// Builds the tessellation of `generators` (id, position in µm) in
    /// `domain`. All positions must be finite, inside the closed domain and
    /// pairwise distinct; ids must be distinct (they may be sparse).
    pub fn new(domain: Polygon, generators: &[(CellId, Vec2)]) -> Result<Tessellation, MoveError> {
        for &(id, p) in generators {
            if !p.is_finite() {
                return Err(MoveError::NonFinite { id });
            }
            if !domain.contains(p) {
                return Err(MoveError::OutsideDomain { id, x: p.x, y: p.y });
            }
        }
        let mut by_id: Vec<CellId> = generators.iter().map(|g| g.0).collect();
        by_id.sort_unstable();
        if let Some(w) = by_id.windows(2).find(|w| w[0] == w[1]) {
            return Err(MoveError::DuplicateId { id: w[0] });
        }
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
        let mut t = Tessellation {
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
            .unwrap_or_else(|| panic!("Tessellation::geometry: unknown cell {id}"));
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
            tracing::error!("Tessellation::rebuild: re-triangulation failed");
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
            tracing::error!("Tessellation: re-triangulation failed");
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
        r.unwrap_or_else(|e| panic!("Tessellation: spade insertion failed: {e:?}"))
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
                    panic!("Tessellation: undo of a move failed: {e}");
                }
            }
            Undo::Inserted { id } => self.raw_remove(id, false),
            Undo::Removed { id, pos } => {
                if let Err(e) = self.raw_insert(id, pos, false) {
                    panic!("Tessellation: undo of a removal failed: {e}");
                }
            }
            Undo::Domain(d) => self.domain = d,
        }
    }

    /// Recomputes the geometry of slot `k` from its Delaunay neighbours:
    /// directly from circumcentres when the cell is surrounded and inside the
    /// domain, by clipping otherwise.
    fn compute(&mut self, k: usize) {
        let Tessellation {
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
            let cur = &self.cells[k].geom;
            g.area = cur.area;
            g.perimeter = cur.perimeter;
            g.edges.clear();
            g.edges.extend_from_slice(&cur.edges);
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
            let Tessellation {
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
        let Tessellation {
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

/// One star triangle's link edge `(a, b)` and the vertex across it, if any.
type Link = (Point2<f64>, Point2<f64>, Option<Point2<f64>>);

/// The test of [`Tessellation::star_stays_delaunay`] on the gathered star:
/// `links[k] = (a_k, b_k, apex_k)`, the link edge of the k-th triangle
/// `(q, a_k, b_k)` (counter-clockwise, `a_{k+1} = b_k`) and the vertex across
/// it. Every triangle stays counter-clockwise, every link edge keeps its
/// apex outside, and every spoke `(q, a_k)` keeps the previous triangle's far
/// vertex `a_{k-1}` outside.
fn links_stay_delaunay(q: Point2<f64>, links: &[Link]) -> bool {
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
    let (adx, ady) = (a.x - d.x, a.y - d.y);
    let (bdx, bdy) = (b.x - d.x, b.y - d.y);
    let (cdx, cdy) = (c.x - d.x, c.y - d.y);
    let (bdxcdy, cdxbdy) = (bdx * cdy, cdx * bdy);
    let (cdxady, adxcdy) = (cdx * ady, adx * cdy);
    let (adxbdy, bdxady) = (adx * bdy, bdx * ady);
    let alift = adx * adx + ady * ady;
    let blift = bdx * bdx + bdy * bdy;
    let clift = cdx * cdx + cdy * cdy;
    let det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * alift
        + (cdxady.abs() + adxcdy.abs()) * blift
        + (adxbdy.abs() + bdxady.abs()) * clift;
    det < -1.110_223_024_625_156_6e-15 * permanent
}

/// Where and how to patch a neighbour's polygon after an in-place move
/// (see [`Tessellation::recompute_in_place`]).
struct Patch {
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
fn patch_slot(g: &CellGeometry, moved: CellId, new_a: Vec2, new_b: Vec2, tol: f64) -> Option<Patch> {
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
    fn apply(&self, g: &mut CellGeometry, new_a: Vec2, new_b: Vec2) {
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
fn touch_geometry(index_of: &[u32], cells: &[CellData], star: &[(CellId, Vec2)]) {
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
fn slot_of(index_of: &[u32], id: CellId) -> Option<usize> {
    match index_of.get(id as usize) {
        Some(&k) if k != NONE => Some(k as usize),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The in-place test on a hand-made star: a regular hexagon link around
    /// the origin, each link edge with an apex far outside. The centre and
    /// small moves keep every triangle and circle valid; a move past a link
    /// edge, or one that puts an apex on a circle (cocircular, uncertain),
    /// must re-triangulate.
    #[test]
    fn links_stay_delaunay_on_a_hexagon_star() {
        let p = |x: f64, y: f64| Point2::new(x, y);
        let ring: Vec<Point2<f64>> = (0..6)
            .map(|k| {
                let t = k as f64 * std::f64::consts::FRAC_PI_3;
                p(t.cos(), t.sin())
            })
            .collect();
        let star = |apex_r: f64| -> Vec<Link> {
            (0..6)
                .map(|k| {
                    let t = (k as f64 + 0.5) * std::f64::consts::FRAC_PI_3;
                    (
                        ring[k],
                        ring[(k + 1) % 6],
                        Some(p(apex_r * t.cos(), apex_r * t.sin())),
                    )
                })
                .collect()
        };
        let far = star(3.0);
        assert!(links_stay_delaunay(p(0.0, 0.0), &far));
        assert!(links_stay_delaunay(p(0.05, -0.03), &far));
        // Across the link edge between ring[0] and ring[1]: a triangle flips.
        assert!(!links_stay_delaunay(p(0.95, 0.6), &far));
        // Apexes just outside the centre's circles (far point at 2/√3 ≈ 1.155):
        // valid at the centre; 0.3 toward a link edge, that edge's circle
        // reaches out to 1.308 and swallows its apex at 1.2.
        let near = star(1.2);
        assert!(links_stay_delaunay(p(0.0, 0.0), &near));
        let u = std::f64::consts::FRAC_PI_6;
        assert!(!links_stay_delaunay(p(0.3 * u.cos(), 0.3 * u.sin()), &near));
        // Apexes on the circles (up to rounding): uncertain, so re-triangulate.
        let on_circle = star(2.0 / 3f64.sqrt());
        assert!(!links_stay_delaunay(p(0.0, 0.0), &on_circle));
        // Fewer than three triangles is never an interior star.
        assert!(!links_stay_delaunay(p(0.0, 0.0), &far[..2]));
    }

    /// A large tessellation re-lays out its triangulation on commit after
    /// enough churn; geometry is untouched and later moves stay correct.
    #[test]
    fn relayout_keeps_geometry_and_later_moves_exact() {
        let n = RELAYOUT_MIN_CELLS + 100;
        let l = (n as f64 * 100.0).sqrt();
        let domain = Polygon::rectangle(0.0, 0.0, l, l).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut pts = Vec::with_capacity(n);
        while pts.len() < n {
            pts.push(Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l)));
        }
        crate::placement::sort_hilbert(&mut pts, Vec2::ZERO, Vec2::new(l, l));
        let gens: Vec<(CellId, Vec2)> = pts.iter().enumerate().map(|(i, &p)| (i as CellId, p)).collect();
        let mut t = Tessellation::new(domain.clone(), &gens).unwrap();
        let mut relayouts = 0;
        // Each far move is one removal and one insertion.
        for _ in 0..(n + 200) {
            let id = rng.random_range(0..n) as CellId;
            let to = Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l));
            if t.move_cells(&[(id, to)]).is_ok() {
                let churn = t.churn;
                t.commit();
                if t.churn < churn {
                    relayouts += 1;
                }
            }
        }
        assert!(relayouts >= 1);
        let geoms: Vec<CellGeometry> = t.ids().iter().map(|&id| t.geometry(id).clone()).collect();
        let now: Vec<(CellId, Vec2)> = t.ids().iter().map(|&id| (id, t.position(id).unwrap())).collect();
        let fresh = Tessellation::new(domain, &now).unwrap();
        for (k, &id) in t.ids().iter().enumerate() {
            let (g, f) = (&geoms[k], fresh.geometry(id));
            assert!((g.area - f.area).abs() <= 1e-9 * f.area.max(1.0), "cell {id}");
            assert!(
                (g.perimeter - f.perimeter).abs() <= 1e-9 * f.perimeter.max(1.0),
                "cell {id}"
            );
        }
        // Moves after the re-layout: revert is bit-identical.
        let id = 17;
        let p = t.position(id).unwrap();
        t.move_cells(&[(id, p + Vec2::new(0.3, -0.2))]).unwrap();
        t.revert();
        for (k, &id) in t.ids().iter().enumerate() {
            assert_eq!(t.geometry(id), &geoms[k]);
        }
    }
}
