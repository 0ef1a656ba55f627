//! Whether a particle's support ball lies inside a box: the test that separates
//! interior rows (full kernel support) from boundary rows.

/// Whether the support ball of radius `radius` around `p` lies inside the box
/// `[lo, hi]` (first `dim` axes), with a relative slack of 1e-9·radius: along every
/// one of them, [`inside_along`].
pub fn ball_inside(p: [f64; 3], radius: f64, lo: [f64; 3], hi: [f64; 3], dim: usize) -> bool {
    (0..dim).all(|a| inside_along(p[a], radius, lo[a], hi[a]))
}

/// Whether `[x − radius, x + radius]` lies inside `[lo, hi]` with a slack of
/// 1e-9·radius: one axis of [`ball_inside`].
#[inline]
pub fn inside_along(x: f64, radius: f64, lo: f64, hi: f64) -> bool {
    let eps = 1e-9 * radius;
    x - radius >= lo - eps && x + radius <= hi + eps
}
