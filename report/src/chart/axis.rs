//! Axes: the data range of an axis (linear or logarithmic), its round
//! ticks and their labels, and the short number format every chart and
//! report table uses.

/// A number with about `sig` significant digits, deterministic and short
/// (`1.23e-5` style outside 1e-3 … 1e6). Non-finite values print as `NaN`/`inf`.
pub fn fmt_sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let e = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&e) {
        return format!("{:.*e}", sig.saturating_sub(1), v);
    }
    let decimals = (sig as i32 - 1 - e).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// One axis: data range, scale and ticks.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Axis {
    pub(crate) log: bool,
    /// Range in scale units (log10 of the data for a log axis).
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

impl Axis {
    /// Position on the scale (log10 of `v` on a log axis); `None` if not drawable.
    pub(crate) fn scale(&self, v: f64) -> Option<f64> {
        if !v.is_finite() || (self.log && v <= 0.0) {
            return None;
        }
        Some(if self.log { v.log10() } else { v })
    }

    /// Fraction 0..1 along the axis.
    pub(crate) fn frac(&self, v: f64) -> Option<f64> {
        let s = self.scale(v)?;
        Some((s - self.lo) / (self.hi - self.lo))
    }

    /// The axis over `values` (those it can draw), padded by 4 %.
    pub(crate) fn from_values(values: impl Iterator<Item = f64>, log: bool) -> Axis {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let probe = Axis {
            log,
            lo: 0.0,
            hi: 1.0,
        };
        for v in values {
            if let Some(s) = probe.scale(v) {
                lo = lo.min(s);
                hi = hi.max(s);
            }
        }
        if lo > hi {
            (lo, hi) = (0.0, 1.0);
        } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
            let pad = if log { 0.5 } else { (lo.abs() * 0.1).max(0.5) };
            (lo, hi) = (lo - pad, hi + pad);
        } else {
            let pad = 0.04 * (hi - lo);
            // A linear axis over non-negative data starts at 0 when that costs little.
            if !log && lo >= 0.0 && lo < 0.25 * (hi - lo) {
                lo = 0.0;
            } else {
                lo -= pad;
            }
            hi += pad;
        }
        Axis { log, lo, hi }
    }

    /// (scale position, label) of the ticks.
    pub(crate) fn ticks(&self) -> Vec<(f64, String)> {
        if self.log {
            let (a, b) = (self.lo.floor() as i64, self.hi.ceil() as i64);
            let decades: Vec<i64> = (a..=b)
                .filter(|&k| (k as f64) >= self.lo && (k as f64) <= self.hi)
                .collect();
            let mut out = Vec::new();
            let mults: &[f64] = if decades.len() >= 3 {
                &[1.0]
            } else {
                &[1.0, 2.0, 5.0]
            };
            for k in a..=b {
                for &m in mults {
                    let s = (m * 10f64.powi(k as i32)).log10();
                    if s >= self.lo - 1e-9 && s <= self.hi + 1e-9 {
                        out.push((s, fmt_sig(10f64.powf(s), 2)));
                    }
                }
            }
            if out.len() < 2 {
                // Less than a factor 2 of range: fall back to linear ticks of the data.
                let lin = Axis {
                    log: false,
                    lo: 10f64.powf(self.lo),
                    hi: 10f64.powf(self.hi),
                };
                return lin
                    .ticks()
                    .into_iter()
                    .filter(|(v, _)| *v > 0.0)
                    .map(|(v, l)| (v.log10(), l))
                    .collect();
            }
            return out;
        }
        let step = nice_step((self.hi - self.lo) / 5.0);
        let first = (self.lo / step).ceil() as i64;
        let last = (self.hi / step).floor() as i64;
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        (first..=last.min(first + 50))
            .map(|i| {
                let v = i as f64 * step;
                let v = if v == 0.0 { 0.0 } else { v }; // no "-0"
                let big = self.hi.abs().max(self.lo.abs()) >= 1e6;
                let label = if v != 0.0 && (big || step < 1e-3) {
                    // As many mantissa digits as the step needs: 5e6, 1.0e7, 1.5e7.
                    let e = v.abs().log10().floor() as i32;
                    let d = (e - step.log10().floor() as i32).max(0) as usize;
                    format!("{:.*e}", d, v)
                } else if v == 0.0 && (big || step < 1e-3) {
                    "0".to_string()
                } else {
                    format!("{v:.decimals$}")
                };
                (v, label)
            })
            .collect()
    }
}

/// 1, 2 or 5 times a power of ten, near `target` (axis ticks, scale bars).
pub fn nice_step(target: f64) -> f64 {
    if !(target.is_finite() && target > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(target.log10().floor());
    let m = target / p;
    let n = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    n * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_formatting_is_short_and_stable() {
        assert_eq!(fmt_sig(0.5312, 3), "0.531");
        assert_eq!(fmt_sig(125000.0, 3), "125000");
        assert_eq!(fmt_sig(2.0, 3), "2");
        assert_eq!(fmt_sig(1.0e-5, 2), "1.0e-5");
        assert_eq!(fmt_sig(-0.25, 2), "-0.25");
        assert_eq!(fmt_sig(f64::NAN, 3), "NaN");
        assert_eq!(fmt_sig(0.0, 3), "0");
    }

    #[test]
    fn linear_ticks_are_round_and_cover_the_range() {
        let a = Axis {
            log: false,
            lo: 0.0,
            hi: 10.0,
        };
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0", "2", "4", "6", "8", "10"]);
        let a = Axis {
            log: false,
            lo: 0.87,
            hi: 1.13,
        };
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0.90", "0.95", "1.00", "1.05", "1.10"]);
        let a = Axis::from_values([0.0, 5.8e-6].into_iter(), false);
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0", "1e-6", "2e-6", "3e-6", "4e-6", "5e-6", "6e-6"]);
        let a = Axis::from_values([0.0, 3.3e7].into_iter(), false);
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0", "5e6", "1.0e7", "1.5e7", "2.0e7", "2.5e7", "3.0e7"]);
    }

    #[test]
    fn log_ticks_are_decades_or_1_2_5() {
        let a = Axis::from_values([0.1, 1000.0].into_iter(), true);
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0.1", "1", "10", "100", "1000"]);
        let a = Axis::from_values([1.5, 8.0].into_iter(), true);
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["2", "5"]);
    }
}
