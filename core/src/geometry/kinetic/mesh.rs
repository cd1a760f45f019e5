//! The triangle mesh of the kinetic backend: a compact triangle array (three
//! vertices and three neighbours each, counter-clockwise), one incident
//! corner per vertex, and the circumcentre of every triangle (the Voronoi
//! vertices). Every change is journaled so a transaction can be undone
//! exactly.
//!
//! Four *sentinel* vertices (slots 0–3) at the corners of a square far
//! outside the domain close every generator's star: the mesh is the
//! Delaunay triangulation of the generators and the sentinels, its convex
//! hull is the sentinel square, and the generators never lie on it. The
//! sentinels are so far away (more than the domain's diameter from any
//! point of it, see [`sentinels`]) that their bisectors with any generator
//! miss the domain, so the Voronoi cells clipped to the domain are those of
//! the generators alone.
//!
//! Predicates are exact (`robust`'s adaptive orientation and in-circle
//! tests); an edge is flipped only when the in-circle test is strictly
//! positive, so cocircular generators (lattices) keep their diagonals.
//!
//! A neighbour reference packs a triangle and one of its corners as
//! `t << 2 | corner`; for a triangle's edge `i` (the edge opposite its
//! corner `i`) it names the triangle across and that triangle's corner
//! opposite the shared edge. [`NIL`] marks the sentinel square's edges.

use crate::geometry::predicates::{incircle, orient};
use crate::geometry::Vec2;
use serde::{Deserialize, Serialize};

/// No triangle, vertex or reference.
pub(crate) const NIL: u32 = u32::MAX;

/// Number of sentinel vertices (slots `0..SENTINELS`).
pub(crate) const SENTINELS: u32 = 4;

/// The most triangles the reference packing can address.
const MAX_TRIANGLES: usize = 1 << 30;

/// A triangle: vertices counter-clockwise and, for each corner, the
/// reference across the opposite edge. A free slot has `v == [NIL; 3]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct Tri {
    pub(crate) v: [u32; 3],
    pub(crate) n: [u32; 3],
}

impl Tri {
    const FREE: Tri = Tri {
        v: [NIL; 3],
        n: [NIL; 3],
    };

    pub(crate) fn is_free(&self) -> bool {
        self.v[0] == NIL
    }
}

/// Triangle of a reference.
#[inline]
pub(crate) fn rt(r: u32) -> usize {
    (r >> 2) as usize
}

/// Corner of a reference.
#[inline]
pub(crate) fn rc(r: u32) -> usize {
    (r & 3) as usize
}

/// The reference to corner `c` of triangle `t`.
#[inline]
pub(crate) fn mk(t: usize, c: usize) -> u32 {
    ((t as u32) << 2) | c as u32
}

#[inline]
fn next(c: usize) -> usize {
    if c == 2 {
        0
    } else {
        c + 1
    }
}

#[inline]
fn prev(c: usize) -> usize {
    if c == 0 {
        2
    } else {
        c - 1
    }
}

/// The sentinel positions for a domain with bounding box `(lo, hi)`: the
/// corners of the square of half-side `4 L` around the box centre, with `L`
/// the box diagonal. Every point of the domain is within `L` of every
/// other and more than `4√2 L − L/2 > 5 L` from every sentinel, so a
/// sentinel's bisector with a generator in the domain misses the domain.
pub(crate) fn sentinels(lo: Vec2, hi: Vec2) -> [Vec2; 4] {
    let c = (lo + hi) * 0.5;
    let r = 4.0 * (hi - lo).norm().max(1.0);
    [
        Vec2::new(c.x - r, c.y - r),
        Vec2::new(c.x + r, c.y - r),
        Vec2::new(c.x + r, c.y + r),
        Vec2::new(c.x - r, c.y + r),
    ]
}

