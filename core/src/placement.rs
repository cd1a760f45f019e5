//! Initial generator placement.

use crate::cell::{CellRecord, CellTypeId};
use crate::geometry::{CellId, Polygon, Vec2};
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
    sort_hilbert(&mut out, lo, hi);
    Ok(out)
}

/// Sorts points (inside the box `[lo, hi]`) by their index on a Hilbert curve
/// of order 16 over the box; stable, so equal indices keep their order.
pub fn sort_hilbert(points: &mut [Vec2], lo: Vec2, hi: Vec2) {
    sort_hilbert_by(points, lo, hi, |&p| p);
}

/// [`sort_hilbert`] for items with a position.
pub fn sort_hilbert_by<T: Copy>(items: &mut [T], lo: Vec2, hi: Vec2, pos: impl Fn(&T) -> Vec2) {
    const SIDE: f64 = 65_536.0;
    let w = (hi.x - lo.x).max(f64::MIN_POSITIVE);
    let h = (hi.y - lo.y).max(f64::MIN_POSITIVE);
    let cell =
        |v: f64, o: f64, s: f64| -> u32 { (((v - o) / s * SIDE) as i64).clamp(0, SIDE as i64 - 1) as u32 };
    let mut keyed: Vec<(u64, T)> = items
        .iter()
        .map(|it| {
            let p = pos(it);
            (hilbert_index(cell(p.x, lo.x, w), cell(p.y, lo.y, h)), *it)
        })
        .collect();
    keyed.sort_by_key(|&(k, _)| k);
    for (dst, (_, it)) in items.iter_mut().zip(keyed) {
        *dst = it;
    }
}

/// Index of the grid cell `(x, y)` (each in `0..2^16`) along the Hilbert curve.
fn hilbert_index(mut x: u32, mut y: u32) -> u64 {
    let n: u32 = 1 << 16;
    let mut d: u64 = 0;
    let mut s = n / 2;
    while s > 0 {
        let rx = u32::from(x & s > 0);
        let ry = u32::from(y & s > 0);
        d += u64::from(s) * u64::from(s) * u64::from((3 * rx) ^ ry);
        // Rotate the quadrant so the sub-curve is in standard orientation.
        if ry == 0 {
            if rx == 1 {
                x = n - 1 - x;
                y = n - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s /= 2;
    }
    d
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
    fn hilbert_index_is_a_bijection_on_a_small_grid() {
        // The order-16 curve restricted to the low 4×4 block visits it in one run
        // of 16 consecutive indices, each cell once.
        let mut seen: Vec<u64> = (0..4u32)
            .flat_map(|x| (0..4u32).map(move |y| hilbert_index(x, y)))
            .collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 16);
        assert_eq!(seen[15] - seen[0], 15);
    }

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
