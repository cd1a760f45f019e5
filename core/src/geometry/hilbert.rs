//! A Hilbert curve over a box: sorting points by it puts spatial neighbours
//! next to each other in memory.

use super::vec2::Vec2;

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
}
