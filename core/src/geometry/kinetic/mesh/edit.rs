//! Editing the mesh: inserting a vertex (point location by a visibility
//! walk, a triangle or edge split, Lawson flips) and removing one (ear
//! clipping of its star with the Delaunay-ear test).

use super::*;

impl Mesh {
    /// Inserts the detached vertex `v` at its position, locating it from
    /// the triangle `hint`.
    pub(crate) fn insert_vertex(&mut self, v: u32, hint: usize) -> Result<(), MeshError> {
        let q = self.p(v);
        match self.locate(q, hint)? {
            Loc::OnVertex(w) => Err(MeshError::Coincident(w)),
            Loc::Inside(t) => {
                self.split_triangle(v, t);
                self.lawson().map(|_| ())
            }
            Loc::OnEdge(r) => {
                if self.tri[rt(r)].n[rc(r)] == NIL {
                    return Err(MeshError::Degenerate);
                }
                self.split_edge(v, r);
                self.lawson().map(|_| ())
            }
        }
    }

    /// Splits `t = (a, b, c)` at the vertex `p` into `(p, b, c)`,
    /// `(p, c, a)` and `(p, a, b)`.
    fn split_triangle(&mut self, p: u32, t: usize) {
        let tt = self.tri[t];
        let [a, b, c] = tt.v;
        self.reshape(t);
        let t1 = self.alloc();
        let t2 = self.alloc();
        self.tri[t] = Tri {
            v: [p, b, c],
            n: [NIL, mk(t1, 2), mk(t2, 1)],
        };
        self.tri[t1] = Tri {
            v: [p, c, a],
            n: [NIL, mk(t2, 2), mk(t, 1)],
        };
        self.tri[t2] = Tri {
            v: [p, a, b],
            n: [NIL, mk(t, 2), mk(t1, 1)],
        };
        self.link(mk(t, 0), tt.n[0]);
        self.link(mk(t1, 0), tt.n[1]);
        self.link(mk(t2, 0), tt.n[2]);
        self.set_vtri(p, mk(t, 0));
        self.last = t;
        self.fix_vtri(a, t, t, mk(t1, 2));
        self.fix_vtri(b, t, t, mk(t, 1));
        self.fix_vtri(c, t, t, mk(t, 2));
        self.stack.clear();
        self.stack.extend([mk(t, 0), mk(t1, 0), mk(t2, 0)]);
    }

    /// Splits the edge `r` (of `t = (a, b, c)`, opposite `a`, shared with
    /// `u = (d, c, b)`) at the vertex `p` into four triangles.
    fn split_edge(&mut self, p: u32, r: u32) {
        let (t, i) = (rt(r), rc(r));
        let tt = self.tri[t];
        let ru = tt.n[i];
        let (u, j) = (rt(ru), rc(ru));
        let uu = self.tri[u];
        let (a, b, c) = (tt.v[i], tt.v[next(i)], tt.v[prev(i)]);
        let d = uu.v[j];
        let (n_ab, n_ca) = (tt.n[prev(i)], tt.n[next(i)]);
        let (n_dc, n_bd) = (uu.n[prev(j)], uu.n[next(j)]);
        self.reshape(t);
        self.reshape(u);
        let t1 = self.alloc();
        let t2 = self.alloc();
        self.tri[t] = Tri {
            v: [p, a, b],
            n: [NIL, mk(t2, 2), mk(t1, 1)],
        };
        self.tri[t1] = Tri {
            v: [p, c, a],
            n: [NIL, mk(t, 2), mk(u, 1)],
        };
        self.tri[u] = Tri {
            v: [p, d, c],
            n: [NIL, mk(t1, 2), mk(t2, 1)],
        };
        self.tri[t2] = Tri {
            v: [p, b, d],
            n: [NIL, mk(u, 2), mk(t, 1)],
        };
        self.link(mk(t, 0), n_ab);
        self.link(mk(t1, 0), n_ca);
        self.link(mk(u, 0), n_dc);
        self.link(mk(t2, 0), n_bd);
        self.set_vtri(p, mk(t, 0));
        self.last = t;
        self.fix_vtri(a, t, u, mk(t, 1));
        self.fix_vtri(b, t, u, mk(t, 2));
        self.fix_vtri(c, t, u, mk(u, 2));
        self.fix_vtri(d, t, u, mk(u, 1));
        self.stack.clear();
        self.stack.extend([mk(t, 0), mk(t1, 0), mk(u, 0), mk(t2, 0)]);
    }

    /// Removes the vertex `v` (attached, not a sentinel) and fills its star
    /// with Delaunay triangles by ear clipping: an ear of the link polygon
    /// is cut off when it is strictly convex and no other link vertex lies
    /// strictly inside its circumcircle (such an ear always exists, since
    /// the Delaunay triangulation of the remaining points fills the hole).
    /// Returns a triangle of the filled hole.
    pub(crate) fn remove_vertex(&mut self, v: u32) -> Result<usize, MeshError> {
        let mut star = std::mem::take(&mut self.star);
        let mut poly = std::mem::take(&mut self.poly);
        let mut own = std::mem::take(&mut self.own);
        let mut slots = std::mem::take(&mut self.slots);
        self.star_of(v, &mut star);
        poly.clear();
        own.clear();
        slots.clear();
        for &r in &star {
            let (t, c) = (rt(r), rc(r));
            poly.push(self.tri[t].v[next(c)]);
            own.push(self.tri[t].n[c]);
            slots.push(t as u32);
            self.reshape(t);
        }
        let result = self.fill_hole(&mut poly, &mut own, &slots);
        if result.is_ok() {
            self.set_vtri(v, NIL);
        }
        self.star = star;
        self.poly = poly;
        self.own = own;
        self.slots = slots;
        result
    }