/// Whether the sentinels `s` keep their bisectors with generators in the
/// box `(lo, hi)` off the box (see [`sentinels`]): each is farther from the
/// box than its diagonal.
pub(crate) fn sentinels_clear(s: &[Vec2], lo: Vec2, hi: Vec2) -> bool {
    let diag = (hi - lo).norm();
    s.iter().all(|p| {
        let dx = (lo.x - p.x).max(p.x - hi.x).max(0.0);
        let dy = (lo.y - p.y).max(p.y - hi.y).max(0.0);
        (dx * dx + dy * dy).sqrt() > 2.0 * diag
    })
}

/// Coordinates smaller than this in magnitude (but not zero) are set to
/// zero, so that the exact predicates never underflow (spade's
/// `MIN_ALLOWED_VALUE`, 2⁻¹⁴² µm).
const MIN_COORDINATE: f64 = 1.793_662_034_335_766e-43;

/// `p` with coordinates below [`MIN_COORDINATE`] in magnitude set to zero.
#[inline]
pub(crate) fn mitigate(p: Vec2) -> Vec2 {
    let f = |x: f64| {
        if x != 0.0 && x.abs() < MIN_COORDINATE {
            0.0
        } else {
            x
        }
    };
    Vec2::new(f(p.x), f(p.y))
}

/// Where a point lies in the mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Loc {
    /// Strictly inside triangle `t`.
    Inside(usize),
    /// On the edge named by the reference (strictly between its ends).
    OnEdge(u32),
    /// On a vertex.
    OnVertex(u32),
}

/// How a vertex move went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Moved {
    /// The star stayed valid and Delaunay: nothing but the vertex moved.
    InPlace,
    /// The star stayed valid; Lawson flips restored the Delaunay property.
    Flipped,
    /// The vertex left its star's kernel: removed and inserted again.
    Reinserted,
}

/// Why a mesh operation did not complete (everything it did is still in
/// the journal; the caller rolls back).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum MeshError {
    /// The target coincides with this vertex.
    Coincident(u32),
    /// The exact predicates could not be relied on (coordinates beyond
    /// their range); the caller rebuilds the mesh from scratch.
    Degenerate,
}

/// A point of a transaction to roll back to.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mark {
    journal: usize,
    dirty: usize,
    reshaped: usize,
    last: usize,
}

impl Mark {
    /// The start of a fresh journal (a mesh replaced in the transaction).
    pub(crate) const START: Mark = Mark {
        journal: 0,
        dirty: 0,
        reshaped: 0,
        last: usize::MAX,
    };
}

/// One journal entry: what to put back.
#[derive(Clone, Debug)]
enum Op {
    Tri { t: u32, tri: Tri, cc: Vec2 },
    Vert { v: u32, pos: Vec2, vtri: u32 },
    Alloc { t: u32, fresh: bool },
    Free { t: u32 },
    PushVertex,
}

