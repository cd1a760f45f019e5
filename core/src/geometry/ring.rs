//! The clipped Voronoi polygon of one cell ([`CellGeometry`]), stored as a
//! compact ring of corners.
//!
//! A polygon's edges mostly form a closed ring: each edge ends where the
//! next one starts. So a corner stores an edge's start, its length and what
//! lies across it (32 B), and the edge's end is the next corner's start.
//! Where an edge does not end where the next one starts (a tiny edge was
//! dropped between them, or a bridge of a non-convex domain was cut out),
//! a *gap* corner holds the end. Reading the edges back gives exactly the
//! values that were written, bit for bit (a gap is inserted unless the two
//! points have the same bits), so every sum over them is the same as over
//! the list of 48-byte edges this replaces (16 B less an edge).

use super::vec2::Vec2;
use super::{Edge, Neighbor};
use serde::{Deserialize, Serialize};

const CELL: u32 = 0;
const WALL: u32 = 1;
const GAP: u32 = 2;

/// One stored corner (32 B): the start of an edge, or a gap's point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Corner {
    /// Start point of the edge (µm); for a gap, the end of the edge before.
    pub(crate) a: Vec2,
    /// Length of the edge (µm); 0 for a gap.
    pub(crate) length: f64,
    kind: u32,
    index: u32,
}

impl Corner {
    #[inline]
    fn edge(neighbor: Neighbor, a: Vec2, length: f64) -> Corner {
        let (kind, index) = match neighbor {
            Neighbor::Cell(id) => (CELL, id),
            Neighbor::Wall(k) => (WALL, k),
        };
        Corner {
            a,
            length,
            kind,
            index,
        }
    }

    #[inline]
    pub(crate) fn gap(p: Vec2) -> Corner {
        Corner {
            a: p,
            length: 0.0,
            kind: GAP,
            index: 0,
        }
    }

    /// The start of an edge shared with cell `id`.
    #[inline]
    pub(crate) fn cell(id: u32, a: Vec2, length: f64) -> Corner {
        Corner {
            a,
            length,
            kind: CELL,
            index: id,
        }
    }

    /// Whether the edge starting here is shared with cell `id`.
    #[inline]
    pub(crate) fn is_cell(&self, id: u32) -> bool {
        self.kind == CELL && self.index == id
    }

    /// Whether the edge starting here is shared with a cell (not a wall, not a gap).
    #[inline]
    pub(crate) fn is_cell_edge(&self) -> bool {
        self.kind == CELL
    }

    /// Whether this corner is a gap (the end of the edge before it), not an edge.
    #[inline]
    pub(crate) fn is_gap(&self) -> bool {
        self.kind == GAP
    }

    /// What lies across the edge starting here (`None` for a gap).
    #[inline]
    pub(crate) fn neighbor(&self) -> Option<Neighbor> {
        match self.kind {
            CELL => Some(Neighbor::Cell(self.index)),
            WALL => Some(Neighbor::Wall(self.index)),
            _ => None,
        }
    }
}

/// Whether two points have the same bits (so a ring may share them).
#[inline]
pub(crate) fn same_bits(p: Vec2, q: Vec2) -> bool {
    p.x.to_bits() == q.x.to_bits() && p.y.to_bits() == q.y.to_bits()
}

/// The clipped Voronoi polygon of one cell.
///
/// The edges are read with [`edges`](Self::edges) (counter-clockwise, no
/// zero-length edges) and counted with [`edge_count`](Self::edge_count);
/// they are stored as a compact ring (see the module documentation).
/// Serialises as `{area, perimeter, edges: [Edge]}`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(from = "Wire", into = "Wire")]
pub struct CellGeometry {
    /// Area (µm²).
    pub area: f64,
    /// Perimeter (µm): the sum of the edge lengths, walls included.
    pub perimeter: f64,
    ring: Vec<Corner>,
}

impl PartialEq for CellGeometry {
    /// Same area, perimeter and edges (as [`Edge`]'s `==` compares them).
    fn eq(&self, other: &CellGeometry) -> bool {
        self.area == other.area
            && self.perimeter == other.perimeter
            && self.edge_count() == other.edge_count()
            && self.edges().zip(other.edges()).all(|(a, b)| a == b)
    }
}

impl CellGeometry {
    /// A polygon with the given area (µm²), perimeter (µm) and edges
    /// (counter-clockwise).
    pub fn from_edges(area: f64, perimeter: f64, edges: impl IntoIterator<Item = Edge>) -> CellGeometry {
        let mut g = CellGeometry {
            area,
            perimeter,
            ring: Vec::new(),
        };
        let mut w = g.writer();
        for e in edges {
            w.push(e);
        }
        w.finish();
        g
    }

