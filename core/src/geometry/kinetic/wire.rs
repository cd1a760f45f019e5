//! The checkpoint form of a kinetic tessellation: the domain, the mesh's
//! arrays and the slot table as they are (so a restored run walks the same
//! stars in the same order); circumcentres and polygons are recomputed.
//! Decoding validates the mesh (references in range and symmetric, every
//! triangle counter-clockwise and locally Delaunay, every star closed) and
//! the slot table, so a tampered checkpoint is an error, not a corrupt run.

use super::mesh::{Mesh, Tri, NIL, SENTINELS};
use super::KineticTessellation;
use crate::geometry::{CellId, Polygon, Vec2};
use serde::de::Error as _;
use serde::ser::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

#[derive(Serialize)]
struct WireRef<'a> {
    domain: &'a Polygon,
    pos: &'a [Vec2],
    vtri: &'a [u32],
    tri: &'a [Tri],
    free: &'a [u32],
    last: usize,
    vid: &'a [CellId],
    vfree: &'a [u32],
    index_of: &'a [u32],
    churn: usize,
}

#[derive(Deserialize)]
struct Wire {
    domain: Polygon,
    pos: Vec<Vec2>,
    vtri: Vec<u32>,
    tri: Vec<Tri>,
    free: Vec<u32>,
    last: usize,
    vid: Vec<CellId>,
    vfree: Vec<u32>,
    index_of: Vec<u32>,
    churn: usize,
}

impl Serialize for KineticTessellation {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if !self.journal.is_empty() || self.mesh.is_dirty() {
            return Err(S::Error::custom("the tessellation has an open transaction"));
        }
        WireRef {
            domain: &self.domain,
            pos: &self.mesh.pos,
            vtri: &self.mesh.vtri,
            tri: &self.mesh.tri,
            free: &self.mesh.free,
            last: self.mesh.last,
            vid: &self.vid,
            vfree: &self.vfree,
            index_of: &self.index_of,
            churn: self.churn,
        }
        .serialize(s)
    }
}

/// A mesh that fails its checks decodes into an empty tessellation that
/// remembers why ([`KineticTessellation::validate`] returns the reason;
/// the checkpoint decoder always calls it): serde error messages do not
/// survive every format.
impl<'de> Deserialize<'de> for KineticTessellation {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let w = Wire::deserialize(d)?;
        let domain = w.domain.clone();
        match from_wire(w) {
            Ok(t) => Ok(t),
            Err(e) => {
                let mut t = KineticTessellation::new(domain, &[])
                    .or_else(|_| {
                        let unit = Polygon::rectangle(0.0, 0.0, 1.0, 1.0).map_err(|e| e.to_string())?;
                        KineticTessellation::new(unit, &[]).map_err(|e| e.to_string())
                    })
                    .map_err(D::Error::custom)?;
                t.invalid = Some(format!("invalid kinetic tessellation: {e}"));
                Ok(t)
            }
        }
    }
}

fn from_wire(w: Wire) -> Result<KineticTessellation, String> {
    let nv = w.pos.len();
    if w.vtri.len() != nv || w.vid.len() != nv {
        return Err("vertex arrays of different lengths".into());
    }
    if w.last >= w.tri.len() {
        return Err("bad location hint".into());
    }
    let mesh = Mesh::from_parts(w.pos, w.vtri, w.tri, w.free, w.last);
    mesh.check()?;
    let live = w.vid.iter().filter(|&&id| id != NIL).count();
    for (v, &id) in w.vid.iter().enumerate() {
        if id != NIL && w.index_of.get(id as usize) != Some(&(v as u32)) {
            return Err(format!("cell {id} is not indexed"));
        }
    }
    if w.index_of.iter().filter(|&&v| v != NIL).count() != live {
        return Err("the id index lists dead cells".into());
    }
    if w.vid.len() < SENTINELS as usize {
        return Err("the sentinels are missing".into());
    }
    let mut t = KineticTessellation::from_parts(w.domain, mesh, w.vid, w.vfree);
    t.churn = w.churn;
    t.check_tables()?;
    t.mesh.refresh_all();
    t.recompute_all_geometry();
    Ok(t)
}