/// The mesh. Vertex slots `0..4` are the sentinels; the others belong to
/// generators (or are free, with `vtri == NIL`).
#[derive(Clone, Debug, Default)]
pub(crate) struct Mesh {
    /// Vertex positions (µm).
    pub(crate) pos: Vec<Vec2>,
    /// A reference to one corner holding each vertex (`NIL`: detached).
    pub(crate) vtri: Vec<u32>,
    pub(crate) tri: Vec<Tri>,
    /// Circumcentre of each live triangle (µm; NaN if the floating-point
    /// formula fails for an extremely flat triangle).
    pub(crate) cc: Vec<Vec2>,
    /// Free triangle slots (a stack).
    pub(crate) free: Vec<u32>,
    journal: Vec<Op>,
    recording: bool,
    /// Per triangle: the save generation `gen` in which it was saved. A
    /// generation ends at every mark and transaction boundary, so a
    /// rollback to a mark finds everything changed since in the journal.
    tstamp: Vec<u32>,
    /// Per vertex: the generation in which it was saved.
    vstamp: Vec<u32>,
    gen: u32,
    /// Per triangle: the transaction in which it was put on `dirty`.
    dstamp: Vec<u32>,
    txn: u32,
    /// Triangles whose circumcentre must be recomputed (their vertices
    /// changed or moved) in this transaction.
    dirty: Vec<u32>,
    /// Triangles whose vertex set changed (flips, splits, filled holes) in
    /// this transaction: every vertex of theirs has a new star. (A triangle
    /// whose vertex only moved keeps its vertex set.)
    pub(crate) reshaped: Vec<u32>,
    /// Lawson's stack of edges to test.
    stack: Vec<u32>,
    /// Scratch: the references of a star.
    star: Vec<u32>,
    poly: Vec<u32>,
    own: Vec<u32>,
    slots: Vec<u32>,
    /// Edge flips made (diagnostics).
    pub(crate) flips: u64,
    /// Tests: the next Lawson pass or hole filling reports unreliable
    /// predicates.
    #[cfg(test)]
    pub(crate) fail_next: bool,
    /// The last triangle an insertion or removal touched: where the next
    /// point location starts.
    pub(crate) last: usize,
    /// `last` when the transaction began (a revert puts it back).
    txn_last: usize,
}

/// Lawson flips allowed per operation before the predicates are declared
/// unreliable (a local operation needs a handful).
const FLIP_BUDGET: usize = 100_000;

impl Mesh {
    /// An empty mesh: the two triangles of the sentinel square.
    pub(crate) fn new(s: [Vec2; 4]) -> Mesh {
        let mut m = Mesh {
            pos: s.to_vec(),
            vtri: vec![mk(0, 0), mk(0, 1), mk(0, 2), mk(1, 2)],
            tri: vec![
                Tri {
                    v: [0, 1, 2],
                    n: [NIL, mk(1, 2), NIL],
                },
                Tri {
                    v: [0, 2, 3],
                    n: [NIL, NIL, mk(0, 1)],
                },
            ],
            cc: vec![Vec2::ZERO; 2],
            tstamp: vec![0; 2],
            dstamp: vec![0; 2],
            vstamp: vec![0; 4],
            gen: 1,
            txn: 1,
            ..Mesh::default()
        };
        m.cc[0] = m.circumcentre_of(0);
        m.cc[1] = m.circumcentre_of(1);
        m
    }

    /// The Delaunay triangulation of the vertices `order` (inserted in that
    /// order, each located from the last) among the vertex slots `pos`,
    /// whose first four are the sentinels.
    pub(crate) fn build(pos: Vec<Vec2>, order: Vec<u32>) -> Result<Mesh, MeshError> {
        let mut m = Mesh::new([pos[0], pos[1], pos[2], pos[3]]);
        let n = pos.len();
        m.pos = pos;
        m.vtri.resize(n, NIL);
        m.vstamp.resize(n, 0);
        // Euler: 2V − 6 triangles for V vertices (sentinels included).
        let t = (2 * n).saturating_sub(6).max(2);
        m.tri.reserve_exact(t - m.tri.len());
        m.cc.reserve_exact(t - m.cc.len());
        m.tstamp.reserve_exact(t - m.tstamp.len());
        m.dstamp.reserve_exact(t - m.dstamp.len());
        for v in order {
            let hint = m.last;
            m.insert_vertex(v, hint)?;
        }
        m.refresh_all();
        m.txn_last = m.last;
        Ok(m)
    }

    /// A mesh from its saved arrays (circumcentres not yet computed; check
    /// it with [`Mesh::check`] before use).
    pub(crate) fn from_parts(
        pos: Vec<Vec2>,
        vtri: Vec<u32>,
        tri: Vec<Tri>,
        free: Vec<u32>,
        last: usize,
    ) -> Mesh {
        let (nv, nt) = (pos.len(), tri.len());
        Mesh {
            pos,
            vtri,
            cc: vec![Vec2::ZERO; nt],
            tri,
            free,
            tstamp: vec![0; nt],
            dstamp: vec![0; nt],
            vstamp: vec![0; nv],
            gen: 1,
            txn: 1,
            last,
            txn_last: last,
            ..Mesh::default()
        }
    }

