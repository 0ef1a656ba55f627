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

use crate::particles::nearest_integer;

/// Largest distance, in units of Δx/2, at which an offset is taken as a lattice offset.
pub const LATTICE_OFFSET_TOLERANCE: f64 = 1e-9;

/// `d` with every component within [`LATTICE_OFFSET_TOLERANCE`]·Δx/2 of a multiple of
/// Δx/2 replaced by that multiple (`half = Δx/2`).
#[inline]
pub fn snap_lattice_offset(d: [f64; 3], dim: usize, half: f64) -> [f64; 3] {
    OffsetSnap::new(half).snap(d, dim).0
}

/// The snapping of [`snap_lattice_offset`] for many offsets of one spacing, with 2/Δx
/// computed once.
///
/// The multiple is found from `d · (2/Δx)` rather than the quotient `d / (Δx/2)`: the
/// two differ by a rounding unit or two, which moves the nearest integer only within a
/// few units of a tie (half-way between multiples), where neither is within the
/// tolerance and the component is kept either way. The snapped offsets are therefore
/// those of the quotient, bitwise (tested).
#[derive(Debug, Clone, Copy)]
pub struct OffsetSnap {
    half: f64,
    inverse_half: f64,
}

impl OffsetSnap {
    /// For the half-spacing `half = Δx/2`.
    pub fn new(half: f64) -> Self {
        OffsetSnap {
            half,
            inverse_half: 1.0 / half,
        }
    }

    /// `d` snapped as [`snap_lattice_offset`] does, and the multiples `m_a` (the
    /// snapped `d_a = m_a · Δx/2`) when every one of the first `dim` components was
    /// snapped.
    #[inline]
    pub fn snap(&self, mut d: [f64; 3], dim: usize) -> ([f64; 3], Option<[i64; 3]>) {
        let mut multiples = [0i64; 3];
        let mut all = true;
        for (c, n) in d.iter_mut().zip(multiples.iter_mut()).take(dim) {
            let m = nearest_integer(*c * self.inverse_half);
            if (*c - m * self.half).abs() <= LATTICE_OFFSET_TOLERANCE * self.half {
                *c = m * self.half;
                *n = m as i64;
            } else {
                all = false;
            }
        }
        (d, all.then_some(multiples))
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
    fn the_reciprocal_snaps_as_the_quotient_does() {
        // Near multiples, near ties and far from both, over many magnitudes.
        let half = 0.05;
        let mut x = 1.0e-3f64;
        while x < 1e3 {
            for c in [x, -x, 0.5 * half * (2.0 * (x / half).round() + 1.0)] {
                let d = [c, 3.0 * half + 1e-13, -c * 0.37];
                let (s, m) = OffsetSnap::new(half).snap(d, 3);
                let mut q = d;
                for v in q.iter_mut() {
                    let n = nearest_integer(*v / half);
                    if (*v - n * half).abs() <= LATTICE_OFFSET_TOLERANCE * half {
                        *v = n * half;
                    }
                }
                for a in 0..3 {
                    assert_eq!(s[a].to_bits(), q[a].to_bits(), "{d:?}");
                }
                if let Some(m) = m {
                    for a in 0..3 {
                        assert_eq!(s[a], m[a] as f64 * half);
                    }
                }
            }
            x *= 1.013;
        }
        let (_, m) = OffsetSnap::new(half).snap([2.0 * half, -half, 0.0], 3);
        assert_eq!(m, Some([2, -1, 0]));
        let (_, m) = OffsetSnap::new(half).snap([2.0 * half, 0.3 * half, 0.0], 3);
        assert_eq!(m, None);
    }

    #[test]
    fn an_offset_off_the_lattice_is_kept() {
        let d = [0.123_456_7, -0.05, 0.0];
        let s = snap_lattice_offset(d, 2, 0.05);
        assert_eq!(s[0], d[0]);
        assert_eq!(s[1], -0.05);
    }
}