    fn fill_hole(
        &mut self,
        poly: &mut Vec<u32>,
        own: &mut Vec<u32>,
        slots: &[u32],
    ) -> Result<usize, MeshError> {
        #[cfg(test)]
        if std::mem::take(&mut self.fail_next) {
            return Err(MeshError::Degenerate);
        }
        let mut used = 0;
        while poly.len() > 3 {
            let m = poly.len();
            let Some(k) = (0..m).find(|&k| self.is_delaunay_ear(poly, k)) else {
                return Err(MeshError::Degenerate);
            };
            let km = if k == 0 { m - 1 } else { k - 1 };
            let kp = if k + 1 == m { 0 } else { k + 1 };
            let t = slots[used] as usize;
            used += 1;
            self.tri[t] = Tri {
                v: [poly[km], poly[k], poly[kp]],
                n: [NIL; 3],
            };
            self.link(mk(t, 0), own[k]);
            self.link(mk(t, 2), own[km]);
            own[km] = mk(t, 1);
            poly.remove(k);
            own.remove(k);
        }
        let t = slots[used] as usize;
        used += 1;
        self.tri[t] = Tri {
            v: [poly[0], poly[1], poly[2]],
            n: [NIL; 3],
        };
        self.link(mk(t, 0), own[1]);
        self.link(mk(t, 1), own[2]);
        self.link(mk(t, 2), own[0]);
        for &s in &slots[used..] {
            self.release(s as usize);
        }
        // Link vertices whose corner reference went stale.
        for &s in &slots[..used] {
            for c in 0..3 {
                let x = self.tri[s as usize].v[c];
                let r = self.vtri[x as usize];
                if self.tri[rt(r)].is_free() || self.tri[rt(r)].v[rc(r)] != x {
                    self.set_vtri(x, mk(s as usize, c));
                }
            }
        }
        self.last = slots[0] as usize;
        Ok(slots[0] as usize)
    }

    fn is_delaunay_ear(&self, poly: &[u32], k: usize) -> bool {
        let m = poly.len();
        let km = if k == 0 { m - 1 } else { k - 1 };
        let kp = if k + 1 == m { 0 } else { k + 1 };
        let (a, b, c) = (self.p(poly[km]), self.p(poly[k]), self.p(poly[kp]));
        if orient(a, b, c) <= 0.0 {
            return false;
        }
        (0..m)
            .filter(|&w| w != km && w != k && w != kp)
            .all(|w| incircle(a, b, c, self.p(poly[w])) <= 0.0)
    }

    // ----- point location --------------------------------------------------

    /// Locates `q` (strictly inside the sentinel square) by a visibility
    /// walk from triangle `start` (it terminates in a Delaunay
    /// triangulation; a scan of every triangle backs it up).
    pub(crate) fn locate(&self, q: Vec2, start: usize) -> Result<Loc, MeshError> {
        let mut t = if start < self.tri.len() && !self.tri[start].is_free() {
            start
        } else {
            self.any_live().ok_or(MeshError::Degenerate)?
        };
        let limit = self.tri.len() + 16;
        'walk: for step in 0..limit {
            let tt = self.tri[t];
            for k in 0..3 {
                let i = (k + step) % 3;
                let a = self.p(tt.v[next(i)]);
                let b = self.p(tt.v[prev(i)]);
                if orient(a, b, q) < 0.0 {
                    let n = tt.n[i];
                    if n == NIL {
                        return Err(MeshError::Degenerate);
                    }
                    t = rt(n);
                    continue 'walk;
                }
            }
            return Ok(self.classify(t, q));
        }
        (0..self.tri.len())
            .filter(|&t| !self.tri[t].is_free())
            .find(|&t| {
                let v = self.tri[t].v;
                (0..3).all(|i| orient(self.p(v[next(i)]), self.p(v[prev(i)]), q) >= 0.0)
            })
            .map(|t| self.classify(t, q))
            .ok_or(MeshError::Degenerate)
    }

    fn any_live(&self) -> Option<usize> {
        (0..self.tri.len()).find(|&t| !self.tri[t].is_free())
    }

    /// Where `q`, inside or on the closed triangle `t`, lies.
    fn classify(&self, t: usize, q: Vec2) -> Loc {
        let v = self.tri[t].v;
        let zero: Vec<usize> = (0..3)
            .filter(|&i| orient(self.p(v[next(i)]), self.p(v[prev(i)]), q) == 0.0)
            .collect();
        match zero.as_slice() {
            [] => Loc::Inside(t),
            [i] => Loc::OnEdge(mk(t, *i)),
            // On two edges: the vertex they share (the third corner is neither).
            [i, j] => Loc::OnVertex(v[3 - i - j]),
            _ => Loc::OnVertex(v[0]),
        }
    }

    /// A live triangle near vertex `v` (its own, or any).
    #[cfg(test)]
    pub(crate) fn triangle_near(&self, v: u32) -> usize {
        match self.vtri.get(v as usize) {
            Some(&r) if r != NIL => rt(r),
            _ => self.any_live().unwrap_or(0),
        }
    }
}
