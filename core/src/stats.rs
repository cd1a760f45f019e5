//! Small statistics helpers used by observers and reports.

/// Mean, standard deviation and (non-excess) kurtosis of a sample.
///
/// ```math
/// \bar x = \frac1n\sum x_i,\quad
/// \sigma^2 = \frac1n\sum (x_i-\bar x)^2,\quad
/// \kappa = \frac{\frac1n\sum (x_i-\bar x)^4}{\sigma^4}
/// ```
///
/// The kurtosis is the plain fourth standardised moment (3 for a normal
/// distribution), which is how the paper's 17.46, 5.31 and 3.46 read.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    /// Sample size.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Population standard deviation.
    pub sd: f64,
    /// Fourth standardised moment (NaN when `sd = 0` or `n = 0`).
    pub kurtosis: f64,
}

impl Moments {
    /// Moments of `xs`.
    pub fn of(xs: &[f64]) -> Moments {
        let n = xs.len();
        if n == 0 {
            return Moments {
                n,
                mean: f64::NAN,
                sd: f64::NAN,
                kurtosis: f64::NAN,
            };
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        let m2 = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let m4 = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n as f64;
        let kurtosis = if m2 > 0.0 { m4 / (m2 * m2) } else { f64::NAN };
        Moments {
            n,
            mean,
            sd: m2.sqrt(),
            kurtosis,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_point_distribution_has_kurtosis_one() {
        // A symmetric two-point distribution has m4 = σ⁴ exactly.
        let m = Moments::of(&[1.0, 3.0, 1.0, 3.0]);
        assert_eq!(m.mean, 2.0);
        assert_eq!(m.sd, 1.0);
        assert!((m.kurtosis - 1.0).abs() < 1e-15);
    }

    #[test]
    fn uniform_grid_kurtosis_is_nine_fifths() {
        // The continuous uniform distribution has kurtosis 9/5; a fine grid approaches it.
        let xs: Vec<f64> = (0..100_000).map(|i| i as f64 / 100_000.0).collect();
        assert!((Moments::of(&xs).kurtosis - 1.8).abs() < 1e-4);
    }
}