    /// Start journaling changes (transactions); before, changes are final.
    pub(crate) fn start_recording(&mut self) {
        self.recording = true;
    }

    /// Appends a vertex slot (detached).
    pub(crate) fn push_vertex(&mut self, p: Vec2) -> u32 {
        let v = self.pos.len() as u32;
        self.pos.push(p);
        self.vtri.push(NIL);
        self.vstamp.push(0);
        if self.recording {
            self.journal.push(Op::PushVertex);
        }
        v
    }

    // ----- transactions ----------------------------------------------------

    /// A mark to roll back to (see [`Mesh::rollback`]); starts a new save
    /// generation.
    pub(crate) fn mark(&mut self) -> Mark {
        self.next_gen();
        Mark {
            journal: self.journal.len(),
            dirty: self.dirty.len(),
            reshaped: self.reshaped.len(),
            last: self.last,
        }
    }

    /// Undoes everything journaled since `mark`, leaving the stamps as if
    /// it had never happened.
    pub(crate) fn rollback(&mut self, mark: Mark) {
        for &t in &self.dirty[mark.dirty..] {
            self.dstamp[t as usize] = 0;
        }
        self.dirty.truncate(mark.dirty);
        self.reshaped.truncate(mark.reshaped);
        if mark.last != usize::MAX {
            self.last = mark.last;
        }
        while self.journal.len() > mark.journal {
            if let Some(op) = self.journal.pop() {
                self.undo(op, true);
            }
        }
    }

    /// Accepts the transaction.
    pub(crate) fn commit(&mut self) -> bool {
        self.journal.clear();
        self.dirty.clear();
        self.reshaped.clear();
        self.txn_last = self.last;
        self.next_txn()
    }

    /// Undoes the transaction.
    pub(crate) fn revert(&mut self) -> bool {
        while let Some(op) = self.journal.pop() {
            self.undo(op, false);
        }
        self.dirty.clear();
        self.reshaped.clear();
        self.last = self.txn_last;
        self.next_txn()
    }

    /// Whether a transaction has changes.
    pub(crate) fn is_dirty(&self) -> bool {
        !self.journal.is_empty()
    }

    /// Ends a transaction (and a save generation).
    fn next_txn(&mut self) -> bool {
        self.next_gen();
        self.txn += 1;
        if self.txn == u32::MAX {
            self.dstamp.iter_mut().for_each(|s| *s = 0);
            self.txn = 1;
            return true;
        }
        false
    }

    fn next_gen(&mut self) {
        self.gen += 1;
        if self.gen == u32::MAX {
            self.tstamp.iter_mut().for_each(|s| *s = 0);
            self.vstamp.iter_mut().for_each(|s| *s = 0);
            self.gen = 1;
        }
    }

    fn undo(&mut self, op: Op, clear_stamp: bool) {
        match op {
            Op::Tri { t, tri, cc } => {
                self.tri[t as usize] = tri;
                self.cc[t as usize] = cc;
                if clear_stamp {
                    self.tstamp[t as usize] = 0;
                }
            }
            Op::Vert { v, pos, vtri } => {
                self.pos[v as usize] = pos;
                self.vtri[v as usize] = vtri;
                if clear_stamp {
                    self.vstamp[v as usize] = 0;
                }
            }
            Op::Alloc { t, fresh } => {
                if fresh {
                    self.tri.pop();
                    self.cc.pop();
                    self.tstamp.pop();
                    self.dstamp.pop();
                } else {
                    self.free.push(t);
                }
            }
            Op::Free { t } => {
                let back = self.free.pop();
                debug_assert_eq!(back, Some(t));
            }
            Op::PushVertex => {
                self.pos.pop();
                self.vtri.pop();
                self.vstamp.pop();
            }
        }
    }

