//! What a change to a tessellation can go wrong with, and how its moves went:
//! the types every backend and the facade share (a leaf: it imports no
//! backend, so the backends and the facade import it without a circle).

use super::polygon::Polygon;
use super::vec2::Vec2;
use super::{CellGeometry, CellId};

/// How [`Tessellation::propose_move`](super::Tessellation::propose_move) went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Proposal {
    /// Nothing changed; [`Tessellation::preview`](super::Tessellation::preview)
    /// holds the new polygons and
    /// [`Tessellation::apply_preview`](super::Tessellation::apply_preview)
    /// writes them.
    Previewed,
    /// The move was made as `move_cells` makes it: a transaction is open
    /// (commit or revert it).
    Moved,
}

/// The new polygons of a previewed move, ascending by id
/// ([`Tessellation::preview`](super::Tessellation::preview)): the polygons
/// stay where they were computed, and a short list of (id, index) pairs,
/// sorted, gives the order (cheaper than moving the polygons themselves).
#[derive(Clone, Debug)]
pub struct PreviewCells<'a> {
    cells: &'a [(CellId, CellGeometry)],
    order: std::slice::Iter<'a, (CellId, u32)>,
}

impl<'a> PreviewCells<'a> {
    /// The polygons `cells`, read in the order `order` (indices into `cells`).
    pub(crate) fn new(cells: &'a [(CellId, CellGeometry)], order: &'a [(CellId, u32)]) -> PreviewCells<'a> {
        PreviewCells {
            cells,
            order: order.iter(),
        }
    }

    /// No polygons (no preview is held).
    pub(crate) fn none() -> PreviewCells<'static> {
        PreviewCells {
            cells: &[],
            order: [].iter(),
        }
    }
}

impl<'a> Iterator for PreviewCells<'a> {
    type Item = (CellId, &'a CellGeometry);

    #[inline]
    fn next(&mut self) -> Option<(CellId, &'a CellGeometry)> {
        let &(id, k) = self.order.next()?;
        Some((id, &self.cells[k as usize].1))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.order.size_hint()
    }
}

impl ExactSizeIterator for PreviewCells<'_> {}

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

/// How the moves of a kinetic tessellation went (diagnostics, not saved).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct KineticCounts {
    /// Moves that kept the star valid and Delaunay (no flip).
    pub in_place: u64,
    /// Moves that stayed in the star's kernel and needed Lawson flips.
    pub flipped: u64,
    /// Moves that left the kernel: removal and re-insertion.
    pub reinserted: u64,
    /// Edge flips made (by moves, insertions and removals).
    pub flips: u64,
    /// Times the mesh was rebuilt from scratch because the exact predicates
    /// could not be relied on (coordinates beyond their range; never seen).
    pub rebuilds: u64,
}

/// The checks every backend makes of its initial generators, in this
/// order: each position finite and inside the closed domain, then no id
/// twice.
pub(super) fn check_generators(domain: &Polygon, generators: &[(CellId, Vec2)]) -> Result<(), MoveError> {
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
    match by_id.windows(2).find(|w| w[0] == w[1]) {
        Some(w) => Err(MoveError::DuplicateId { id: w[0] }),
        None => Ok(()),
    }
}
