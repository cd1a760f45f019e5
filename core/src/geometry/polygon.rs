//! Simple (not necessarily convex) polygons: the simulation domain.

use super::vec2::Vec2;
use serde::{Deserialize, Serialize};

/// Relative tolerance used by [`Polygon::contains`]: a point whose distance
/// from an edge is at most `BOUNDARY_TOL × L` (µm), with `L` the length of
/// the bounding-box diagonal, counts as lying on that edge.
pub const BOUNDARY_TOL: f64 = 1e-12;

/// Why a vertex list is not a valid simple polygon.
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// Number of vertices given.
        count: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {index} has a non-finite coordinate")]
    NonFinite {
        /// Index of the offending vertex.
        index: usize,
    },
    /// A vertex equals its predecessor (cyclically: vertex 0 follows the last one).
    #[error("vertex {index} repeats the previous vertex")]
    RepeatedVertex {
        /// Index of the repeated vertex (the second of the equal pair).
        index: usize,
    },
    /// The enclosed area is zero (e.g. all vertices collinear).
    #[error("the polygon has zero area")]
    ZeroArea,
    /// Two edges intersect or touch although they are not adjacent (or two
    /// adjacent edges fold back onto each other). Edge `k` runs from vertex
    /// `k` to vertex `k + 1`.
    #[error("polygon is not simple: edge {first_edge} intersects edge {second_edge}")]
    SelfIntersecting {
        /// The lower edge index.
        first_edge: usize,
        /// The higher edge index.
        second_edge: usize,
    },
}

/// A simple polygon with counter-clockwise vertices (µm).
///
/// Edge `k` runs from vertex `k` to vertex `(k + 1) mod n`. The polygon is a
/// closed set. Serialises as a list of `[x, y]` pairs; deserialisation
/// validates through [`Polygon::new`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<[f64; 2]>", into = "Vec<[f64; 2]>")]
pub struct Polygon {
    vertices: Vec<Vec2>,
    area: f64,
    perimeter: f64,
    lo: Vec2,
    hi: Vec2,
    convex: bool,
    rect: bool,
    /// Cached bounding-box diagonal (µm), see [`Polygon::scale`].
    scale: f64,
    /// For a rectangle, the side each edge lies on (0 bottom, 1 right,
    /// 2 top, 3 left); see [`Polygon::rect_sides`].
    rect_sides: [u8; 4],
}

fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b - a).cross(c - a)
}

/// Whether `p`, known to be collinear with segment `ab`, lies within its bounding box.
fn in_box(a: Vec2, b: Vec2, p: Vec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Closed-segment intersection test.
fn segments_touch(p1: Vec2, p2: Vec2, p3: Vec2, p4: Vec2) -> bool {
    let d1 = orient(p3, p4, p1);
    let d2 = orient(p3, p4, p2);
    let d3 = orient(p1, p2, p3);
    let d4 = orient(p1, p2, p4);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && in_box(p3, p4, p1))
        || (d2 == 0.0 && in_box(p3, p4, p2))
        || (d3 == 0.0 && in_box(p1, p2, p3))
        || (d4 == 0.0 && in_box(p1, p2, p4))
}

