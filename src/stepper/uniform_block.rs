//! The run kernel for a block of rows that share one value row: a constant-coefficient
//! stencil, evaluated across rows.
//!
//! On a lattice almost every run row of C_EH and C_HE has the same values as its
//! neighbours (`src/maxwell/lattice_offsets.rs` makes them bitwise equal), so a block
//! of rows `i ∈ [r, r + n)` with the value row `v` is
//!
//! ```text
//! a_i = Σ_k v_k · x_{i + o_k}      (k in the CSR column order, a_i starting at 0)
//! y_i ← y_i + a_i
//! ```
//!
//! evaluated across rows: for a pattern of up to eight entries, chunk by chunk of 16
//! rows with the 16 sums in registers (`for k { a[c..c+16] += v_k · x[c + o_k ..][..16] }`,
//! the pattern length a compile-time constant), for longer patterns entry by entry
//! over the whole block with the sums in an L1 block. Both are contiguous
//! multiply-adds the compiler vectorises across rows. Each row's additions happen in
//! the same order as the CSR kernel's, and there is no fused multiply–add, so the
//! result is bitwise the CSR product. On x86-64 the loops are also compiled for AVX2
//! (4 doubles per instruction instead of SSE2's 2) and chosen at run time when the CPU has
//! it; AVX2's `vmulpd`/`vaddpd` round exactly as SSE2's `mulpd`/`addpd` do.

use super::spmv::Gather;

/// Most rows in one block (the accumulator is `BLOCK` doubles on the stack, 2 KiB).
pub(super) const BLOCK: usize = 256;

/// Lanes of the partial sums of the updated entries (breaks the add chain).
const SUM_LANES: usize = 8;

/// `y_i ← y_i + Σ_k v_k x_{r+i+o_k}` for the block's rows `i = 0 .. ys.len()`, where
/// `values[k] = v_k` and `offs[k] = o_k`; returns the sum of the updated entries.
///
/// # Panics
/// If `ys` is longer than [`BLOCK`], `values` and `offs` differ in length, or a
/// column falls outside `x`.
pub(super) fn uniform_block_add<X: Gather + ?Sized>(
    values: &[f64],
    offs: &[isize],
    x: &X,
    r: usize,
    ys: &mut [f64],
) -> f64 {
    assert!(ys.len() <= BLOCK, "uniform block: {} rows", ys.len());
    assert_eq!(values.len(), offs.len(), "uniform block: pattern length");
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (just checked).
            return unsafe { block_add_avx2(values, offs, x, r, ys) };
        }
    }
    block_add(values, offs, x, r, ys)
}

/// [`block_add`] compiled with AVX2 enabled.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn block_add_avx2<X: Gather + ?Sized>(
    values: &[f64],
    offs: &[isize],
    x: &X,
    r: usize,
    ys: &mut [f64],
) -> f64 {
    block_add(values, offs, x, r, ys)
}

/// The block product, in the order the module doc gives: patterns of up to eight
/// entries by [`register_block_add`], longer ones by
/// [`accumulator_block_add`].
#[inline(always)]
fn block_add<X: Gather + ?Sized>(
    values: &[f64],
    offs: &[isize],
    x: &X,
    r: usize,
    ys: &mut [f64],
) -> f64 {
    let n = ys.len();
    let window = |k: usize| {
        let start = usize::try_from(r as isize + offs[k]).expect("uniform block: a column below 0");
        x.window(start, n)
    };
    macro_rules! registers {
        ($w:literal) => {{
            let v: [f64; $w] = std::array::from_fn(|k| values[k]);
            let xs: [&[f64]; $w] = std::array::from_fn(window);
            register_block_add::<$w>(&v, &xs, ys)
        }};
    }
    match offs.len() {
        0 => ys.iter().sum(),
        1 => registers!(1),
        2 => registers!(2),
        3 => registers!(3),
        4 => registers!(4),
        5 => registers!(5),
        6 => registers!(6),
        7 => registers!(7),
        8 => registers!(8),
        _ => accumulator_block_add(values, window, ys),
    }
}

