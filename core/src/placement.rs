//! Initial generator placement.

use crate::cell::{CellRecord, CellTypeId};
use crate::geometry::{CellId, Polygon, Vec2};
use crate::SimRng;
use rand::RngExt;

pub use crate::geometry::sort_hilbert;

/// Errors placing generators.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlacementError {
    /// Rejection sampling found too few points inside the domain.
    #[error("could place only {placed} of {wanted} cells inside the domain")]
    DomainTooThin {
        /// Cells placed.
        placed: usize,
        /// Cells asked for.
        wanted: usize,
    },
}

/// `n` generators uniformly at random inside `domain` (rejection sampling in
/// the bounding box; exact duplicates are redrawn).
///
/// The points are returned sorted along a Hilbert curve over the bounding box
/// (ties in the curve index keep drawing order), so that consecutive indices
/// (and the cell ids callers assign from them) are spatial neighbours. This
/// keeps every id-indexed array cache-friendly during the simulation; it does
/// not change the set of points or the random numbers consumed.
pub fn uniform_random(domain: &Polygon, n: usize, rng: &mut SimRng) -> Result<Vec<Vec2>, PlacementError> {
    let (lo, hi) = domain.bounding_box();
    let mut out = Vec::with_capacity(n);
    let mut seen = std::collections::BTreeSet::new();
    let mut tries = 0usize;
    let max_tries = 1000 * n + 1000;
    while out.len() < n {
        tries += 1;
        if tries > max_tries {
            return Err(PlacementError::DomainTooThin {
                placed: out.len(),
                wanted: n,
            });
        }
        let p = Vec2::new(
            lo.x + (hi.x - lo.x) * rng.random::<f64>(),
            lo.y + (hi.y - lo.y) * rng.random::<f64>(),
        );
        if domain.contains(p) && seen.insert((p.x.to_bits(), p.y.to_bits())) {
            out.push(p);
        }
    }
    crate::geometry::sort_hilbert(&mut out, lo, hi);
    Ok(out)
}

/// Initial cells with ids `0..n`, all of `cell_type`, at `points` (no parent, born at 0).
pub fn initial_cells(points: Vec<Vec2>, cell_type: CellTypeId) -> Vec<(CellRecord, Vec2)> {
    points
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let record = CellRecord {
                id: i as CellId,
                cell_type,
                parent: None,
                birth: 0,
            };
            (record, p)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placement_is_sorted_and_spatially_coherent() {
        let d = Polygon::rectangle(0.0, 0.0, 100.0, 100.0).unwrap();
        let mut rng = crate::rng_from_seed(7);
        let pts = uniform_random(&d, 1000, &mut rng).unwrap();
        assert_eq!(pts.len(), 1000);
        let mean_step: f64 = pts.windows(2).map(|w| w[0].dist(w[1])).sum::<f64>() / 999.0;
        // Random order would give ≈ 52 µm; a Hilbert order gives a few µm.
        assert!(mean_step < 10.0, "{mean_step}");
    }
}