    #[inline]
    fn save_tri(&mut self, t: usize) {
        if self.recording && self.tstamp[t] != self.gen {
            self.journal.push(Op::Tri {
                t: t as u32,
                tri: self.tri[t],
                cc: self.cc[t],
            });
            self.tstamp[t] = self.gen;
        }
    }

    /// Saves `t` and queues its circumcentre for recomputation.
    #[inline]
    fn touch(&mut self, t: usize) {
        self.save_tri(t);
        if self.recording && self.dstamp[t] != self.txn {
            self.dstamp[t] = self.txn;
            self.dirty.push(t as u32);
        }
    }

    /// [`Mesh::touch`] for a triangle whose vertex set changes.
    #[inline]
    fn reshape(&mut self, t: usize) {
        self.touch(t);
        if self.recording {
            self.reshaped.push(t as u32);
        }
    }

    #[inline]
    fn save_vert(&mut self, v: usize) {
        if self.recording && self.vstamp[v] != self.gen {
            self.journal.push(Op::Vert {
                v: v as u32,
                pos: self.pos[v],
                vtri: self.vtri[v],
            });
            self.vstamp[v] = self.gen;
        }
    }

    fn set_vtri(&mut self, v: u32, r: u32) {
        if self.vtri[v as usize] != r {
            self.save_vert(v as usize);
            self.vtri[v as usize] = r;
        }
    }

    /// Moves vertex `v` to `p` in the journal without touching triangles
    /// (for a detached vertex, or one whose triangles the caller touches).
    pub(crate) fn set_pos(&mut self, v: u32, p: Vec2) {
        self.save_vert(v as usize);
        self.pos[v as usize] = p;
    }

    fn alloc(&mut self) -> usize {
        let (t, fresh) = match self.free.pop() {
            Some(t) => (t as usize, false),
            None => {
                let t = self.tri.len();
                assert!(t < MAX_TRIANGLES, "kinetic mesh: too many triangles");
                self.tri.push(Tri::FREE);
                self.cc.push(Vec2::ZERO);
                self.tstamp.push(0);
                self.dstamp.push(0);
                (t, true)
            }
        };
        if self.recording {
            self.journal.push(Op::Alloc { t: t as u32, fresh });
            // A fresh slot has nothing to restore; a reused one keeps its
            // stale contents (restored, harmlessly, on undo).
            if fresh {
                self.tstamp[t] = self.gen;
            }
        }
        self.reshape(t);
        t
    }

    fn release(&mut self, t: usize) {
        self.save_tri(t);
        self.tri[t] = Tri::FREE;
        self.free.push(t as u32);
        if self.recording {
            self.journal.push(Op::Free { t: t as u32 });
        }
    }

    /// Recomputes the circumcentres of every triangle changed in this
    /// transaction (or, outside transactions, of every triangle) and calls
    /// `f` with each live one's vertices.
    pub(crate) fn refresh_dirty(&mut self, mut f: impl FnMut(&[u32; 3])) {
        for k in 0..self.dirty.len() {
            let t = self.dirty[k] as usize;
            if self.tri[t].is_free() {
                continue;
            }
            self.cc[t] = self.circumcentre_of(t);
            f(&self.tri[t].v);
        }
    }

    /// Recomputes every circumcentre (after a build or a restore).
    pub(crate) fn refresh_all(&mut self) {
        for t in 0..self.tri.len() {
            if !self.tri[t].is_free() {
                self.cc[t] = self.circumcentre_of(t);
            }
        }
    }

