//! The cut of a 3-D shape by an axis plane, as a plane shape, for drawing the objects
//! of a 3-D scene over a field slice.

use super::shape::{Point, Shape};

/// The two axes of the plane `p[axis] = const`, ascending (the map's horizontal and
/// vertical axes).
fn plane_axes(axis: usize) -> [usize; 2] {
    match axis {
        0 => [1, 2],
        1 => [0, 2],
        _ => [0, 1],
    }
}

/// The section of `shape` by the plane `p[axis] = position` in that plane's
/// coordinates (the two other axes, ascending), or `None` when the plane misses the
/// shape, the shape is a plane one, or the section has no boundary (a half-space
/// whose boundary is parallel to the plane):
/// - a sphere of radius r whose centre is d from the plane: the circle of radius
///   √(r² − d²) around the centre's projection;
/// - a box spanning `position` along `axis`: its rectangle in the other two axes;
/// - a half-space `(p − q)·n ≤ 0`: the half-plane `m·(u − u₀) ≤ 0` with `m` the in-plane
///   part of n and `u₀ = m (q·n − n_axis position)/|m|²` on its boundary line.
pub fn section(shape: &Shape, axis: usize, position: f64) -> Option<Shape> {
    let [u, v] = plane_axes(axis);
    match shape {
        Shape::Sphere { center, radius } => {
            let d = position - center[axis];
            let r2 = radius * radius - d * d;
            (r2 > 0.0).then(|| Shape::Circle {
                center: [center[u], center[v]],
                radius: r2.sqrt(),
            })
        }
        Shape::Cuboid { lo, hi } => {
            (lo[axis] <= position && position <= hi[axis]).then(|| Shape::Rectangle {
                lo: [lo[u], lo[v]],
                hi: [hi[u], hi[v]],
            })
        }
        Shape::HalfSpace { point, normal } => {
            let m = [normal[u], normal[v]];
            let m2 = m[0] * m[0] + m[1] * m[1];
            if m2 == 0.0 {
                return None;
            }
            let level = (0..3).map(|a| point[a] * normal[a]).sum::<f64>() - normal[axis] * position;
            let on_line: Point = [m[0] * level / m2, m[1] * level / m2, 0.0];
            Some(Shape::half_space(on_line, [m[0], m[1], 0.0]))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_of_a_sphere_a_box_and_a_half_space() {
        let s = Shape::Sphere {
            center: [1.0, 2.0, 3.0],
            radius: 0.5,
        };
        match section(&s, 1, 2.3) {
            Some(Shape::Circle { center, radius }) => {
                assert_eq!(center, [1.0, 3.0]);
                assert!((radius - 0.4).abs() < 1e-15, "{radius}");
            }
            other => panic!("{other:?}"),
        }
        assert!(section(&s, 2, 3.6).is_none());
        let b = Shape::Cuboid {
            lo: [0.0, 1.0, 2.0],
            hi: [3.0, 4.0, 5.0],
        };
        assert_eq!(
            section(&b, 0, 1.0),
            Some(Shape::Rectangle {
                lo: [1.0, 2.0],
                hi: [4.0, 5.0]
            })
        );
        assert!(section(&b, 0, 3.5).is_none());
        // The plane x + z ≤ 2 cut by y = 7: the half-plane x + z ≤ 2 of (x, z).
        let h = Shape::half_space([1.0, 0.0, 1.0], [1.0, 0.0, 1.0]);
        let cut = section(&h, 1, 7.0).expect("a half-plane");
        assert!(cut.contains([0.9, 1.0, 0.0]) && !cut.contains([1.1, 1.0, 0.0]));
        assert!(cut.signed_distance([1.0, 1.0, 0.0]).abs() < 1e-15);
        // Cut by z = 1.5: x ≤ 0.5 in (x, y).
        let cut = section(&h, 2, 1.5).expect("a half-plane");
        assert!(cut.contains([0.5, -3.0, 0.0]) && !cut.contains([0.6, 9.0, 0.0]));
        assert!(section(&Shape::half_space([0.0; 3], [0.0, 0.0, 1.0]), 2, 0.0).is_none());
    }
}
