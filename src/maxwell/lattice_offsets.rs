//! Pair offsets of lattice particles, made the same number in every row.
//!
//! On a generated lattice every particle sits at `origin + (n/2)·Δx` along each axis,
//! so the exact offset of a pair is a multiple of Δx/2. Computed from absolute
//! coordinates, `x_i − x_j` rounds differently from row to row (the coordinates carry
//! a relative rounding of ~1e-16 of their size, not of the offset), and the kernel
//! gradients of two interior rows that should be equal differ in the last bits. The
//! stepping storage then sees distinct value rows where the lattice has one
//! ([`crate::stepper::StencilOperator`] steps a stretch of rows with one value row
//! as a constant-coefficient stencil, but only if the values are bitwise equal). Replacing such an offset by the
//! nearest multiple `m·Δx/2` (computed as `m · (Δx/2)`, the same floating-point number
//! in every row) changes it by at most 1e-9 of Δx/2 and makes equal rows bitwise equal.
//! Offsets farther than that from a multiple of Δx/2 (jittered, graded, body-fitted or
//! file particles) are left as they are.

/// Largest distance, in units of Δx/2, at which an offset is taken as a lattice offset.
pub const LATTICE_OFFSET_TOLERANCE: f64 = 1e-9;

/// `d` with every component within [`LATTICE_OFFSET_TOLERANCE`]·Δx/2 of a multiple of
/// Δx/2 replaced by that multiple (`half = Δx/2`).
#[inline]
pub fn snap_lattice_offset(mut d: [f64; 3], dim: usize, half: f64) -> [f64; 3] {
    for c in d.iter_mut().take(dim) {
        let m = nearest_integer(*c / half);
        if (*c - m * half).abs() <= LATTICE_OFFSET_TOLERANCE * half {
            *c = m * half;
        }
    }
    d
}

/// An integer within ½ of `q` (the nearest one except possibly at a tie), in inline
/// instructions: `f64::round` is a call into libm on baseline x86-64, once per pair
/// offset component in the assembly. Where it matters here, within 1e-9 of an
/// integer, it is the nearest integer; `q` itself when `|q| ≥ 2⁵²`, where every
/// double is an integer.
#[inline]
fn nearest_integer(q: f64) -> f64 {
    if q.abs() < 4_503_599_627_370_496.0 {
        (q + 0.5f64.copysign(q)) as i64 as f64
    } else {
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_of_lattice_rows_become_the_same_number() {
        // Two pairs whose exact offset is 1.5 Δx, at very different absolute positions.
        let dx = 0.1;
        let a = 1000.0 * dx + 0.5 * dx - (998.0 * dx);
        let b = 3.0 * dx + 0.5 * dx - (1.0 * dx);
        let sa = snap_lattice_offset([a, 0.0, 0.0], 1, 0.5 * dx);
        let sb = snap_lattice_offset([b, 0.0, 0.0], 1, 0.5 * dx);
        assert_eq!(sa[0].to_bits(), sb[0].to_bits(), "{} vs {}", sa[0], sb[0]);
        assert!((sa[0] - 2.5 * dx).abs() < 1e-15);
    }

    #[test]
    fn the_nearest_integer_matches_round_near_integers() {
        for q in [
            0.0,
            1e-10,
            -1e-10,
            3.0 - 1e-10,
            -7.0 + 1e-11,
            2.5e9 + 1e-7,
            1e17,
            -1e17,
        ] {
            assert_eq!(nearest_integer(q), q.round(), "{q}");
        }
        for q in [0.3, -0.3, 4.7, -4.7, 1e6 + 0.49] {
            assert!((nearest_integer(q) - q).abs() <= 0.5, "{q}");
        }
    }

    #[test]
    fn an_offset_off_the_lattice_is_kept() {
        let d = [0.123_456_7, -0.05, 0.0];
        let s = snap_lattice_offset(d, 2, 0.05);
        assert_eq!(s[0], d[0]);
        assert_eq!(s[1], -0.05);
    }
}