    /// The circumcentre of triangle `t`, with the origin at an end of its
    /// shortest side (so near-duplicate generators stay accurate); NaN if
    /// the floating-point determinant vanishes.
    ///
    /// ```math
    /// \mathbf c = \mathbf o + \frac{1}{2\,\mathbf b \times \mathbf c'}
    ///   \big(c'_y |\mathbf b|^2 - b_y |\mathbf c'|^2,\; b_x |\mathbf c'|^2 - c'_x |\mathbf b|^2\big)
    /// ```
    #[inline]
    pub(crate) fn circumcentre_of(&self, t: usize) -> Vec2 {
        circumcentre(self.tri[t].v.map(|v| self.pos[v as usize]))
    }

    /// [`Mesh::circumcentre_of`] triangle `t` with vertex `v` at `q`
    /// (the same arithmetic, so the same bits as after the move).
    #[inline]
    pub(crate) fn circumcentre_at(&self, t: usize, v: u32, q: Vec2) -> Vec2 {
        circumcentre(
            self.tri[t]
                .v
                .map(|x| if x == v { q } else { self.pos[x as usize] }),
        )
    }

    /// Writes a certified in-place move outside any transaction: vertex `v`
    /// at `q` and the circumcentres `cc` of its star triangles `tris`
    /// (computed by [`Mesh::circumcentre_at`]). Nothing is journaled: the
    /// caller decided to keep the move before writing it.
    pub(crate) fn place(&mut self, v: u32, q: Vec2, tris: &[u32], cc: &[Vec2]) {
        debug_assert!(!self.is_dirty());
        self.pos[v as usize] = q;
        for (&t, &c) in tris.iter().zip(cc) {
            self.cc[t as usize] = c;
        }
    }

    // ----- stars -----------------------------------------------------------

    /// The reference after `r` counter-clockwise around the vertex at `r`'s corner.
    #[inline]
    pub(crate) fn ccw(&self, r: u32) -> u32 {
        let (t, c) = (rt(r), rc(r));
        let n = self.tri[t].n[next(c)];
        mk(rt(n), next(rc(n)))
    }

    /// Writes the star of `v` (references to its corners, counter-clockwise
    /// from `vtri[v]`) into `out`.
    pub(crate) fn star_of(&self, v: u32, out: &mut Vec<u32>) {
        out.clear();
        let r0 = self.vtri[v as usize];
        let mut r = r0;
        loop {
            out.push(r);
            r = self.ccw(r);
            if r == r0 || out.len() > 100_000 {
                break;
            }
        }
    }

    /// The vertex after the corner of `r` in its triangle (the star's link
    /// vertex `a_k` of triangle `(v, a_k, a_{k+1})`).
    #[inline]
    pub(crate) fn link_a(&self, r: u32) -> u32 {
        self.tri[rt(r)].v[next(rc(r))]
    }

    /// The vertex before the corner of `r` in its triangle (`a_{k+1}` of
    /// triangle `(v, a_k, a_{k+1})`: the neighbour across the edge between
    /// this triangle's circumcentre and the next one's).
    #[inline]
    pub(crate) fn link_b(&self, r: u32) -> u32 {
        self.tri[rt(r)].v[prev(rc(r))]
    }

    #[inline]
    fn p(&self, v: u32) -> Vec2 {
        self.pos[v as usize]
    }

    /// Links the edge `ra` (a reference to a triangle corner) to `rb`, both
    /// ways; `NIL` on either side leaves that side alone.
    #[inline]
    fn link(&mut self, ra: u32, rb: u32) {
        if ra != NIL {
            self.save_tri(rt(ra));
            self.tri[rt(ra)].n[rc(ra)] = rb;
        }
        if rb != NIL {
            self.save_tri(rt(rb));
            self.tri[rt(rb)].n[rc(rb)] = ra;
        }
    }

    // ----- Lawson flips ----------------------------------------------------

