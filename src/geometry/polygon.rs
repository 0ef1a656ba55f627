//! Simple polygons: area, the simplicity check, point inclusion and the nearest edge.

/// Signed area by the shoelace formula, `A = ½ Σ_k (x_k y_{k+1} − x_{k+1} y_k)`:
/// positive for counter-clockwise vertices.
pub fn polygon_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|k| {
            let (a, b) = (v[k], v[(k + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

/// Why `v` is not a usable simple polygon, or `None` if it is: fewer than 3
/// vertices, a non-finite coordinate, a zero-length edge, an area that vanishes
/// against the square of its extent (collinear vertices), or two edges that meet
/// anywhere but at their shared vertex (self-intersection).
pub fn polygon_problem(v: &[[f64; 2]]) -> Option<String> {
    let n = v.len();
    if n < 3 {
        return Some(format!("a polygon needs at least 3 vertices, got {n}"));
    }
    if v.iter().flatten().any(|c| !c.is_finite()) {
        return Some("every vertex coordinate must be finite".into());
    }
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in v {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    for k in 0..n {
        if v[k] == v[(k + 1) % n] {
            return Some(format!(
                "vertices {k} and {} coincide (a zero-length edge)",
                (k + 1) % n
            ));
        }
    }
    if polygon_area(v).abs() <= 1e-12 * extent * extent {
        return Some("the vertices enclose no area (degenerate polygon)".into());
    }
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (a, b) = (v[i], v[(i + 1) % n]);
            let (c, d) = (v[j], v[(j + 1) % n]);
            let hit = if adjacent {
                // Adjacent edges share one vertex; they must not overlap beyond it.
                let shared = if j == i + 1 { b } else { a };
                let (p, q) = if j == i + 1 { (a, d) } else { (b, c) };
                collinear_overlap(shared, p, q)
            } else {
                segments_intersect(a, b, c, d)
            };
            if hit {
                return Some(format!(
                    "edges {i} and {j} cross or overlap (the polygon must be simple)"
                ));
            }
        }
    }
    None
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Whether the closed segments ab and cd have a common point.
fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(c, d, a))
        || (d2 == 0.0 && on_segment(c, d, b))
        || (d3 == 0.0 && on_segment(a, b, c))
        || (d4 == 0.0 && on_segment(a, b, d))
}

/// Whether the edges s→p and s→q (sharing vertex s) fold back onto each other.
fn collinear_overlap(s: [f64; 2], p: [f64; 2], q: [f64; 2]) -> bool {
    let u = [p[0] - s[0], p[1] - s[1]];
    let w = [q[0] - s[0], q[1] - s[1]];
    let c = u[0] * w[1] - u[1] * w[0];
    let dot = u[0] * w[0] + u[1] * w[1];
    c == 0.0 && dot > 0.0
}

/// Point inclusion by the crossing number (even–odd rule, which equals the winding
/// rule for a simple polygon). Points exactly on an edge count as inside.
pub(super) fn polygon_contains(v: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = v.len();
    let mut inside = false;
    for k in 0..n {
        let (a, b) = (v[k], v[(k + 1) % n]);
        if cross(a, b, p) == 0.0 && on_segment(a, b, p) {
            return true;
        }
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `p` to the boundary and the outward unit normal of the nearest
/// edge (for counter-clockwise vertices the outward normal of edge a→b is
/// `(b_y − a_y, −(b_x − a_x))/|b − a|`; the sign of the area orients it).
pub(super) fn polygon_nearest_edge(v: &[[f64; 2]], p: [f64; 2]) -> (f64, [f64; 2]) {
    let n = v.len();
    let orient = polygon_area(v).signum();
    let mut best = (f64::INFINITY, [1.0, 0.0]);
    for k in 0..n {
        let (a, b) = (v[k], v[(k + 1) % n]);
        let e = [b[0] - a[0], b[1] - a[1]];
        let len2 = e[0] * e[0] + e[1] * e[1];
        let t = (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0);
        let q = [a[0] + t * e[0], a[1] + t * e[1]];
        let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
        if d < best.0 {
            let len = len2.sqrt();
            best = (d, [orient * e[1] / len, -orient * e[0] / len]);
        }
    }
    best
}
