//! Per-cell quantities, and which of them a run maintains.
//!
//! Every plugin declares what it reads through a `needs()` hook
//! ([`crate::energy::EnergyTerm::needs`], [`crate::fate::FateRule::needs`],
//! [`crate::observer::Observer::needs`], [`crate::boundary::Boundary::needs`];
//! the default is the empty set). The engine maintains the union of the
//! declarations of the plugins it runs with, and nothing more:
//!
//! - [`Quantities::GEOMETRY`] — the clipped polygon of every cell (area,
//!   perimeter, edges with their lengths and what lies across) and the cached
//!   per-cell total energy. The engine needs these itself (the Metropolis
//!   step of Eq. 1 and the incremental patch of the tessellation work on the
//!   edges), so they are always maintained; declaring `GEOMETRY` documents
//!   what a plugin reads and changes nothing.
//! - [`Quantities::CENTROID`] and [`Quantities::TERM_ENERGIES`] — optional:
//!   maintained only when some plugin declares them (or a caller asks with
//!   [`crate::engine::Engine::require`]).
//!
//! An optional quantity is never accumulated: it is recomputed from the
//! current geometry for exactly the cells whose energy the engine recomputes,
//! saved before and put back when a proposal is rejected, like the cached
//! energies. It is not stored in a checkpoint; a restore recomputes it, and
//! the restored value is bit for bit the one an uninterrupted run holds.
//!
//! **Architecture invariant:** the engine maintains an optional quantity only
//! if a plugin declared it; with none declared it costs nothing.

use crate::geometry::{CellGeometry, Vec2};
use std::fmt;
use std::ops::{BitOr, BitOrAssign};

/// A set of per-cell quantities (a small bitset; `Copy`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Quantities(u8);

impl Quantities {
    /// The empty set: the plugin reads nothing about the cells.
    pub const NONE: Quantities = Quantities(0);
    /// The clipped Voronoi polygon of each cell: area `A` (µm²), perimeter `P`
    /// (µm), edges with their lengths (µm) and what lies across each. Always
    /// maintained (the engine itself needs it); declaring it is documentation.
    pub const GEOMETRY: Quantities = Quantities(1);
    /// The centroid of each cell's clipped polygon (µm), optional; see
    /// [`centroid`] for the formula.
    pub const CENTROID: Quantities = Quantities(1 << 1);
    /// Each energy term's contribution `e_term(i)` to each cell's energy (ε),
    /// optional; the cell energy is their sum, `e(i) = Σ_term e_term(i)`, in
    /// the order of the scenario's `energy` list.
    pub const TERM_ENERGIES: Quantities = Quantities(1 << 2);
    /// The quantities the engine maintains only on request.
    pub const OPTIONAL: Quantities = Quantities(Self::CENTROID.0 | Self::TERM_ENERGIES.0);

    const NAMED: [(Quantities, &'static str); 3] = [
        (Self::GEOMETRY, "geometry"),
        (Self::CENTROID, "centroid"),
        (Self::TERM_ENERGIES, "term_energies"),
    ];

    /// Both sets together.
    pub const fn union(self, other: Quantities) -> Quantities {
        Quantities(self.0 | other.0)
    }
    /// The members of `self` that are not in `other`.
    pub const fn difference(self, other: Quantities) -> Quantities {
        Quantities(self.0 & !other.0)
    }
    /// The members of both.
    pub const fn intersection(self, other: Quantities) -> Quantities {
        Quantities(self.0 & other.0)
    }
    /// Whether every member of `other` is in `self` (true for an empty `other`).
    pub const fn contains(self, other: Quantities) -> bool {
        self.0 & other.0 == other.0
    }
    /// Whether the set is empty.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// The single-member sets in `self`, in declaration order.
    pub fn iter(self) -> impl Iterator<Item = Quantities> {
        Self::NAMED
            .into_iter()
            .filter(move |(q, _)| self.contains(*q))
            .map(|(q, _)| q)
    }
    /// Stable snake_case names of the members, in declaration order.
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        Self::NAMED
            .into_iter()
            .filter(move |(q, _)| self.contains(*q))
            .map(|(_, n)| n)
    }
}

impl BitOr for Quantities {
    type Output = Quantities;
    fn bitor(self, rhs: Quantities) -> Quantities {
        self.union(rhs)
    }
}

impl BitOrAssign for Quantities {
    fn bitor_assign(&mut self, rhs: Quantities) {
        *self = self.union(rhs);
    }
}

impl fmt::Display for Quantities {
    /// The member names joined by `+`, or `none`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("none");
        }
        for (i, n) in self.names().enumerate() {
            if i > 0 {
                f.write_str("+")?;
            }
            f.write_str(n)?;
        }
        Ok(())
    }
}

