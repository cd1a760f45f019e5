//! Exact geometric predicates: Shewchuk's floating-point filters inline
//! (they decide almost every call), his adaptive exact arithmetic from the
//! `robust` crate for the rest. The signs are exact; the values are
//! `robust`'s.

use crate::geometry::Vec2;
use robust::Coord;

#[inline(always)]
fn co(p: Vec2) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

/// Shewchuk's `ccwerrboundA`, as `robust` computes it.
const CCW_ERRBOUND_A: f64 = 3.330_669_062_177_372_2e-16;
/// Shewchuk's `iccerrboundA`, `(10 + 96ε)ε` with `ε = 2⁻⁵³`.
const ICC_ERRBOUND_A: f64 = (10.0 + 96.0 * f64::EPSILON / 2.0) * f64::EPSILON / 2.0;

/// Positive if `(a, b, c)` is counter-clockwise, negative if clockwise,
/// zero if collinear (exactly).
///
/// ```math
/// \operatorname{orient}(a, b, c) = (a - c) \times (b - c)
/// ```
#[inline(always)]
pub(crate) fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    let detleft = (a.x - c.x) * (b.y - c.y);
    let detright = (a.y - c.y) * (b.x - c.x);
    let det = detleft - detright;
    let errbound = CCW_ERRBOUND_A * (detleft + detright).abs();
    if det >= errbound || -det >= errbound {
        det
    } else {
        robust::orient2d(co(a), co(b), co(c))
    }
}

/// Positive if `d` lies strictly inside the circle through the
/// counter-clockwise `(a, b, c)`, negative if strictly outside, zero if the
/// four are cocircular (exactly).
///
/// ```math
/// \operatorname{incircle}(a, b, c, d) = \begin{vmatrix}
///   a_x - d_x & a_y - d_y & |a - d|^2 \\
///   b_x - d_x & b_y - d_y & |b - d|^2 \\
///   c_x - d_x & c_y - d_y & |c - d|^2 \end{vmatrix}
/// ```
#[inline(always)]
pub(crate) fn incircle(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    let (det, permanent) = incircle_terms(a, b, c, d);
    let errbound = ICC_ERRBOUND_A * permanent;
    if det > errbound || -det > errbound {
        det
    } else {
        robust::incircle(co(a), co(b), co(c), co(d))
    }
}

/// The floating-point in-circle determinant of [`incircle`] and its
/// permanent (the sum of the absolute values of its terms), from which
/// Shewchuk's filters bound the rounding error.
#[inline(always)]
pub(crate) fn incircle_terms(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> (f64, f64) {
    let (adx, ady) = (a.x - d.x, a.y - d.y);
    let (bdx, bdy) = (b.x - d.x, b.y - d.y);
    let (cdx, cdy) = (c.x - d.x, c.y - d.y);
    let (bdxcdy, cdxbdy) = (bdx * cdy, cdx * bdy);
    let (cdxady, adxcdy) = (cdx * ady, adx * cdy);
    let (adxbdy, bdxady) = (adx * bdy, bdx * ady);
    let alift = adx * adx + ady * ady;
    let blift = bdx * bdx + bdy * bdy;
    let clift = cdx * cdx + cdy * cdy;
    let det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * alift
        + (cdxady.abs() + adxcdy.abs()) * blift
        + (adxbdy.abs() + bdxady.abs()) * clift;
    (det, permanent)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The filters agree with the exact predicates on nearly degenerate
    /// input (points a few ulps off a line or circle) and on easy input.
    #[test]
    fn filters_agree_with_the_exact_predicates() {
        let sign = |x: f64| (x > 0.0) as i32 - (x < 0.0) as i32;
        let c = |p: Vec2| Coord { x: p.x, y: p.y };
        let mut x = 0.3_f64;
        for k in 0..2000 {
            x = (x * 3.7 + 0.1).fract();
            let eps = f64::EPSILON * (k % 7) as f64 * if k % 2 == 0 { 1.0 } else { -1.0 };
            let a = Vec2::new(0.1 + x, 0.2);
            let b = Vec2::new(12.3, 7.1 + x);
            let t = 0.37 + 0.2 * x;
            let on = a + (b - a) * t + Vec2::new(eps, -eps);
            assert_eq!(sign(orient(a, b, on)), sign(robust::orient2d(c(a), c(b), c(on))));
            let (r, th) = (5.0, std::f64::consts::TAU * x);
            let p = |u: f64| Vec2::new(1.0 + r * u.cos(), 2.0 + r * u.sin());
            let (pa, pb, pc) = (p(0.1), p(2.0), p(4.0));
            let pd = p(th) * (1.0 + eps);
            assert_eq!(
                sign(incircle(pa, pb, pc, pd)),
                sign(robust::incircle(c(pa), c(pb), c(pc), c(pd)))
            );
        }
    }
}
