//! The validity check of a mesh (for decoded checkpoints and tests).

use super::*;

impl Mesh {
    // ----- checks ----------------------------------------------------------

    /// Whether the mesh is a valid Delaunay triangulation of its attached
    /// vertices in the sentinel square: references in range and
    /// symmetric, every triangle strictly counter-clockwise and locally
    /// Delaunay, the hull the sentinel square, the free list exactly the
    /// free slots, every attached vertex's corner reference right and its
    /// star closed, and Euler's count of triangles.
    pub(crate) fn check(&self) -> Result<(), String> {
        let nv = self.pos.len();
        let nt = self.tri.len();
        if self.vtri.len() != nv || self.cc.len() != nt {
            return Err("mesh arrays of different lengths".into());
        }
        if nv < SENTINELS as usize {
            return Err("the sentinels are missing".into());
        }
        let s = &self.pos[..4];
        let square = s[0].x == s[3].x
            && s[1].x == s[2].x
            && s[0].y == s[1].y
            && s[2].y == s[3].y
            && s[1].x - s[0].x == s[3].y - s[0].y
            && s[1].x > s[0].x;
        if !square {
            return Err("the sentinels do not form a square".into());
        }
        let mut free = vec![false; nt];
        for &t in &self.free {
            let t = t as usize;
            if t >= nt || free[t] || !self.tri[t].is_free() {
                return Err(format!("bad free triangle slot {t}"));
            }
            free[t] = true;
        }
        let mut live = 0usize;
        for (t, tt) in self.tri.iter().enumerate() {
            if tt.is_free() {
                if !free[t] {
                    return Err(format!("triangle {t} is free but not listed"));
                }
                continue;
            }
            live += 1;
            if tt.v.iter().any(|&v| v as usize >= nv)
                || tt.v[0] == tt.v[1]
                || tt.v[1] == tt.v[2]
                || tt.v[0] == tt.v[2]
            {
                return Err(format!("triangle {t} has bad vertices"));
            }
            if tt.v.iter().any(|&v| self.vtri[v as usize] == NIL) {
                return Err(format!("triangle {t} uses a detached vertex"));
            }
            let [a, b, c] = tt.v.map(|v| self.p(v));
            if orient(a, b, c) <= 0.0 {
                return Err(format!("triangle {t} is not counter-clockwise"));
            }
            for i in 0..3 {
                let r = tt.n[i];
                let (x, y) = (tt.v[next(i)], tt.v[prev(i)]);
                if r == NIL {
                    if x >= SENTINELS || y >= SENTINELS {
                        return Err(format!("triangle {t} has an open edge inside the hull"));
                    }
                    continue;
                }
                let (u, j) = (rt(r), rc(r));
                if u >= nt || j > 2 || self.tri[u].is_free() || self.tri[u].n[j] != mk(t, i) {
                    return Err(format!("triangle {t}: neighbour reference {i} is not symmetric"));
                }
                let uu = self.tri[u];
                if uu.v[next(j)] != y || uu.v[prev(j)] != x {
                    return Err(format!("triangles {t} and {u} do not share their edge"));
                }
                if incircle(a, b, c, self.p(uu.v[j])) > 0.0 {
                    return Err(format!("triangles {t} and {u} are not Delaunay"));
                }
            }
        }
        let attached = (0..nv).filter(|&v| self.vtri[v] != NIL).count();
        if live + 6 != 2 * attached {
            return Err(format!(
                "{live} triangles for {attached} vertices (Euler: 2V − 6)"
            ));
        }
        let mut star = Vec::new();
        let mut corners = 0usize;
        for v in 0..nv as u32 {
            let r = self.vtri[v as usize];
            if r == NIL {
                continue;
            }
            if rt(r) >= nt || rc(r) > 2 || self.tri[rt(r)].is_free() || self.tri[rt(r)].v[rc(r)] != v {
                return Err(format!("vertex {v} has a bad corner reference"));
            }
            if v < SENTINELS {
                continue;
            }
            self.star_of(v, &mut star);
            if star.len() > 1000 || star.iter().any(|&r| self.tri[rt(r)].v[rc(r)] != v) {
                return Err(format!("the star of vertex {v} is not closed"));
            }
            corners += star.len();
        }
        // Interior corners plus the sentinels' (two triangles share the
        // square's diagonal at the start; every sentinel has at least one).
        if corners > 3 * live {
            return Err("stars overlap".into());
        }
        Ok(())
    }
}
