//! Initial generator placement.

use crate::geometry::{Polygon, Vec2};
use crate::SimRng;
use rand::RngExt;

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
    Ok(out)
}
