//! The shapes of `[[object]]` tables.

use super::polygon::{polygon_contains, polygon_nearest_edge};

/// A closed region of the plane (boundary points count as inside).
///
/// Every shape knows whether it contains a point, the signed distance to its boundary
/// (negative inside) and the outward unit normal at the boundary point nearest to a
/// given point, which is what subpixel averaging needs to orient the interface.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// The disc `|p − center| ≤ radius`.
    Circle {
        /// Centre (m).
        center: [f64; 2],
        /// Radius (m), positive.
        radius: f64,
    },
    /// The axis-aligned box `lo ≤ p ≤ hi` per axis; a 1-D slab has `lo[1] = −∞`,
    /// `hi[1] = +∞`.
    Rectangle {
        /// Lower corner (m).
        lo: [f64; 2],
        /// Upper corner (m).
        hi: [f64; 2],
    },
    /// A simple polygon (either orientation), closed from the last vertex to the
    /// first.
    Polygon {
        /// Vertices (m), at least 3, simple (checked by
        /// [`super::polygon_problem`]).
        vertices: Vec<[f64; 2]>,
    },
    /// The half-plane `(p − point)·normal ≤ 0`: the normal points *out of* the
    /// region. In 1-D `normal = [±1, 0]` gives a half-line.
    HalfSpace {
        /// A point on the boundary (m).
        point: [f64; 2],
        /// Outward unit normal.
        normal: [f64; 2],
    },
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn unit(v: [f64; 2]) -> [f64; 2] {
    let n = dot(v, v).sqrt();
    if n > 0.0 && n.is_finite() {
        [v[0] / n, v[1] / n]
    } else {
        [1.0, 0.0]
    }
}

impl Shape {
    /// A half-plane with an outward normal of any non-zero length.
    pub fn half_space(point: [f64; 2], normal: [f64; 2]) -> Shape {
        Shape::HalfSpace {
            point,
            normal: unit(normal),
        }
    }