    /// Flips edges from the stack until every one tested is locally
    /// Delaunay; returns how many were flipped.
    fn lawson(&mut self) -> Result<usize, MeshError> {
        #[cfg(test)]
        if std::mem::take(&mut self.fail_next) {
            self.stack.clear();
            return Err(MeshError::Degenerate);
        }
        let mut flips = 0;
        while let Some(r) = self.stack.pop() {
            let (t, i) = (rt(r), rc(r));
            let n = self.tri[t].n[i];
            if n == NIL || self.tri[t].is_free() {
                continue;
            }
            let v = self.tri[t].v;
            let s = self.tri[rt(n)].v[rc(n)];
            if incircle(self.p(v[i]), self.p(v[next(i)]), self.p(v[prev(i)]), self.p(s)) > 0.0 {
                self.flip(t, i);
                flips += 1;
                if flips > FLIP_BUDGET {
                    self.stack.clear();
                    return Err(MeshError::Degenerate);
                }
            }
        }
        self.flips += flips as u64;
        Ok(flips)
    }

    /// Flips the edge opposite corner `i` of `t`: triangles `t = (p, q, r)`
    /// and `u = (s, r, q)` become `t = (p, q, s)` and `u = (p, s, r)`; the
    /// four outer edges go on Lawson's stack.
    fn flip(&mut self, t: usize, i: usize) {
        let tt = self.tri[t];
        let ru = tt.n[i];
        let (u, j) = (rt(ru), rc(ru));
        let uu = self.tri[u];
        let (p, q, r) = (tt.v[i], tt.v[next(i)], tt.v[prev(i)]);
        let s = uu.v[j];
        debug_assert_eq!(uu.v[next(j)], r);
        debug_assert_eq!(uu.v[prev(j)], q);
        let n_rp = tt.n[next(i)];
        let n_pq = tt.n[prev(i)];
        let n_qs = uu.n[next(j)];
        let n_sr = uu.n[prev(j)];
        self.reshape(t);
        self.reshape(u);
        self.tri[t] = Tri {
            v: [p, q, s],
            n: [n_qs, mk(u, 2), n_pq],
        };
        self.tri[u] = Tri {
            v: [p, s, r],
            n: [n_sr, n_rp, mk(t, 1)],
        };
        for (nr, own) in [
            (n_qs, mk(t, 0)),
            (n_pq, mk(t, 2)),
            (n_sr, mk(u, 0)),
            (n_rp, mk(u, 1)),
        ] {
            if nr != NIL {
                self.save_tri(rt(nr));
                self.tri[rt(nr)].n[rc(nr)] = own;
            }
        }
        self.fix_vtri(p, t, u, mk(t, 0));
        self.fix_vtri(q, t, u, mk(t, 1));
        self.fix_vtri(s, t, u, mk(t, 2));
        self.fix_vtri(r, t, u, mk(u, 2));
        self.stack.extend([mk(t, 0), mk(t, 2), mk(u, 0), mk(u, 1)]);
    }

    /// Points `vtri[x]` at `r` if it pointed into triangle `a` or `b`.
    #[inline]
    fn fix_vtri(&mut self, x: u32, a: usize, b: usize, r: u32) {
        let cur = rt(self.vtri[x as usize]);
        if cur == a || cur == b {
            self.set_vtri(x, r);
        }
    }

    // ----- moves -----------------------------------------------------------

    /// Whether `q` lies strictly inside the kernel of the star `star` (every
    /// star triangle stays counter-clockwise with its centre at `q`).
    fn in_kernel(&self, star: &[u32], q: Vec2) -> bool {
        star.iter().all(|&r| {
            let tv = self.tri[rt(r)].v;
            orient(q, self.p(tv[next(rc(r))]), self.p(tv[prev(rc(r))])) > 0.0
        })
    }

