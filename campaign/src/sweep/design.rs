//! The points of a design: the full grid of the parameters' value lists, or
//! a sample of the unit cube — a seeded Latin hypercube or the Sobol
//! sequence — mapped onto the parameters' ranges.
//!
//! ```math
//! Latin hypercube: u_{i,j} = (π_j(i) + U_{i,j}) / n,  π_j a uniform permutation of 0…n−1, U ~ U[0, 1)
//! Linear range:    x = from + u (to − from)
//! Log range:       x = from · (to / from)^u
//! Grid (count c):  x_k = from + k (to − from) / (c − 1)  (log: from · (to/from)^{k/(c−1)}),  x_{c−1} = to
//! ```

use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `count` values evenly spaced from `from` to `to`, both ends exact
/// (`log`: evenly spaced in log).
pub fn spaced(from: f64, to: f64, count: u64, log: bool) -> Vec<f64> {
    let c = count as usize;
    (0..c)
        .map(|k| {
            if k + 1 == c && c > 1 {
                to
            } else if c == 1 {
                from
            } else {
                map_unit(from, to, k as f64 / (c - 1) as f64, log)
            }
        })
        .collect()
}

/// `u` in [0, 1] onto the range.
pub fn map_unit(from: f64, to: f64, u: f64, log: bool) -> f64 {
    if log {
        from * (to / from).powf(u)
    } else {
        from + u * (to - from)
    }
}

/// Every combination of the lists' indices, the first list varying slowest.
pub fn grid(sizes: &[usize]) -> Vec<Vec<usize>> {
    let total: usize = sizes.iter().product();
    (0..total)
        .map(|mut i| {
            let mut idx = vec![0; sizes.len()];
            for (j, &n) in sizes.iter().enumerate().rev() {
                idx[j] = i % n;
                i /= n;
            }
            idx
        })
        .collect()
}

/// `n` points of a Latin hypercube in [0, 1)^dims, drawn with `seed`.
pub fn latin_hypercube(n: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = vec![vec![0.0; dims]; n];
    // Column by column: one permutation per dimension, the RNG's order.
    #[allow(clippy::needless_range_loop)]
    for j in 0..dims {
        let mut perm: Vec<usize> = (0..n).collect();
        perm.shuffle(&mut rng);
        for (i, p) in perm.into_iter().enumerate() {
            let jitter: f64 = rng.random();
            out[i][j] = (p as f64 + jitter) / n as f64;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spaced_values_hit_both_ends() {
        let s = spaced(0.1, 0.7, 4, false);
        assert_eq!((s[0], s[3]), (0.1, 0.7), "both ends exact");
        for (x, want) in s.iter().zip([0.1, 0.3, 0.5, 0.7]) {
            assert!((x - want).abs() < 1e-15, "{s:?}");
        }
        let l = spaced(1e-3, 1e-1, 3, true);
        assert_eq!((l[0], l[2]), (1e-3, 1e-1));
        assert!((l[1] - 1e-2).abs() < 1e-15);
        assert_eq!(spaced(2.0, 5.0, 1, false), vec![2.0]);
    }

    #[test]
    fn grid_varies_the_first_list_slowest() {
        assert_eq!(
            grid(&[2, 3]),
            vec![
                vec![0, 0],
                vec![0, 1],
                vec![0, 2],
                vec![1, 0],
                vec![1, 1],
                vec![1, 2]
            ]
        );
    }

    #[test]
    fn latin_hypercube_has_one_point_per_stratum_and_is_seeded() {
        let n = 10;
        let pts = latin_hypercube(n, 3, 7);
        for j in 0..3 {
            let mut strata: Vec<usize> = pts.iter().map(|p| (p[j] * n as f64) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
        assert_eq!(pts, latin_hypercube(n, 3, 7));
        assert_ne!(pts, latin_hypercube(n, 3, 8));
    }
}
