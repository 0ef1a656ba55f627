//! Kernel gradients of lattice pair offsets, computed once per offset and chunk.
//!
//! On a lattice, the snapped offset of a pair ([`super::lattice_offsets`]) is
//! `x_i − x_j = m · Δx/2` with a small integer vector `m`, the same floating-point
//! numbers in every row, so every pair with the same `m` has bitwise the same kernel
//! gradient `∂W(x_i − x_j, b)/∂x_{i,a}`. A chunk of rows of the assembly keeps one
//! table per curl term, indexed by `m`, and evaluates the kernel the first time an
//! offset is met: the operators are bitwise those of one evaluation per pair, and a
//! nearest-neighbour lattice evaluates a handful of gradients per chunk instead of
//! four per row. Offsets off the lattice (jittered, graded, body-fitted particles)
//! have no `m` and are evaluated per pair as before.

/// Largest table, in entries, a memo keeps (256 KiB of values).
const MAX_ENTRIES: usize = 1 << 15;

/// One term's gradient component per lattice offset `m · Δx/2`, `|m_a| ≤ reach`.
pub(super) struct GradientMemo {
    reach: i64,
    side: usize,
    /// NaN where the offset has not been met yet.
    values: Vec<f64>,
}

impl GradientMemo {
    /// A memo for the offsets within `radius` of half-spacing `half` in `dim`
    /// dimensions, or `None` when their table would exceed [`MAX_ENTRIES`].
    pub(super) fn new(radius: f64, half: f64, dim: usize) -> Option<Self> {
        let reach = (radius / half).ceil() + 1.0;
        if !(reach.is_finite() && reach < 1e4) {
            return None;
        }
        let reach = reach as i64;
        let side = (2 * reach + 1) as usize;
        let len = side.checked_pow(dim as u32)?;
        (len <= MAX_ENTRIES).then(|| GradientMemo {
            reach,
            side,
            values: vec![f64::NAN; len],
        })
    }

    /// The value at offset `m` (first `dim` entries), from `evaluate` the first time
    /// (and every time when `m` is outside the table or the value is NaN).
    #[inline]
    pub(super) fn get(&mut self, m: [i64; 3], dim: usize, evaluate: impl FnOnce() -> f64) -> f64 {
        let mut index = 0usize;
        for &ma in m.iter().take(dim) {
            if ma.abs() > self.reach {
                return evaluate();
            }
            index = index * self.side + (ma + self.reach) as usize;
        }
        let slot = &mut self.values[index];
        if slot.is_nan() {
            *slot = evaluate();
        }
        *slot
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_offset_is_evaluated_once_and_returned_bitwise() {
        let mut memo = GradientMemo::new(0.54, 0.5, 3).expect("small table");
        let mut calls = 0;
        let f = |m: [i64; 3]| (m[0] as f64).sin() + 0.1 * m[1] as f64 - m[2] as f64;
        for _ in 0..3 {
            for m in [[1, 0, 0], [-1, 0, 0], [0, 1, -1], [2, 2, 2], [-2, 0, 1]] {
                let v = memo.get(m, 3, || {
                    calls += 1;
                    f(m)
                });
                assert_eq!(v.to_bits(), f(m).to_bits());
            }
        }
        assert_eq!(calls, 5);
        // Outside the table: evaluated every time.
        let mut outside = 0;
        for _ in 0..2 {
            memo.get([9, 0, 0], 3, || {
                outside += 1;
                1.0
            });
        }
        assert_eq!(outside, 2);
    }

    #[test]
    fn a_table_too_large_is_not_kept() {
        assert!(GradientMemo::new(40.0, 0.5, 3).is_none());
        assert!(GradientMemo::new(40.0, 0.5, 1).is_some());
        assert!(GradientMemo::new(f64::INFINITY, 0.5, 1).is_none());
    }
}