    /// CGAL's `is_delaunay_after_displacement` for the centre of `star`
    /// moved to `q`: pushes onto `out` each link edge whose far apex and each
    /// spoke whose far vertex lies strictly inside the new circle.
    fn failing_edges(&self, star: &[u32], q: Vec2, out: &mut Vec<u32>) {
        let d = star.len();
        for k in 0..d {
            let (t, c) = (rt(star[k]), rc(star[k]));
            let tv = self.tri[t].v;
            let (a, b) = (self.p(tv[next(c)]), self.p(tv[prev(c)]));
            let n = self.tri[t].n[c];
            if n != NIL && incircle(q, a, b, self.p(self.tri[rt(n)].v[rc(n)])) > 0.0 {
                out.push(mk(t, c));
            }
            let before = self.link_a(star[if k == 0 { d - 1 } else { k - 1 }]);
            if incircle(q, a, b, self.p(before)) > 0.0 {
                out.push(mk(t, prev(c)));
            }
        }
    }

    /// Classifies the move of vertex `v` (attached, not a sentinel, not at
    /// `q`) to `q` without changing the mesh: the star of `v` goes into
    /// [`Mesh::star`], and for a move that stays in the star's kernel the
    /// edges that would fail the Delaunay test go on Lawson's stack. Then
    /// [`Mesh::finish_move`] makes it.
    pub(crate) fn classify_move(&mut self, v: u32, q: Vec2) -> Moved {
        let mut star = std::mem::take(&mut self.star);
        self.star_of(v, &mut star);
        let class = if !self.in_kernel(&star, q) {
            Moved::Reinserted
        } else {
            let mut stack = std::mem::take(&mut self.stack);
            stack.clear();
            self.failing_edges(&star, q, &mut stack);
            let flips = !stack.is_empty();
            self.stack = stack;
            if flips {
                Moved::Flipped
            } else {
                Moved::InPlace
            }
        };
        self.star = star;
        class
    }

    /// The star [`Mesh::classify_move`] listed.
    pub(crate) fn star(&self) -> &[u32] {
        &self.star
    }

    /// Moves the vertex `v` (attached, not a sentinel) to `q`, which must
    /// lie strictly inside the sentinel square.
    pub(crate) fn move_vertex(&mut self, v: u32, q: Vec2) -> Result<Moved, MeshError> {
        if self.p(v) == q {
            return Ok(Moved::InPlace);
        }
        let class = self.classify_move(v, q);
        self.finish_move(v, q, class)
    }

    /// Makes the move [`Mesh::classify_move`] just classified as `class`
    /// (nothing changed in between): in place, with Lawson flips from the
    /// failing edges, or by removing `v` and inserting it again.
    pub(crate) fn finish_move(&mut self, v: u32, q: Vec2, class: Moved) -> Result<Moved, MeshError> {
        if class == Moved::Reinserted {
            let hint = self.remove_vertex(v)?;
            self.set_pos(v, q);
            self.insert_vertex(v, hint)?;
            return Ok(Moved::Reinserted);
        }
        self.set_pos(v, q);
        let star = std::mem::take(&mut self.star);
        for &r in &star {
            self.touch(rt(r));
        }
        self.star = star;
        if class == Moved::InPlace {
            Ok(Moved::InPlace)
        } else {
            self.lawson().map(|_| Moved::Flipped)
        }
    }
}

/// The circumcentre of the triangle `[a, b, c]` (see [`Mesh::circumcentre_of`]).
#[inline]
fn circumcentre([a, b, c]: [Vec2; 3]) -> Vec2 {
    let (lab, lbc, lca) = ((b - a).norm2(), (c - b).norm2(), (a - c).norm2());
    let (o, p, q) = if lab <= lbc && lab <= lca {
        (a, b, c)
    } else if lbc <= lca {
        (b, c, a)
    } else {
        (c, a, b)
    };
    let (p, q) = (p - o, q - o);
    let d = p.cross(q);
    if d == 0.0 {
        return Vec2::new(f64::NAN, f64::NAN);
    }
    let s = 0.5 / d;
    let (pp, qq) = (p.norm2(), q.norm2());
    o + Vec2::new((q.y * pp - p.y * qq) * s, (p.x * qq - q.x * pp) * s)
}

mod check;
mod edit;
mod layout;
#[cfg(test)]
mod tests;
