//! The shapes of `[[object]]` tables.

use super::polygon::{polygon_contains, polygon_nearest_edge};

/// A point of space `[x, y, z]`; 2-D scenes put their points at z = 0, 1-D scenes
/// their coordinate in x.
pub type Point = [f64; 3];

/// A closed region of space (boundary points count as inside).
///
/// The plane shapes (`Circle`, `Rectangle`, `Polygon`) are the regions of 1-D and 2-D
/// scenes and ignore z; `Sphere` and `Cuboid` are the solids of 3-D scenes; a
/// `HalfSpace` is either (its normal has no z component in 1-D and 2-D).
///
/// Every shape knows whether it contains a point, the signed distance to its boundary
/// (negative inside) and the outward unit normal at the boundary point nearest to a
/// given point, which is what subpixel averaging needs to orient the interface.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// The disc `|p − center| ≤ radius` of the (x, y) plane.
    Circle {
        /// Centre (m).
        center: [f64; 2],
        /// Radius (m), positive.
        radius: f64,
    },
    /// The axis-aligned rectangle `lo ≤ p ≤ hi` per axis of the (x, y) plane; a 1-D
    /// slab has `lo[1] = −∞`, `hi[1] = +∞`.
    Rectangle {
        /// Lower corner (m).
        lo: [f64; 2],
        /// Upper corner (m).
        hi: [f64; 2],
    },
    /// A simple polygon of the (x, y) plane (either orientation), closed from the last
    /// vertex to the first.
    Polygon {
        /// Vertices (m), at least 3, simple (checked by
        /// [`super::polygon_problem`]).
        vertices: Vec<[f64; 2]>,
    },
    /// The half-space `(p − point)·normal ≤ 0`: the normal points *out of* the
    /// region. In 2-D (`normal[2] = 0`) a half-plane, in 1-D `normal = [±1, 0, 0]` a
    /// half-line.
    HalfSpace {
        /// A point on the boundary (m).
        point: Point,
        /// Outward unit normal.
        normal: Point,
    },
    /// The ball `|p − center| ≤ radius` (3-D).
    Sphere {
        /// Centre (m).
        center: Point,
        /// Radius (m), positive.
        radius: f64,
    },
    /// The axis-aligned box `lo ≤ p ≤ hi` per axis (3-D; the scene key is `box`).
    Cuboid {
        /// Lower corner (m).
        lo: Point,
        /// Upper corner (m).
        hi: Point,
    },
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn dot3(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub3(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn unit(v: [f64; 2]) -> [f64; 2] {
    let n = dot(v, v).sqrt();
    if n > 0.0 && n.is_finite() {
        [v[0] / n, v[1] / n]
    } else {
        [1.0, 0.0]
    }
}

fn unit3(v: Point) -> Point {
    let n = dot3(v, v).sqrt();
    if n > 0.0 && n.is_finite() {
        [v[0] / n, v[1] / n, v[2] / n]
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// A plane normal as a point of space (z = 0).
fn lift(v: [f64; 2]) -> Point {
    [v[0], v[1], 0.0]
}

/// Signed distance to the boundary of the axis-aligned box `[lo, hi]` (any number of
/// axes; an unbounded axis has `lo = −∞`, `hi = +∞`): with `q_a = max(lo_a − p_a,
/// p_a − hi_a)`, `|max(q, 0)|` outside and `max_a q_a` inside.
fn box_signed_distance(lo: &[f64], hi: &[f64], p: &[f64]) -> f64 {
    let q: Vec<f64> = (0..lo.len())
        .map(|a| (lo[a] - p[a]).max(p[a] - hi[a]))
        .collect();
    let outside = q.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
    if outside > 0.0 {
        outside
    } else {
        q.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Outward normal of the box `[lo, hi]` at the boundary point nearest to `p`: the
/// direction from that point to `p` outside, the nearest face's normal inside (the
/// first of equally near faces).
fn box_normal<const D: usize>(lo: [f64; D], hi: [f64; D], p: [f64; D]) -> [f64; D] {
    let below: [f64; D] = std::array::from_fn(|a| lo[a] - p[a]);
    let above: [f64; D] = std::array::from_fn(|a| p[a] - hi[a]);
    let out: [f64; D] = std::array::from_fn(|a| {
        if below[a] > 0.0 {
            -below[a]
        } else if above[a] > 0.0 {
            above[a]
        } else {
            0.0
        }
    });
    if out.iter().any(|&v| v != 0.0) {
        let n = out.iter().map(|v| v * v).sum::<f64>().sqrt();
        return out.map(|v| v / n);
    }
    // Inside: the face nearest to p.
    let q: [f64; D] = std::array::from_fn(|a| below[a].max(above[a]));
    let mut a = 0;
    for b in 1..D {
        if q[b] > q[a] {
            a = b;
        }
    }
    let mut n = [0.0; D];
    n[a] = if below[a] >= above[a] { -1.0 } else { 1.0 };
    n
}

impl Shape {
    /// A half-space with an outward normal of any non-zero length.
    pub fn half_space(point: Point, normal: Point) -> Shape {
        Shape::HalfSpace {
            point,
            normal: unit3(normal),
        }
    }

    /// Whether the shape is one of the 3-D solids (`Sphere`, `Cuboid`).
    pub fn is_solid(&self) -> bool {
        matches!(self, Shape::Sphere { .. } | Shape::Cuboid { .. })
    }

    /// Whether `p` lies in the closed region.
    pub fn contains(&self, p: Point) -> bool {
        match self {
            Shape::Circle { center, radius } => {
                let d = [p[0] - center[0], p[1] - center[1]];
                dot(d, d) <= radius * radius
            }
            Shape::Rectangle { lo, hi } => (0..2).all(|a| p[a] >= lo[a] && p[a] <= hi[a]),
            Shape::Polygon { vertices } => polygon_contains(vertices, [p[0], p[1]]),
            Shape::HalfSpace { point, normal } => dot3(sub3(p, *point), *normal) <= 0.0,
            Shape::Sphere { center, radius } => {
                let d = sub3(p, *center);
                dot3(d, d) <= radius * radius
            }
            Shape::Cuboid { lo, hi } => (0..3).all(|a| p[a] >= lo[a] && p[a] <= hi[a]),
        }
    }

    /// Signed Euclidean distance from `p` to the boundary: negative inside, positive
    /// outside.
    pub fn signed_distance(&self, p: Point) -> f64 {
        match self {
            Shape::Circle { center, radius } => {
                let d = [p[0] - center[0], p[1] - center[1]];
                dot(d, d).sqrt() - radius
            }
            Shape::Rectangle { lo, hi } => box_signed_distance(lo, hi, &p[..2]),
            Shape::Polygon { vertices } => {
                let q = [p[0], p[1]];
                let (d, _) = polygon_nearest_edge(vertices, q);
                if polygon_contains(vertices, q) {
                    -d
                } else {
                    d
                }
            }
            Shape::HalfSpace { point, normal } => dot3(sub3(p, *point), *normal),
            Shape::Sphere { center, radius } => {
                let d = sub3(p, *center);
                dot3(d, d).sqrt() - radius
            }
            Shape::Cuboid { lo, hi } => box_signed_distance(lo, hi, &p),
        }
    }

    /// The outward unit normal of the boundary at the boundary point nearest to `p`
    /// (for a polygon: of the nearest edge; at the centre of a circle or sphere, where
    /// every direction is nearest, `[1, 0, 0]`). Plane shapes give z = 0.
    pub fn normal(&self, p: Point) -> Point {
        match self {
            Shape::Circle { center, .. } => lift(unit([p[0] - center[0], p[1] - center[1]])),
            Shape::Rectangle { lo, hi } => lift(box_normal(*lo, *hi, [p[0], p[1]])),
            Shape::Polygon { vertices } => lift(polygon_nearest_edge(vertices, [p[0], p[1]]).1),
            Shape::HalfSpace { normal, .. } => *normal,
            Shape::Sphere { center, .. } => unit3(sub3(p, *center)),
            Shape::Cuboid { lo, hi } => box_normal(*lo, *hi, p),
        }
    }

    /// Axis-aligned bounding box `(lo, hi)` (infinite where the shape is unbounded;
    /// the plane shapes along z).
    pub fn bounding_box(&self) -> (Point, Point) {
        let plane = |lo: [f64; 2], hi: [f64; 2]| {
            (
                [lo[0], lo[1], f64::NEG_INFINITY],
                [hi[0], hi[1], f64::INFINITY],
            )
        };
        match self {
            Shape::Circle { center, radius } => plane(
                [center[0] - radius, center[1] - radius],
                [center[0] + radius, center[1] + radius],
            ),
            Shape::Rectangle { lo, hi } => plane(*lo, *hi),
            Shape::Polygon { vertices } => {
                let mut lo = [f64::INFINITY; 2];
                let mut hi = [f64::NEG_INFINITY; 2];
                for v in vertices {
                    for a in 0..2 {
                        lo[a] = lo[a].min(v[a]);
                        hi[a] = hi[a].max(v[a]);
                    }
                }
                plane(lo, hi)
            }
            Shape::HalfSpace { point, normal } => {
                // Bounded along an axis only if the boundary is perpendicular to it.
                let mut lo = [f64::NEG_INFINITY; 3];
                let mut hi = [f64::INFINITY; 3];
                for a in 0..3 {
                    if (0..3).all(|b| b == a || normal[b] == 0.0) {
                        if normal[a] > 0.0 {
                            hi[a] = point[a];
                        } else {
                            lo[a] = point[a];
                        }
                    }
                }
                (lo, hi)
            }
            Shape::Sphere { center, radius } => {
                (center.map(|c| c - radius), center.map(|c| c + radius))
            }
            Shape::Cuboid { lo, hi } => (*lo, *hi),
        }
    }

    /// Whether the shape may share a point with the box `[lo, hi]` (a 2-D box has
    /// `lo[2] = hi[2] = 0`): exact for circles, rectangles, spheres, boxes and
    /// half-spaces, by bounding box for polygons (so `false` is always right).
    pub fn intersects_box(&self, lo: Point, hi: Point) -> bool {
        match self {
            Shape::Circle { center, radius } => {
                let c = [0, 1].map(|a| center[a].clamp(lo[a], hi[a]));
                let d = [c[0] - center[0], c[1] - center[1]];
                dot(d, d) <= radius * radius
            }
            Shape::Sphere { center, radius } => {
                let c: Point = std::array::from_fn(|a| center[a].clamp(lo[a], hi[a]));
                let d = sub3(c, *center);
                dot3(d, d) <= radius * radius
            }
            Shape::HalfSpace { point, normal } => (0..8).any(|k| {
                let corner: Point =
                    std::array::from_fn(|a| if k >> a & 1 == 0 { lo[a] } else { hi[a] });
                dot3(sub3(corner, *point), *normal) <= 0.0
            }),
            _ => {
                let (blo, bhi) = self.bounding_box();
                (0..3).all(|a| blo[a] <= hi[a] && bhi[a] >= lo[a])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point of the plane z = 0.
    fn xy(x: f64, y: f64) -> Point {
        [x, y, 0.0]
    }

    #[test]
    fn distances_and_normals() {
        let c = Shape::Circle {
            center: [0.0, 0.0],
            radius: 1.0,
        };
        assert!(c.contains(xy(0.6, 0.8)) && !c.contains(xy(0.8, 0.8)));
        assert!((c.signed_distance(xy(2.0, 0.0)) - 1.0).abs() < 1e-15);
        assert_eq!(c.normal(xy(0.0, -3.0)), [0.0, -1.0, 0.0]);
        let r = Shape::Rectangle {
            lo: [0.0, 0.0],
            hi: [2.0, 1.0],
        };
        assert!((r.signed_distance(xy(1.0, 0.9)) + 0.1).abs() < 1e-15);
        assert_eq!(r.normal(xy(1.0, 0.9)), [0.0, 1.0, 0.0]);
        assert_eq!(r.normal(xy(-1.0, 0.5)), [-1.0, 0.0, 0.0]);
        assert!((r.signed_distance(xy(3.0, 2.0)) - 2f64.sqrt()).abs() < 1e-15);
        let slab = Shape::Rectangle {
            lo: [1.0, f64::NEG_INFINITY],
            hi: [2.0, f64::INFINITY],
        };
        assert!((slab.signed_distance(xy(1.25, 0.0)) + 0.25).abs() < 1e-15);
        assert_eq!(slab.normal(xy(1.25, 0.0)), [-1.0, 0.0, 0.0]);
        let h = Shape::half_space(xy(1.0, 0.0), xy(-2.0, 0.0));
        assert!(h.contains(xy(1.5, 7.0)) && !h.contains(xy(0.5, 0.0)));
        assert_eq!(h.normal(xy(0.0, 0.0)), [-1.0, 0.0, 0.0]);
        let tri = Shape::Polygon {
            vertices: vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
        };
        assert!(tri.contains(xy(0.2, 0.2)) && !tri.contains(xy(0.8, 0.8)));
        assert_eq!(tri.normal(xy(0.1, -0.5)), [0.0, -1.0, 0.0]);
        assert!((tri.signed_distance(xy(0.1, 0.5)) + 0.1).abs() < 1e-15);
    }

    #[test]
    fn solids_distances_normals_and_boxes() {
        let s = Shape::Sphere {
            center: [1.0, 2.0, 3.0],
            radius: 0.5,
        };
        assert!(s.contains([1.0, 2.0, 3.4]) && !s.contains([1.3, 2.3, 3.3]));
        assert!((s.signed_distance([1.0, 2.0, 4.0]) - 0.5).abs() < 1e-15);
        assert_eq!(s.normal([1.0, 2.0, 1.0]), [0.0, 0.0, -1.0]);
        assert!(s.intersects_box([1.4, 1.9, 2.9], [2.0, 2.1, 3.1]));
        assert!(!s.intersects_box([1.4, 2.4, 3.4], [2.0, 3.0, 4.0]));
        let b = Shape::Cuboid {
            lo: [0.0, 0.0, 0.0],
            hi: [2.0, 1.0, 0.5],
        };
        assert!(b.contains([2.0, 1.0, 0.5]) && !b.contains([1.0, 0.5, 0.6]));
        assert!((b.signed_distance([1.0, 0.5, 0.4]) + 0.1).abs() < 1e-15);
        assert_eq!(b.normal([1.0, 0.5, 0.4]), [0.0, 0.0, 1.0]);
        assert_eq!(b.normal([1.0, -1.0, 0.2]), [0.0, -1.0, 0.0]);
        assert!((b.signed_distance([3.0, 2.0, 1.5]) - 3f64.sqrt()).abs() < 1e-15);
        assert!(!b.intersects_box([0.0, 0.0, 0.6], [1.0, 1.0, 1.0]));
        let h = Shape::half_space([0.0, 0.0, 1.0], [0.0, 0.0, 3.0]);
        assert!(h.contains([5.0, -5.0, 1.0]) && !h.contains([0.0, 0.0, 1.1]));
        assert!((h.signed_distance([0.0, 0.0, 1.5]) - 0.5).abs() < 1e-15);
        let (lo, hi) = h.bounding_box();
        assert_eq!((lo[2], hi[2]), (f64::NEG_INFINITY, 1.0));
        assert!(hi[0].is_infinite() && lo[1].is_infinite());
        assert!(!h.intersects_box([0.0, 0.0, 1.5], [1.0, 1.0, 2.0]));
        assert!(h.intersects_box([0.0, 0.0, 0.5], [1.0, 1.0, 2.0]));
        assert!(Shape::Sphere {
            center: [0.0; 3],
            radius: 1.0
        }
        .is_solid());
        assert!(!h.is_solid());
    }
}