    /// Whether `p` lies in the closed region.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        match self {
            Shape::Circle { center, radius } => {
                let d = [p[0] - center[0], p[1] - center[1]];
                dot(d, d) <= radius * radius
            }
            Shape::Rectangle { lo, hi } => (0..2).all(|a| p[a] >= lo[a] && p[a] <= hi[a]),
            Shape::Polygon { vertices } => polygon_contains(vertices, p),
            Shape::HalfSpace { point, normal } => {
                dot([p[0] - point[0], p[1] - point[1]], *normal) <= 0.0
            }
        }
    }

    /// Signed Euclidean distance from `p` to the boundary: negative inside, positive
    /// outside.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        match self {
            Shape::Circle { center, radius } => {
                let d = [p[0] - center[0], p[1] - center[1]];
                dot(d, d).sqrt() - radius
            }
            Shape::Rectangle { lo, hi } => {
                // q_a > 0 outside the slab of axis a; −∞ for an unbounded axis.
                let q = [0, 1].map(|a| (lo[a] - p[a]).max(p[a] - hi[a]));
                let outside = q.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
                if outside > 0.0 {
                    outside
                } else {
                    q[0].max(q[1])
                }
            }
            Shape::Polygon { vertices } => {
                let (d, _) = polygon_nearest_edge(vertices, p);
                if polygon_contains(vertices, p) {
                    -d
                } else {
                    d
                }
            }
            Shape::HalfSpace { point, normal } => dot([p[0] - point[0], p[1] - point[1]], *normal),
        }
    }

    /// The outward unit normal of the boundary at the boundary point nearest to `p`
    /// (for a polygon: of the nearest edge; at the centre of a circle, where every
    /// direction is nearest, `[1, 0]`).
    pub fn normal(&self, p: [f64; 2]) -> [f64; 2] {
        match self {
            Shape::Circle { center, .. } => unit([p[0] - center[0], p[1] - center[1]]),
            Shape::Rectangle { lo, hi } => {
                let below = [0, 1].map(|a| lo[a] - p[a]);
                let above = [0, 1].map(|a| p[a] - hi[a]);
                let out = [0, 1].map(|a| {
                    if below[a] > 0.0 {
                        -below[a]
                    } else if above[a] > 0.0 {
                        above[a]
                    } else {
                        0.0
                    }
                });
                if out != [0.0, 0.0] {
                    return unit(out);
                }
                // Inside: the face nearest to p.
                let q = [0, 1].map(|a| below[a].max(above[a]));
                let a = if q[0] >= q[1] { 0 } else { 1 };
                let mut n = [0.0, 0.0];
                n[a] = if below[a] >= above[a] { -1.0 } else { 1.0 };
                n
            }
            Shape::Polygon { vertices } => polygon_nearest_edge(vertices, p).1,
            Shape::HalfSpace { normal, .. } => *normal,
        }
    }

    /// Axis-aligned bounding box `(lo, hi)` (infinite where the shape is unbounded).
    pub fn bounding_box(&self) -> ([f64; 2], [f64; 2]) {
        match self {
            Shape::Circle { center, radius } => (
                [center[0] - radius, center[1] - radius],
                [center[0] + radius, center[1] + radius],
            ),
            Shape::Rectangle { lo, hi } => (*lo, *hi),
            Shape::Polygon { vertices } => {
                let mut lo = [f64::INFINITY; 2];
                let mut hi = [f64::NEG_INFINITY; 2];
                for v in vertices {
                    for a in 0..2 {
                        lo[a] = lo[a].min(v[a]);
                        hi[a] = hi[a].max(v[a]);
                    }
                }
                (lo, hi)
            }
            Shape::HalfSpace { point, normal } => {
                // Bounded along an axis only if the boundary is perpendicular to it.
                let mut lo = [f64::NEG_INFINITY; 2];
                let mut hi = [f64::INFINITY; 2];
                for a in 0..2 {
                    if normal[1 - a] == 0.0 {
                        if normal[a] > 0.0 {
                            hi[a] = point[a];
                        } else {
                            lo[a] = point[a];
                        }
                    }
                }
                (lo, hi)
            }
        }
    }

    /// Whether the shape may share a point with the box `[lo, hi]`: exact for circles,
    /// rectangles and half-planes, by bounding box for polygons (so `false` is always
    /// right).
    pub fn intersects_box(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        match self {
            Shape::Circle { center, radius } => {
                let c = [0, 1].map(|a| center[a].clamp(lo[a], hi[a]));
                let d = [c[0] - center[0], c[1] - center[1]];
                dot(d, d) <= radius * radius
            }
            Shape::HalfSpace { point, normal } => {
                let corners = [
                    [lo[0], lo[1]],
                    [lo[0], hi[1]],
                    [hi[0], lo[1]],
                    [hi[0], hi[1]],
                ];
                corners
                    .iter()
                    .any(|c| dot([c[0] - point[0], c[1] - point[1]], *normal) <= 0.0)
            }
            _ => {
                let (blo, bhi) = self.bounding_box();
                (0..2).all(|a| blo[a] <= hi[a] && bhi[a] >= lo[a])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_and_normals() {
        let c = Shape::Circle {
            center: [0.0, 0.0],
            radius: 1.0,
        };
        assert!(c.contains([0.6, 0.8]) && !c.contains([0.8, 0.8]));
        assert!((c.signed_distance([2.0, 0.0]) - 1.0).abs() < 1e-15);
        assert_eq!(c.normal([0.0, -3.0]), [0.0, -1.0]);
        let r = Shape::Rectangle {
            lo: [0.0, 0.0],
            hi: [2.0, 1.0],
        };
        assert!((r.signed_distance([1.0, 0.9]) + 0.1).abs() < 1e-15);
        assert_eq!(r.normal([1.0, 0.9]), [0.0, 1.0]);
        assert_eq!(r.normal([-1.0, 0.5]), [-1.0, 0.0]);
        assert!((r.signed_distance([3.0, 2.0]) - 2f64.sqrt()).abs() < 1e-15);
        let slab = Shape::Rectangle {
            lo: [1.0, f64::NEG_INFINITY],
            hi: [2.0, f64::INFINITY],
        };
        assert!((slab.signed_distance([1.25, 0.0]) + 0.25).abs() < 1e-15);
        assert_eq!(slab.normal([1.25, 0.0]), [-1.0, 0.0]);
        let h = Shape::half_space([1.0, 0.0], [-2.0, 0.0]);
        assert!(h.contains([1.5, 7.0]) && !h.contains([0.5, 0.0]));
        assert_eq!(h.normal([0.0, 0.0]), [-1.0, 0.0]);
        let tri = Shape::Polygon {
            vertices: vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
        };
        assert!(tri.contains([0.2, 0.2]) && !tri.contains([0.8, 0.8]));
        assert_eq!(tri.normal([0.1, -0.5]), [0.0, -1.0]);
        assert!((tri.signed_distance([0.1, 0.5]) + 0.1).abs() < 1e-15);
    }
}
