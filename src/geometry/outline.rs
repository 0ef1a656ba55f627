//! The boundary of a shape as polylines inside a box, for drawing it over a field map.

use super::shape::Shape;

/// Segments of the polygon that approximates a circle (the chord error is
/// `r (1 − cos(π/n))`, below 2·10⁻⁴ r for n = 180).
const CIRCLE_SEGMENTS: usize = 180;

/// The boundary of `shape` clipped to the box `[lo, hi]`, as polylines of points
/// (a closed boundary inside the box repeats its first point at the end). A circle
/// is the inscribed regular 180-gon; a half-plane is its boundary line.
pub fn outline(shape: &Shape, lo: [f64; 2], hi: [f64; 2]) -> Vec<Vec<[f64; 2]>> {
    let closed = |mut v: Vec<[f64; 2]>| {
        if let Some(&first) = v.first() {
            v.push(first);
        }
        v
    };
    let path = match shape {
        Shape::Circle { center, radius } => closed(
            (0..CIRCLE_SEGMENTS)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / CIRCLE_SEGMENTS as f64;
                    [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
                })
                .collect(),
        ),
        Shape::Rectangle { lo: a, hi: b } => {
            // An unbounded side (a 1-D slab) is drawn at the box's edge.
            let finite = |v: f64, edge: f64| if v.is_finite() { v } else { edge };
            let (a, b) = (
                [0, 1].map(|k| finite(a[k], lo[k])),
                [0, 1].map(|k| finite(b[k], hi[k])),
            );
            closed(vec![a, [b[0], a[1]], b, [a[0], b[1]]])
        }
        Shape::Polygon { vertices } => closed(vertices.clone()),
        // Solids have no outline in the plane.
        Shape::Sphere { .. } | Shape::Cuboid { .. } => return Vec::new(),
        Shape::HalfSpace { point, normal } => {
            // The boundary line, long enough to cross the whole box.
            let reach = (hi[0] - lo[0]).abs()
                + (hi[1] - lo[1]).abs()
                + (point[0] - lo[0]).abs()
                + (point[1] - lo[1]).abs();
            // A plane half-space (normal[2] = 0): its boundary line.
            let d = [-normal[1], normal[0]];
            vec![
                [point[0] - reach * d[0], point[1] - reach * d[1]],
                [point[0] + reach * d[0], point[1] + reach * d[1]],
            ]
        }
    };
    clip_polyline(&path, lo, hi)
}

/// The parts of the polyline `path` inside the box `[lo, hi]`, each segment clipped
/// by the Liang–Barsky algorithm (Liang & Barsky, "A new concept and method for line
/// clipping", ACM TOG 3(1), 1984): for `p(t) = a + t (b − a)`, `t ∈ [0, 1]`, each
/// box side `q_k ≥ t·p_k` narrows `[t0, t1]`.
fn clip_polyline(path: &[[f64; 2]], lo: [f64; 2], hi: [f64; 2]) -> Vec<Vec<[f64; 2]>> {
    let mut out: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut current: Vec<[f64; 2]> = Vec::new();
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for k in 0..2 {
            for (p, q) in [(-d[k], a[k] - lo[k]), (d[k], hi[k] - a[k])] {
                if p == 0.0 {
                    if q < 0.0 {
                        visible = false;
                    }
                } else {
                    let t = q / p;
                    if p < 0.0 {
                        t0 = t0.max(t);
                    } else {
                        t1 = t1.min(t);
                    }
                }
            }
        }
        if !visible || t0 > t1 {
            if current.len() > 1 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let at = |t: f64| [a[0] + t * d[0], a[1] + t * d[1]];
        let (start, end) = (at(t0), at(t1));
        if current.last() != Some(&start) {
            if current.len() > 1 {
                out.push(std::mem::take(&mut current));
            }
            current = vec![start];
        }
        current.push(end);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut current));
        }
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circle_inside_the_box_is_one_closed_path_on_its_boundary() {
        let c = Shape::Circle {
            center: [1.0, 2.0],
            radius: 0.5,
        };
        let paths = outline(&c, [0.0, 0.0], [4.0, 4.0]);
        assert_eq!(paths.len(), 1);
        let p = &paths[0];
        assert_eq!(p.len(), CIRCLE_SEGMENTS + 1);
        assert_eq!(p.first(), p.last());
        for q in p {
            assert!((c.signed_distance([q[0], q[1], 0.0])).abs() < 1e-12);
        }
    }

    #[test]
    fn a_half_plane_is_its_boundary_line_across_the_box() {
        let h = Shape::half_space([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        let paths = outline(&h, [0.0, 0.0], [4.0, 2.0]);
        assert_eq!(paths.len(), 1);
        let (a, b) = (paths[0][0], paths[0][1]);
        assert!((a[0] - 1.0).abs() < 1e-12 && (b[0] - 1.0).abs() < 1e-12);
        let (y0, y1) = (a[1].min(b[1]), a[1].max(b[1]));
        assert!(y0.abs() < 1e-12 && (y1 - 2.0).abs() < 1e-12, "{a:?} {b:?}");
    }

    #[test]
    fn a_rectangle_crossing_the_box_is_cut_at_its_edge() {
        let r = Shape::Rectangle {
            lo: [-1.0, 1.0],
            hi: [1.0, 3.0],
        };
        let paths = outline(&r, [0.0, 0.0], [4.0, 4.0]);
        let points: Vec<[f64; 2]> = paths.concat();
        assert!(points.iter().all(|p| p[0] >= 0.0 && p[0] <= 4.0));
        assert!(points.contains(&[1.0, 1.0]) && points.contains(&[1.0, 3.0]));
        let outside = Shape::Circle {
            center: [10.0, 10.0],
            radius: 1.0,
        };
        assert!(outline(&outside, [0.0, 0.0], [4.0, 4.0]).is_empty());
    }
}
