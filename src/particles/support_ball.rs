//! Whether a particle's support ball lies inside a box: the test that separates
//! interior rows (full kernel support) from boundary rows.

/// Whether the support ball of radius `radius` around `p` lies inside the box
/// `[lo, hi]` (first `dim` axes), with a relative slack of 1e-9·radius.
pub fn ball_inside(p: [f64; 3], radius: f64, lo: [f64; 3], hi: [f64; 3], dim: usize) -> bool {
    let eps = 1e-9 * radius;
    (0..dim).all(|a| p[a] - radius >= lo[a] - eps && p[a] + radius <= hi[a] + eps)
}