/// Rows per chunk of [`register_block_add`]: its accumulators (four AVX2 registers).
const CHUNK: usize = 16;

/// A pattern of `W` entries: for each chunk of [`CHUNK`] rows, the accumulators stay
/// in registers while the `W` entries are added (`xs[k]` is `x[r + o_k ..][..n]`).
#[inline(always)]
fn register_block_add<const W: usize>(v: &[f64; W], xs: &[&[f64]; W], ys: &mut [f64]) -> f64 {
    let n = ys.len();
    let full = n / CHUNK * CHUNK;
    let mut sums = [0.0f64; CHUNK];
    for c in (0..full).step_by(CHUNK) {
        let mut acc = [0.0f64; CHUNK];
        for k in 0..W {
            let xk = &xs[k][c..c + CHUNK];
            for l in 0..CHUNK {
                acc[l] += v[k] * xk[l];
            }
        }
        let yc = &mut ys[c..c + CHUNK];
        for l in 0..CHUNK {
            yc[l] += acc[l];
            sums[l] += yc[l];
        }
    }
    let mut sum: f64 = sums.iter().sum();
    for i in full..n {
        let mut a = 0.0;
        for k in 0..W {
            a += v[k] * xs[k][i];
        }
        ys[i] += a;
        sum += ys[i];
    }
    sum
}

/// Any pattern length: the pattern entries in turn over the whole block, the
/// accumulator block (at most [`BLOCK`] doubles) in L1 (`window(k)` is
/// `x[r + o_k ..][..n]`; nothing is allocated).
#[inline(always)]
fn accumulator_block_add<'x>(
    values: &[f64],
    window: impl Fn(usize) -> &'x [f64],
    ys: &mut [f64],
) -> f64 {
    let n = ys.len();
    let mut acc = [0.0f64; BLOCK];
    let acc = &mut acc[..n];
    for (k, &v) in values.iter().enumerate() {
        for (a, &xj) in acc.iter_mut().zip(&window(k)[..n]) {
            *a += v * xj;
        }
    }
    let mut sums = [0.0f64; SUM_LANES];
    let mut yc = ys.chunks_exact_mut(SUM_LANES);
    let mut ac = acc.chunks_exact(SUM_LANES);
    for (y, a) in (&mut yc).zip(&mut ac) {
        for l in 0..SUM_LANES {
            y[l] += a[l];
            sums[l] += y[l];
        }
    }
    let mut sum: f64 = sums.iter().sum();
    for (y, &a) in yc.into_remainder().iter_mut().zip(ac.remainder()) {
        *y += a;
        sum += *y;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_is_bitwise_the_row_by_row_sum() {
        let x: Vec<f64> = (0..400)
            .map(|i| ((i * 7919) % 1000) as f64 * 1e-3 - 0.37)
            .collect();
        let all_offs = [3isize, 0, 57, 11, 1, 2, 90, 4, 5, 6, 80];
        let all_values = [
            0.3, -1.7e-3, 2.5, -0.9, 1.1, 0.7, -2.0, 0.25, 3.0, -0.5, 1.5,
        ];
        for (w, n) in
            (0..=all_offs.len()).flat_map(|w| [1usize, 7, 16, 17, 100, BLOCK].map(|n| (w, n)))
        {
            let (offs, values) = (&all_offs[..w], &all_values[..w]);
            let mut y: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
            let mut expect = y.clone();
            let mut expect_sum = 0.0;
            for (i, e) in expect.iter_mut().enumerate() {
                let mut a = 0.0;
                for (&o, &v) in offs.iter().zip(values) {
                    a += v * x[o as usize + i];
                }
                *e += a;
                expect_sum += *e;
            }
            let sum = uniform_block_add(values, offs, &x[..], 0, &mut y);
            for (a, b) in y.iter().zip(&expect) {
                assert_eq!(a.to_bits(), b.to_bits(), "w = {w}, n = {n}");
            }
            assert!((sum - expect_sum).abs() <= 1e-12 * expect_sum.abs().max(1.0));
        }
    }
}
