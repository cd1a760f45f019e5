//! Geometry: points, simple polygons, half-plane clipping and the
//! incrementally updated, domain-clipped Voronoi tessellation.
//!
//! Units: every length is in µm, every area in µm².

mod change;
mod clip;
mod hilbert;
mod kinetic;
mod polygon;
mod predicates;
mod ring;
mod spade_tess;
mod tessellation;
mod vec2;

pub use change::{KineticCounts, MoveCounts, MoveError, PreviewCells, Proposal};
pub use clip::{clip_cell, BRIDGE_TOL, EDGE_TOL};
pub use hilbert::{sort_hilbert, sort_hilbert_by};
pub use polygon::{Polygon, PolygonError, BOUNDARY_TOL};
pub use ring::{CellGeometry, Edges};
pub use tessellation::{Tessellation, TessellationKind};
pub use vec2::Vec2;

use serde::{Deserialize, Serialize};

/// Stable identifier of a cell (and of its generator). Never reused within a run.
pub type CellId = u32;

/// What lies across a cell edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Neighbor {
    /// Another cell.
    Cell(CellId),
    /// The domain boundary; the index is the domain polygon edge
    /// (edge `k` runs from vertex `k` to vertex `k + 1`).
    Wall(u32),
}

/// One straight edge of a clipped Voronoi cell, in counter-clockwise order.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// What lies across the edge.
    pub neighbor: Neighbor,
    /// Start point (µm).
    pub a: Vec2,
    /// End point (µm).
    pub b: Vec2,
    /// Length |b − a| (µm).
    pub length: f64,
}