impl Polygon {
    /// Validates and builds a polygon from its vertices (µm).
    ///
    /// Requirements: at least 3 vertices, all finite, no vertex equal to its
    /// cyclic predecessor, non-zero area, and simple (no two non-adjacent
    /// edges intersect or touch; adjacent edges do not fold back). The check
    /// is O(n²). Clockwise input is reversed to counter-clockwise (vertex
    /// order is then reversed, so edge indices refer to the stored order).
    pub fn new(mut vertices: Vec<Vec2>) -> Result<Polygon, PolygonError> {
        let n = vertices.len();
        if n < 3 {
            return Err(PolygonError::TooFewVertices { count: n });
        }
        if let Some(index) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(PolygonError::NonFinite { index });
        }
        for i in 0..n {
            if vertices[i] == vertices[(i + 1) % n] {
                return Err(PolygonError::RepeatedVertex { index: (i + 1) % n });
            }
        }
        let mut lo = vertices[0];
        let mut hi = vertices[0];
        for v in &vertices {
            lo = Vec2::new(lo.x.min(v.x), lo.y.min(v.y));
            hi = Vec2::new(hi.x.max(v.x), hi.y.max(v.y));
        }
        let signed = signed_area(&vertices);
        let diag2 = (hi - lo).norm2();
        if signed.abs() <= 1e-14 * diag2 {
            return Err(PolygonError::ZeroArea);
        }
        // Adjacent edges folding back (spikes).
        for i in 0..n {
            let a = vertices[i];
            let b = vertices[(i + 1) % n];
            let c = vertices[(i + 2) % n];
            if orient(a, b, c) == 0.0 && (b - a).dot(c - b) < 0.0 {
                let (e1, e2) = (i, (i + 1) % n);
                return Err(PolygonError::SelfIntersecting {
                    first_edge: e1.min(e2),
                    second_edge: e1.max(e2),
                });
            }
        }
        for i in 0..n {
            for j in (i + 2)..n {
                if i == 0 && j == n - 1 {
                    continue; // adjacent through the wrap-around
                }
                if segments_touch(
                    vertices[i],
                    vertices[(i + 1) % n],
                    vertices[j],
                    vertices[(j + 1) % n],
                ) {
                    return Err(PolygonError::SelfIntersecting {
                        first_edge: i,
                        second_edge: j,
                    });
                }
            }
        }
        if signed < 0.0 {
            vertices.reverse();
        }
        let perimeter = (0..n).map(|i| vertices[i].dist(vertices[(i + 1) % n])).sum();
        let convex = (0..n).all(|i| orient(vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]) >= 0.0);
        let rect = n == 4
            && vertices
                .iter()
                .all(|v| (v.x == lo.x || v.x == hi.x) && (v.y == lo.y || v.y == hi.y));
        let mut rect_sides = [0; 4];
        if rect {
            for (k, side) in rect_sides.iter_mut().enumerate() {
                let (a, b) = (vertices[k], vertices[(k + 1) % 4]);
                *side = if a.y == lo.y && b.y == lo.y {
                    0
                } else if a.x == hi.x && b.x == hi.x {
                    1
                } else if a.y == hi.y && b.y == hi.y {
                    2
                } else {
                    3
                };
            }
        }
        Ok(Polygon {
            vertices,
            area: signed.abs(),
            perimeter,
            lo,
            hi,
            convex,
            rect,
            scale: (hi - lo).norm(),
            rect_sides,
        })
    }

    /// Axis-aligned rectangle `[x0, x1] × [y0, y1]` (µm), vertices CCW from
    /// `(x0, y0)`. The corners may be given in either order.
    pub fn rectangle(x0: f64, y0: f64, x1: f64, y1: f64) -> Result<Polygon, PolygonError> {
        let (xa, xb) = (x0.min(x1), x0.max(x1));
        let (ya, yb) = (y0.min(y1), y0.max(y1));
        if [x0, y0, x1, y1].iter().any(|v| !v.is_finite()) {
            return Err(PolygonError::NonFinite { index: 0 });
        }
        Polygon::new(vec![
            Vec2::new(xa, ya),
            Vec2::new(xb, ya),
            Vec2::new(xb, yb),
            Vec2::new(xa, yb),
        ])
    }

    /// The vertices in counter-clockwise order (µm).
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// Number of vertices (= number of edges).
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Always `false`: a valid polygon has at least 3 vertices.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// Edge `k` as its `(start, end)` vertices (µm); `k` is taken mod n.
    pub fn edge(&self, k: usize) -> (Vec2, Vec2) {
        let n = self.vertices.len();
        (self.vertices[k % n], self.vertices[(k + 1) % n])
    }

    /// Enclosed area (µm², shoelace formula).
    ///
    /// ```math
    /// A = \frac12 \sum_{k=0}^{n-1} \mathbf v_k \times \mathbf v_{k+1}
    /// ```
    pub fn area(&self) -> f64 {
        self.area
    }

    /// Perimeter (µm).
    ///
    /// ```math
    /// P = \sum_{k=0}^{n-1} |\mathbf v_{k+1} - \mathbf v_k|
    /// ```
    pub fn perimeter(&self) -> f64 {
        self.perimeter
    }

    /// Whether the polygon is convex (collinear consecutive vertices allowed).
    pub fn is_convex(&self) -> bool {
        self.convex
    }

    /// Whether the polygon is an axis-aligned rectangle.
    pub fn is_rectangle(&self) -> bool {
        self.rect
    }

    /// For an axis-aligned rectangle, the side edge `k` lies on (0 bottom,
    /// 1 right, 2 top, 3 left), whatever vertex the rectangle starts at;
    /// zeros for any other polygon.
    #[inline]
    pub(crate) fn rect_sides(&self) -> [u8; 4] {
        self.rect_sides
    }

    /// Length of the bounding-box diagonal (µm): the length scale used for
    /// relative tolerances.
    #[inline]
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Closed point-in-polygon test. Points on the boundary (within
    /// [`BOUNDARY_TOL`] × [`Polygon::scale`]) count as inside; points exactly
    /// on edges or corners are handled robustly. Otherwise crossing-number
    /// (even–odd) rule.
    pub fn contains(&self, p: Vec2) -> bool {
        if !p.is_finite() {
            return false;
        }
        if self.rect && p.x > self.lo.x && p.x < self.hi.x && p.y > self.lo.y && p.y < self.hi.y {
            // Strictly inside an axis-aligned rectangle: the general test
            // below would say so too.
            return true;
        }
        let tol = BOUNDARY_TOL * self.scale();
        if p.x < self.lo.x - tol || p.x > self.hi.x + tol || p.y < self.lo.y - tol || p.y > self.hi.y + tol {
            return false;
        }
        let n = self.vertices.len();
        let mut inside = false;
        for i in 0..n {
            let a = self.vertices[i];
            let b = self.vertices[(i + 1) % n];
            // On-edge test.
            let ab = b - a;
            let ap = p - a;
            let len = ab.norm();
            let t = ap.dot(ab);
            if ap.cross(ab).abs() <= tol * len && t >= -tol * len && t <= len * len + tol * len {
                return true;
            }
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Axis-aligned bounding box `(min, max)` (µm).
    pub fn bounding_box(&self) -> (Vec2, Vec2) {
        (self.lo, self.hi)
    }
}

/// Signed shoelace area of a vertex ring (µm²), positive for CCW.
///
/// ```math
/// A = \frac12 \sum_k (\mathbf v_k - \mathbf v_0) \times (\mathbf v_{k+1} - \mathbf v_0)
/// ```
pub(crate) fn signed_area(v: &[Vec2]) -> f64 {
    if v.len() < 3 {
        return 0.0;
    }
    let o = v[0];
    let mut s = 0.0;
    for w in v[1..].windows(2) {
        s += (w[0] - o).cross(w[1] - o);
    }
    0.5 * s
}

impl TryFrom<Vec<[f64; 2]>> for Polygon {
    type Error = PolygonError;
    fn try_from(v: Vec<[f64; 2]>) -> Result<Self, Self::Error> {
        Polygon::new(v.into_iter().map(|[x, y]| Vec2::new(x, y)).collect())
    }
}

impl From<Polygon> for Vec<[f64; 2]> {
    fn from(p: Polygon) -> Self {
        p.vertices.iter().map(|v| [v.x, v.y]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_contains_boundary() {
        let p = Polygon::rectangle(0.0, 0.0, 2.0, 1.0).unwrap();
        assert_eq!(p.area(), 2.0);
        assert_eq!(p.perimeter(), 6.0);
        assert!(p.is_convex());
        assert!(p.contains(Vec2::new(0.0, 0.0)));
        assert!(p.contains(Vec2::new(2.0, 1.0)));
        assert!(p.contains(Vec2::new(1.0, 1.0)));
        assert!(p.contains(Vec2::new(0.0, 0.5)));
        assert!(p.contains(Vec2::new(1.0, 0.5)));
        assert!(!p.contains(Vec2::new(2.0 + 1e-9, 0.5)));
        assert!(!p.contains(Vec2::new(-1.0, 0.5)));
        assert!(!p.contains(Vec2::new(f64::NAN, 0.5)));
    }
}