    /// The boundary edges in counter-clockwise order.
    #[inline]
    pub fn edges(&self) -> Edges<'_> {
        Edges {
            ring: &self.ring,
            k: 0,
        }
    }

    /// What lies across each edge and the edge's length (µm), in the order
    /// of [`edges`](Self::edges): the edges without their end points, read
    /// straight from the corners (the energy terms' loop).
    #[inline]
    pub fn sides(&self) -> impl Iterator<Item = (Neighbor, f64)> + '_ {
        self.ring
            .iter()
            .filter_map(|c| c.neighbor().map(|n| (n, c.length)))
    }

    /// The number of edges.
    #[inline]
    pub fn edge_count(&self) -> usize {
        self.ring.iter().filter(|c| !c.is_gap()).count()
    }

    /// Whether any edge of the cell lies on the domain boundary.
    pub fn touches_wall(&self) -> bool {
        self.ring.iter().any(|c| c.kind == WALL)
    }

    /// The stored corners.
    #[inline]
    pub(crate) fn corners(&self) -> &[Corner] {
        &self.ring
    }

    /// The stored corners, to patch in place (points and lengths only).
    #[inline]
    pub(crate) fn corners_mut(&mut self) -> &mut [Corner] {
        &mut self.ring
    }

    /// The stored corners, emptied, to be written in the writer's encoding
    /// by a caller that knows where its edges meet (the kinetic backend's `cell::direct`).
    #[inline]
    pub(crate) fn ring_mut(&mut self) -> &mut Vec<Corner> {
        self.ring.clear();
        &mut self.ring
    }

    /// Starts writing the edges afresh (area and perimeter are left alone).
    #[inline]
    pub(crate) fn writer(&mut self) -> RingWriter<'_> {
        self.ring.clear();
        RingWriter {
            ring: &mut self.ring,
            open: None,
        }
    }

    /// Copies `from` into `self`, reusing `self`'s buffer.
    #[inline]
    pub(crate) fn copy_from(&mut self, from: &CellGeometry) {
        self.area = from.area;
        self.perimeter = from.perimeter;
        self.ring.clear();
        self.ring.extend_from_slice(&from.ring);
    }

    /// Copies `from` into `self` in one allocation of its exact size.
    #[inline]
    pub(crate) fn copy_exact(&mut self, from: &CellGeometry) {
        self.ring.clear();
        self.ring.reserve_exact(from.ring.len());
        self.copy_from(from);
    }

    /// Keeps the buffer within two corners of the ring.
    #[inline]
    pub(crate) fn trim(&mut self) {
        if self.ring.capacity() > self.ring.len() + 2 {
            self.ring.shrink_to(self.ring.len() + 1);
        }
    }
}

/// Appends edges to a [`CellGeometry`]'s ring, a gap corner wherever an
/// edge does not start where the one before ended.
/// [`finish`](Self::finish) closes the ring.
pub(crate) struct RingWriter<'a> {
    ring: &'a mut Vec<Corner>,
    /// The end of the last edge written.
    open: Option<Vec2>,
}

impl RingWriter<'_> {
    /// Appends an edge, growing the buffer by one corner at a time, not by
    /// doubling (a cell keeps its buffer).
    #[inline]
    pub(crate) fn push(&mut self, e: Edge) {
        if let Some(b) = self.open {
            if !same_bits(b, e.a) {
                self.push_corner(Corner::gap(b));
            }
        }
        self.push_corner(Corner::edge(e.neighbor, e.a, e.length));
        self.open = Some(e.b);
    }

    /// Reserves room for `n` more corners.
    #[inline]
    pub(crate) fn reserve(&mut self, n: usize) {
        self.ring.reserve(n);
    }

    #[inline]
    fn push_corner(&mut self, c: Corner) {
        if self.ring.len() == self.ring.capacity() {
            self.ring.reserve_exact(1);
        }
        self.ring.push(c);
    }

    /// Closes the ring: a gap at the end unless the last edge ends where
    /// the first starts.
    #[inline]
    pub(crate) fn finish(mut self) {
        if let (Some(b), Some(first)) = (self.open, self.ring.first()) {
            if !same_bits(b, first.a) {
                self.push_corner(Corner::gap(b));
            }
        }
    }
}

/// The edges of a [`CellGeometry`], counter-clockwise.
#[derive(Clone, Debug)]
pub struct Edges<'a> {
    ring: &'a [Corner],
    k: usize,
}

impl Iterator for Edges<'_> {
    type Item = Edge;

    #[inline]
    fn next(&mut self) -> Option<Edge> {
        let n = self.ring.len();
        while self.k < n {
            let k = self.k;
            self.k += 1;
            let c = &self.ring[k];
            if let Some(neighbor) = c.neighbor() {
                let b = self.ring[if k + 1 == n { 0 } else { k + 1 }].a;
                return Some(Edge {
                    neighbor,
                    a: c.a,
                    b,
                    length: c.length,
                });
            }
        }
        None
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (0, Some(self.ring.len() - self.k.min(self.ring.len())))
    }
}