/// How often the engine recomputed an optional quantity of one cell (work
/// counters of this process; not part of a checkpoint, not in `Stats` so that
/// the run summary stays as it was).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct QuantityCounts {
    /// Cell centroids computed.
    pub centroids: u64,
    /// Cells whose per-term energies were computed (all terms of one cell count once).
    pub term_energies: u64,
}

/// Centroid of a cell's clipped polygon (µm), from its counter-clockwise
/// edges `(a_k, b_k)` by Green's theorem, relative to the first vertex `o` to
/// limit cancellation:
///
/// ```math
/// \mathbf c = \mathbf o + \frac{\sum_k (\mathbf a_k' + \mathbf b_k')\,(\mathbf a_k' \times \mathbf b_k')}
///                            {3 \sum_k \mathbf a_k' \times \mathbf b_k'},
/// \qquad \mathbf a_k' = \mathbf a_k - \mathbf o,\ \mathbf b_k' = \mathbf b_k - \mathbf o .
/// ```
///
/// The sum runs over the edges in any order, so it holds for any closed
/// boundary. A polygon without area (no edges, or a zero or non-finite
/// cross-product sum) gets the mean of its edge start points; with no
/// edges at all, `(NaN, NaN)`.
pub fn centroid(g: &CellGeometry) -> Vec2 {
    let Some(first) = g.edges().next() else {
        return Vec2::new(f64::NAN, f64::NAN);
    };
    let o = first.a;
    let (mut twice_area, mut mx, mut my) = (0.0, 0.0, 0.0);
    for e in g.edges() {
        let (a, b) = (e.a - o, e.b - o);
        let c = a.cross(b);
        twice_area += c;
        mx += (a.x + b.x) * c;
        my += (a.y + b.y) * c;
    }
    if twice_area != 0.0 && twice_area.is_finite() {
        let k = 1.0 / (3.0 * twice_area);
        Vec2::new(o.x + mx * k, o.y + my * k)
    } else {
        let n = g.edge_count() as f64;
        let (sx, sy) = g.edges().fold((0.0, 0.0), |(x, y), e| (x + e.a.x, y + e.a.y));
        Vec2::new(sx / n, sy / n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Edge, Neighbor};

    fn polygon(pts: &[(f64, f64)]) -> CellGeometry {
        let v: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let edges = (0..v.len()).map(|k| {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            Edge {
                neighbor: Neighbor::Wall(k as u32),
                a,
                b,
                length: (b - a).norm(),
            }
        });
        CellGeometry::from_edges(0.0, 0.0, edges)
    }

    #[test]
    fn set_operations() {
        let q = Quantities::CENTROID | Quantities::GEOMETRY;
        assert!(q.contains(Quantities::CENTROID) && q.contains(Quantities::GEOMETRY));
        assert!(!q.contains(Quantities::TERM_ENERGIES));
        assert!(q.contains(Quantities::NONE));
        assert_eq!(q.difference(Quantities::GEOMETRY), Quantities::CENTROID);
        assert_eq!(q.intersection(Quantities::OPTIONAL), Quantities::CENTROID);
        assert_eq!(q.to_string(), "geometry+centroid");
        assert_eq!(Quantities::NONE.to_string(), "none");
        assert_eq!(Quantities::OPTIONAL.iter().count(), 2);
        assert_eq!(
            Quantities::OPTIONAL.names().collect::<Vec<_>>(),
            ["centroid", "term_energies"]
        );
    }

    #[test]
    fn centroids_of_known_shapes() {
        // Unit square shifted to (10, 20): centre (10.5, 20.5).
        let c = centroid(&polygon(&[
            (10.0, 20.0),
            (11.0, 20.0),
            (11.0, 21.0),
            (10.0, 21.0),
        ]));
        assert!((c.x - 10.5).abs() < 1e-12 && (c.y - 20.5).abs() < 1e-12, "{c:?}");
        // Right triangle (0,0), (3,0), (0,6): the vertex mean (1, 2).
        let c = centroid(&polygon(&[(0.0, 0.0), (3.0, 0.0), (0.0, 6.0)]));
        assert!((c.x - 1.0).abs() < 1e-12 && (c.y - 2.0).abs() < 1e-12, "{c:?}");
        // L shape: squares [0,2]×[0,1] (area 2, centre (1, 0.5)) and [0,1]×[1,2]
        // (area 1, centre (0.5, 1.5)) → ((2 + 0.5)/3, (1 + 1.5)/3).
        let c = centroid(&polygon(&[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]));
        assert!(
            (c.x - 2.5 / 3.0).abs() < 1e-12 && (c.y - 2.5 / 3.0).abs() < 1e-12,
            "{c:?}"
        );
    }

    #[test]
    fn degenerate_polygons_do_not_panic() {
        let c = centroid(&CellGeometry::default());
        assert!(c.x.is_nan() && c.y.is_nan());
        // Collinear points: no area, the mean of the edge starts.
        let c = centroid(&polygon(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]));
        assert_eq!((c.x, c.y), (1.0, 0.0));
    }
}
