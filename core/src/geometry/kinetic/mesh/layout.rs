//! Renumbering the mesh (see [`Mesh::relayout`]).

use super::*;

impl Mesh {
    /// Renumbers the vertex slots by `vmap` (old slot → new slot, `NIL`
    /// for a dropped free slot; the sentinels keep theirs) and the live
    /// triangles in ascending order of their lowest new vertex number (ties
    /// in the old order), dropping free triangle slots. Every triangle keeps
    /// its corners in the same order and every vertex its corner
    /// reference, so every star is walked from the same triangle in the same
    /// order: nothing computed from the mesh changes. Between transactions
    /// only.
    pub(crate) fn relayout(&mut self, vmap: &[u32], new_vertices: usize) {
        debug_assert!(self.journal.is_empty());
        let nt = self.tri.len();
        let mut order: Vec<(u32, u32)> = (0..nt)
            .filter(|&t| !self.tri[t].is_free())
            .map(|t| {
                (
                    self.tri[t].v.iter().map(|&v| vmap[v as usize]).min().unwrap_or(0),
                    t as u32,
                )
            })
            .collect();
        order.sort_unstable();
        let mut tmap = vec![NIL; nt];
        for (k, &(_, t)) in order.iter().enumerate() {
            tmap[t as usize] = k as u32;
        }
        let remap = |r: u32| {
            if r == NIL {
                NIL
            } else {
                mk(tmap[rt(r)] as usize, rc(r))
            }
        };
        let mut tri = Vec::with_capacity(order.len());
        let mut cc = Vec::with_capacity(order.len());
        for &(_, t) in &order {
            let old = self.tri[t as usize];
            tri.push(Tri {
                v: old.v.map(|v| vmap[v as usize]),
                n: old.n.map(remap),
            });
            cc.push(self.cc[t as usize]);
        }
        let mut pos = vec![Vec2::ZERO; new_vertices];
        let mut vtri = vec![NIL; new_vertices];
        for (v, &nv) in vmap.iter().enumerate() {
            if nv != NIL {
                pos[nv as usize] = self.pos[v];
                vtri[nv as usize] = remap(self.vtri[v]);
            }
        }
        self.last = match tmap.get(self.last) {
            Some(&t) if t != NIL => t as usize,
            _ => 0,
        };
        self.txn_last = self.last;
        self.tri = tri;
        self.cc = cc;
        self.pos = pos;
        self.vtri = vtri;
        self.free.clear();
        self.tstamp = vec![0; self.tri.len()];
        self.dstamp = vec![0; self.tri.len()];
        self.vstamp = vec![0; new_vertices];
    }
}