/// The serialised form: the edges as a list (the form before the ring).
#[derive(Serialize, Deserialize)]
#[serde(rename = "CellGeometry")]
struct Wire {
    area: f64,
    perimeter: f64,
    edges: Vec<Edge>,
}

impl From<Wire> for CellGeometry {
    fn from(w: Wire) -> CellGeometry {
        CellGeometry::from_edges(w.area, w.perimeter, w.edges)
    }
}

impl From<CellGeometry> for Wire {
    fn from(g: CellGeometry) -> Wire {
        Wire {
            area: g.area,
            perimeter: g.perimeter,
            edges: g.edges().collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(neighbor: Neighbor, a: (f64, f64), b: (f64, f64)) -> Edge {
        let (a, b) = (Vec2::new(a.0, a.1), Vec2::new(b.0, b.1));
        Edge {
            neighbor,
            a,
            b,
            length: (b - a).norm2().sqrt(),
        }
    }

    /// Closed rings, open ones (a dropped edge, an open end), signed zeros
    /// and a single edge read back as written, bit for bit; a closed ring
    /// stores one corner per edge.
    #[test]
    fn edges_read_back_bit_for_bit() {
        let c = Neighbor::Cell;
        let closed = vec![
            e(c(1), (0.0, 0.0), (1.0, 0.0)),
            e(Neighbor::Wall(2), (1.0, 0.0), (1.0, 1.0)),
            e(c(3), (1.0, 1.0), (0.0, 0.0)),
        ];
        let dropped = vec![
            e(c(1), (0.0, 0.0), (1.0, 0.0)),
            e(c(2), (1.0, 1e-13), (1.0, 1.0)),
            e(c(3), (1.0, 1.0), (0.0, 0.0)),
        ];
        let open_end = vec![e(c(1), (0.0, 0.0), (1.0, 0.0)), e(c(2), (1.0, 0.0), (0.5, 1.0))];
        let zeros = vec![
            e(c(1), (0.0, 0.0), (-0.0, 1.0)),
            e(c(2), (0.0, 1.0), (1.0, 1.0)),
            e(c(3), (1.0, 1.0), (0.0, -0.0)),
        ];
        let single = vec![e(c(7), (0.0, 0.0), (1.0, 0.0))];
        for (edges, corners) in [(closed, 3), (dropped, 4), (open_end, 3), (zeros, 5), (single, 2)] {
            let g = CellGeometry::from_edges(1.0, 2.0, edges.iter().copied());
            assert_eq!(g.corners().len(), corners, "{edges:?}");
            assert_eq!(g.edge_count(), edges.len());
            let back: Vec<Edge> = g.edges().collect();
            let bits = |v: &[Edge]| -> Vec<[u64; 5]> {
                v.iter()
                    .map(|e| {
                        [
                            e.a.x.to_bits(),
                            e.a.y.to_bits(),
                            e.b.x.to_bits(),
                            e.b.y.to_bits(),
                            e.length.to_bits(),
                        ]
                    })
                    .collect()
            };
            assert_eq!(bits(&back), bits(&edges));
            assert_eq!(
                back.iter().map(|e| e.neighbor).collect::<Vec<_>>(),
                edges.iter().map(|e| e.neighbor).collect::<Vec<_>>()
            );
            assert_eq!(
                g.touches_wall(),
                edges.iter().any(|e| matches!(e.neighbor, Neighbor::Wall(_)))
            );
        }
        assert_eq!(CellGeometry::default().edges().count(), 0);
        assert_eq!(std::mem::size_of::<Corner>(), 32);
    }

    /// The serialised form is the list of edges, as before the ring.
    #[test]
    fn serialises_as_a_list_of_edges() {
        let g = CellGeometry::from_edges(
            0.5,
            3.0,
            [
                e(Neighbor::Cell(1), (0.0, 0.0), (1.0, 0.0)),
                e(Neighbor::Wall(0), (1.0, 0.0), (0.0, 1.0)),
            ],
        );
        let json = serde_json::to_string(&g).unwrap();
        assert_eq!(
            json,
            r#"{"area":0.5,"perimeter":3.0,"edges":[{"neighbor":{"Cell":1},"a":{"x":0.0,"y":0.0},"b":{"x":1.0,"y":0.0},"length":1.0},{"neighbor":{"Wall":0},"a":{"x":1.0,"y":0.0},"b":{"x":0.0,"y":1.0},"length":1.4142135623730951}]}"#
        );
        let back: CellGeometry = serde_json::from_str(&json).unwrap();
        assert_eq!(back, g);
    }
}
