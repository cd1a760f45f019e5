//! The Sobol low-discrepancy sequence (Joe & Kuo's direction numbers,
//! `new-joe-kuo-6.21201`, first dimensions), unscrambled, in Gray-code order,
//! starting from the origin like `scipy.stats.qmc.Sobol(scramble=False)`;
//! [`shifted`] adds a seeded random digital shift (each coordinate's bits
//! XOR-ed with one random word per dimension), which keeps every net
//! property of the sequence.
//!
//! ```math
//! x_{n,j} = (g_1 v_{1,j}) ⊕ (g_2 v_{2,j}) ⊕ … ,   g = n ⊕ (n >> 1) (Gray code)
//! v_{k,j} = m_{k,j} / 2^k,   m_{k,j} = 2 a_1 m_{k-1,j} ⊕ 2² a_2 m_{k-2,j} ⊕ … ⊕ 2^s m_{k-s,j} ⊕ m_{k-s,j}
//! ```

/// Dimensions this table supports.
pub const MAX_DIMENSIONS: usize = 16;

/// Bits of each coordinate.
const BITS: usize = 32;

/// `(s, a, m_1 … m_s)` of dimensions 2 … 16 (dimension 1 is van der Corput's).
const JOE_KUO: [(u32, u32, &[u32]); MAX_DIMENSIONS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
];

/// The direction numbers `v_{k,j} · 2^32` of dimension `j` (0-based).
fn directions(j: usize) -> [u32; BITS] {
    let mut v = [0u32; BITS];
    if j == 0 {
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1 << (BITS - 1 - k);
        }
        return v;
    }
    let (s, a, m0) = JOE_KUO[j - 1];
    let s = s as usize;
    let mut m = [0u32; BITS];
    m[..s].copy_from_slice(m0);
    for k in s..BITS {
        let mut x = m[k - s] ^ (m[k - s] << s);
        for i in 1..s {
            if (a >> (s - 1 - i)) & 1 == 1 {
                x ^= m[k - i] << i;
            }
        }
        m[k] = x;
    }
    for (k, (vk, mk)) in v.iter_mut().zip(m).enumerate() {
        *vk = mk << (BITS - 1 - k);
    }
    v
}

/// The first `n` points of the `dims`-dimensional Sobol sequence in [0, 1)^dims
/// (`dims` ≤ [`MAX_DIMENSIONS`]).
pub fn sobol(n: usize, dims: usize) -> Vec<Vec<f64>> {
    let dirs: Vec<[u32; BITS]> = (0..dims.min(MAX_DIMENSIONS)).map(directions).collect();
    let mut x = vec![0u32; dirs.len()];
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        out.push(x.iter().map(|&xi| f64::from(xi) / 4_294_967_296.0).collect());
        // Gray-code step: flip the direction of the lowest zero bit of i.
        let c = (!i).trailing_zeros() as usize;
        if c < BITS {
            for (xj, d) in x.iter_mut().zip(&dirs) {
                *xj ^= d[c];
            }
        }
    }
    out
}

/// [`sobol`] with a random digital shift drawn with `seed`: point `i`,
/// coordinate `j` is `x_{i,j} ⊕ s_j` with one uniform 32-bit word `s_j` per
/// dimension.
pub fn shifted(n: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let shift: Vec<u32> = (0..dims).map(|_| rng.random()).collect();
    sobol(n, dims)
        .into_iter()
        .map(|p| {
            p.iter()
                .zip(&shift)
                .map(|(&x, &s)| f64::from(((x * 4_294_967_296.0) as u32) ^ s) / 4_294_967_296.0)
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_points_are_the_published_sequence() {
        // The unscrambled sequence as published (Joe & Kuo 2008; the same
        // numbers as scipy.stats.qmc.Sobol(d=3, scramble=False)).
        let expected = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25],
            [0.25, 0.75, 0.75],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
            [0.625, 0.125, 0.875],
            [0.125, 0.625, 0.375],
        ];
        let got = sobol(8, 3);
        for (g, e) in got.iter().zip(&expected) {
            assert_eq!(g.as_slice(), e.as_slice());
        }
    }

    #[test]
    fn the_last_dimensions_are_the_published_ones() {
        // Dimensions 13 to 16 of scipy.stats.qmc.Sobol(d=16, scramble=False)
        // (scipy 1.17.1), points 1 to 15.
        let expected = [
            [0.5, 0.5, 0.5, 0.5],
            [0.25, 0.25, 0.75, 0.25],
            [0.75, 0.75, 0.25, 0.75],
            [0.375, 0.625, 0.375, 0.875],
            [0.875, 0.125, 0.875, 0.375],
            [0.125, 0.875, 0.625, 0.625],
            [0.625, 0.375, 0.125, 0.125],
            [0.9375, 0.9375, 0.8125, 0.9375],
            [0.4375, 0.4375, 0.3125, 0.4375],
            [0.6875, 0.6875, 0.0625, 0.6875],
            [0.1875, 0.1875, 0.5625, 0.1875],
            [0.5625, 0.3125, 0.6875, 0.0625],
            [0.0625, 0.8125, 0.1875, 0.5625],
            [0.8125, 0.0625, 0.4375, 0.3125],
            [0.3125, 0.5625, 0.9375, 0.8125],
        ];
        let got = sobol(16, MAX_DIMENSIONS);
        for (g, e) in got[1..].iter().zip(&expected) {
            assert_eq!(&g[12..16], e.as_slice());
        }
    }

    #[test]
    fn a_shift_is_seeded_and_keeps_the_nets() {
        let a = shifted(64, 3, 7);
        assert_eq!(a, shifted(64, 3, 7));
        assert_ne!(a, shifted(64, 3, 8));
        assert_ne!(a, sobol(64, 3));
        for j in 0..3 {
            let mut seen = [false; 64];
            for p in &a {
                let k = (p[j] * 64.0) as usize;
                assert!(!seen[k], "dimension {j}: two points in cell {k}");
                seen[k] = true;
            }
        }
    }

    #[test]
    fn every_dimension_is_a_net_each_dyadic_interval_holds_one_point() {
        // A (0, m, 1)-net in every one-dimensional projection: 2^m points put
        // exactly one point in each interval [k/2^m, (k+1)/2^m).
        let pts = sobol(64, MAX_DIMENSIONS);
        for j in 0..MAX_DIMENSIONS {
            let mut seen = [false; 64];
            for p in &pts {
                let k = (p[j] * 64.0) as usize;
                assert!(!seen[k], "dimension {j}: two points in cell {k}");
                seen[k] = true;
            }
        }
    }
}
