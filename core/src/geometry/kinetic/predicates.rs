//! Exact geometric predicates (Shewchuk's adaptive arithmetic, from the
//! `robust` crate): a floating-point filter decides almost every call, the
//! exact expansion the rest.

use crate::geometry::Vec2;
use robust::Coord;

#[inline(always)]
fn co(p: Vec2) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

/// Positive if `(a, b, c)` is counter-clockwise, negative if clockwise,
/// zero if collinear (exactly).
///
/// ```math
/// \operatorname{orient}(a, b, c) = (a - c) \times (b - c)
/// ```
#[inline]
pub(crate) fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    robust::orient2d(co(a), co(b), co(c))
}

/// Positive if `d` lies strictly inside the circle through the
/// counter-clockwise `(a, b, c)`, negative if strictly outside, zero if the
/// four are cocircular (exactly).
#[inline]
pub(crate) fn incircle(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    robust::incircle(co(a), co(b), co(c), co(d))
}
