//! A lossless compressed operator for stepping: runs of rows that share one pattern
//! of relative column offsets, with their value rows from a dictionary.
//!
//! On a lattice, an interior line of rows of C_EH or C_HE has the same relative column
//! offsets `o_k = j_k − i` in every row; the offsets shift only where a line ends. The
//! values of those rows are the same up to the rounding of the assembly (coordinates
//! are absolute, so `x_i − x_j` rounds differently from row to row): a few distinct
//! value rows per pattern. A run `i ∈ [s, s + n)` is stored as `(s, n, pattern id)`,
//! each distinct pattern and each bitwise-distinct value row once, and per row the
//! 4-byte start of its value row, so a run row moves 4 matrix bytes instead of the
//! CSR's 12 per nonzero plus 8 per row pointer:
//!
//! ```text
//! y_i ← y_i + Σ_k v_{i,k} · x_{i + o_k}     (k in the CSR row's column order)
//! ```
//!
//! Rows that are not in a run of at least [`MIN_RUN`] rows stay in the CSR matrix
//! (the remainder). The run kernel evaluates [`LANES`] consecutive rows at once: for
//! each pattern entry k it reads `x[i + o_k .. i + o_k + LANES]`, contiguous memory,
//! and updates one accumulator per row, a fixed-width loop the compiler vectorises.
//! Every row's sum is formed in the CSR kernel's order (start at 0, add `v_k · x_j` in
//! column order, then add the sum to `y_i`), with no fused multiply–add, so the fields
//! are bitwise equal to those of plain CSR stepping.

use super::spmv::{rows_add, split};
use super::SpmvKernel;
use crate::operator::SparseMatrix;
use std::collections::HashMap;

/// Shortest run of rows stored by stencil; shorter ones stay CSR.
pub const MIN_RUN: usize = 8;

/// Rows evaluated together by the run kernel (one accumulator per row).
pub const LANES: usize = 8;

/// Marks a piece of CSR rows.
const CSR_PIECE: u32 = u32::MAX;

/// Consecutive rows `start .. start + len`, all with the stencil `stencil` or, if it
/// is [`CSR_PIECE`], in the CSR remainder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Piece {
    start: u32,
    len: u32,
    stencil: u32,
}

impl Piece {
    fn end(&self) -> usize {
        (self.start + self.len) as usize
    }
}

/// The operator as runs of shared offset patterns plus a CSR remainder.
///
/// # Invariants
/// The pieces cover `0..rows` in order without gaps or overlaps; pattern `s` has the
/// entries `stencil_start[s] .. stencil_start[s + 1]` of `offsets`; row `i` of a run
/// of pattern `s` has the values `values[value_start[i] ..][..len(s)]`; for every
/// such row, `i + offsets[k]` is a valid column (a column of row `i` of the matrix the
/// operator was built from).
#[derive(Debug, Clone)]
pub struct StencilOperator {
    rows: usize,
    cols: usize,
    nnz: usize,
    pieces: Vec<Piece>,
    stencil_start: Vec<usize>,
    offsets: Vec<isize>,
    values: Vec<f64>,
    value_start: Vec<u32>,
    value_rows: usize,
    run_rows: usize,
    run_nnz: usize,
}

/// Whether row `j` has the same relative offsets as row `i`.
fn same_offsets(ptr: &[usize], idx: &[u32], i: usize, j: usize) -> bool {
    let (a, b) = (&idx[ptr[i]..ptr[i + 1]], &idx[ptr[j]..ptr[j + 1]]);
    let shift = j as i64 - i as i64;
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(&ca, &cb)| i64::from(cb) - i64::from(ca) == shift)
}

impl StencilOperator {
    /// Splits the rows of `a` into offset-pattern runs and CSR pieces.
    ///
    /// # Panics
    /// If `a` has more than `u32::MAX` rows.
    pub fn build(a: &SparseMatrix) -> Self {
        let rows = a.rows();
        assert!(rows < u32::MAX as usize, "stencil operator: too many rows");
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let (idx, val) = (a.indices(), a.data());
        let mut patterns: HashMap<Vec<isize>, u32> = HashMap::new();
        let mut value_rows: HashMap<Vec<u64>, u32> = HashMap::new();
        let mut op = StencilOperator {
            rows,
            cols: a.cols(),
            nnz: a.nnz(),
            pieces: Vec::new(),
            stencil_start: vec![0],
            offsets: Vec::new(),
            values: Vec::new(),
            value_start: vec![0; rows],
            value_rows: 0,
            run_rows: 0,
            run_nnz: 0,
        };
        let mut i = 0;
        while i < rows {
            let mut j = i + 1;
            while j < rows && same_offsets(ptr, idx, i, j) {
                j += 1;
            }
            let len = j - i;
            let (s, e) = (ptr[i], ptr[i + 1]);
            // Value starts must fit u32.
            let fits = op.values.len() + len * (e - s) < u32::MAX as usize;
            if len >= MIN_RUN && fits {
                let offs: Vec<isize> = idx[s..e].iter().map(|&c| c as isize - i as isize).collect();
                let next = (op.stencil_start.len() - 1) as u32;
                let id = *patterns.entry(offs.clone()).or_insert_with(|| {
                    op.offsets.extend_from_slice(&offs);
                    op.stencil_start.push(op.offsets.len());
                    next
                });
                for r in i..j {
                    let row = &val[ptr[r]..ptr[r + 1]];
                    let key: Vec<u64> = row.iter().map(|v| v.to_bits()).collect();
                    let at = op.values.len() as u32;
                    let start = *value_rows.entry(key).or_insert_with(|| {
                        op.values.extend_from_slice(row);
                        at
                    });
                    op.value_start[r] = start;
                }
                op.pieces.push(Piece {
                    start: i as u32,
                    len: len as u32,
                    stencil: id,
                });
                op.run_rows += len;
                op.run_nnz += len * (e - s);
            } else {
                match op.pieces.last_mut() {
                    Some(p) if p.stencil == CSR_PIECE => p.len += len as u32,
                    _ => op.pieces.push(Piece {
                        start: i as u32,
                        len: len as u32,
                        stencil: CSR_PIECE,
                    }),
                }
            }
            i = j;
        }
        op.value_rows = value_rows.len();
        op
    }

    /// Number of distinct offset patterns.
    pub fn stencils(&self) -> usize {
        self.stencil_start.len() - 1
    }

    /// Number of bitwise-distinct value rows of the runs.
    pub fn value_rows(&self) -> usize {
        self.value_rows
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.pieces
            .iter()
            .filter(|p| p.stencil != CSR_PIECE)
            .count()
    }

    /// Rows covered by runs.
    pub fn run_rows(&self) -> usize {
        self.run_rows
    }

    /// Matrix bytes one product reads: the CSR remainder at 12 B per nonzero and 8 B
    /// per row pointer, 4 B per run row (its value start), 12 B per piece, 8 B per
    /// pattern entry and per stored value.
    pub fn matrix_bytes(&self) -> f64 {
        let csr_rows = self.rows - self.run_rows;
        let csr_nnz = self.nnz - self.run_nnz;
        12.0 * csr_nnz as f64
            + 8.0 * csr_rows as f64
            + 4.0 * self.run_rows as f64
            + 12.0 * self.pieces.len() as f64
            + 8.0 * (self.offsets.len() + self.values.len()) as f64
    }

    /// `y ← y + A·x` with `A` the matrix the operator was built from (its CSR rows
    /// serve the remainder), in parallel over the row partition of `kernel`; returns
    /// the sum of the updated entries (the non-finite guard, see
    /// [`SpmvKernel::apply_add`]).
    ///
    /// # Panics
    /// If the shapes do not match those of the matrix the operator was built from.
    pub fn apply_add(
        &self,
        kernel: &SpmvKernel,
        a: &SparseMatrix,
        x: &[f64],
        y: &mut [f64],
    ) -> f64 {
        assert!(
            a.rows() == self.rows && a.cols() == self.cols && a.nnz() == self.nnz,
            "stencil operator: matrix shape"
        );
        assert_eq!(x.len(), self.cols, "spmv: x length");
        assert_eq!(y.len(), self.rows, "spmv: y length");
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let (idx, val) = (a.indices(), a.data());
        split(kernel.partition().bounds(), y, &|first, ys| {
            let end = first + ys.len();
            let mut p = self.pieces.partition_point(|p| p.end() <= first);
            let mut sum = 0.0;
            while p < self.pieces.len() && (self.pieces[p].start as usize) < end {
                let piece = self.pieces[p];
                let s = (piece.start as usize).max(first);
                let e = piece.end().min(end);
                let part = &mut ys[s - first..e - first];
                sum += if piece.stencil == CSR_PIECE {
                    rows_add(ptr, idx, val, x, s, part)
                } else {
                    let k = piece.stencil as usize;
                    let offs = &self.offsets[self.stencil_start[k]..self.stencil_start[k + 1]];
                    run_add(offs, &self.values, &self.value_start[s..e], x, s, part)
                };
                p += 1;
            }
            sum
        })
    }
}

/// Rows `first .. first + ys.len()` of one run: `y_i += Σ_k v_{i,k} x_{i+o_k}` with
/// `v_{i,k} = values[starts[i − first] + k]`, [`LANES`] rows at a time, each row
/// summed in `k` order from 0 (the CSR order). Returns the sum of the updated entries.
#[inline]
fn run_add(
    offs: &[isize],
    values: &[f64],
    starts: &[u32],
    x: &[f64],
    first: usize,
    ys: &mut [f64],
) -> f64 {
    let w = offs.len();
    let mut sums = [0.0f64; LANES];
    let mut chunks = ys.chunks_exact_mut(LANES);
    let mut row = first;
    let mut st = starts.chunks_exact(LANES);
    for (yc, sc) in (&mut chunks).zip(&mut st) {
        let mut acc = [0.0f64; LANES];
        let mut vrow = [&values[..0]; LANES];
        for l in 0..LANES {
            let s = sc[l] as usize;
            vrow[l] = &values[s..s + w];
        }
        for (k, &o) in offs.iter().enumerate() {
            let j = (row as isize + o) as usize;
            let xs: &[f64; LANES] = x[j..j + LANES].try_into().expect("lane width");
            for l in 0..LANES {
                acc[l] += vrow[l][k] * xs[l];
            }
        }
        for l in 0..LANES {
            yc[l] += acc[l];
            sums[l] += yc[l];
        }
        row += LANES;
    }
    let mut sum: f64 = sums.iter().sum();
    for (y, &s) in chunks.into_remainder().iter_mut().zip(st.remainder()) {
        let v = &values[s as usize..s as usize + w];
        let mut acc = 0.0;
        for (&o, &vk) in offs.iter().zip(v) {
            acc += vk * x[(row as isize + o) as usize];
        }
        *y += acc;
        sum += *y;
        row += 1;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprs::TriMatI;

    /// A 1-D difference operator on `n` rows with a boundary row at each end.
    fn difference(n: usize) -> SparseMatrix {
        let mut t = TriMatI::<f64, u32>::new((n, n + 1));
        for i in 0..n {
            t.add_triplet(i, i, -1.0 / 3.0);
            t.add_triplet(i, i + 1, 1.0 / 3.0);
        }
        t.add_triplet(0, 1, 0.5);
        t.add_triplet(n - 1, n - 1, 0.25);
        t.to_csr()
    }

    #[test]
    fn a_line_forms_one_run_and_products_match_csr_bitwise() {
        let a = difference(101);
        let op = StencilOperator::build(&a);
        // One offset pattern; the end rows' values differ from the interior's.
        assert_eq!(op.stencils(), 1);
        assert_eq!(op.value_rows(), 3);
        assert_eq!(op.runs(), 1);
        assert_eq!(op.run_rows(), 101);
        let x: Vec<f64> = (0..102).map(|i| (i as f64 * 0.37).sin()).collect();
        let kernel = SpmvKernel::new(&a);
        let mut y_csr: Vec<f64> = (0..101).map(|i| i as f64 * 1e-3).collect();
        let mut y_st = y_csr.clone();
        let s_csr = kernel.apply_add(&a, &x, &mut y_csr);
        let s_st = op.apply_add(&kernel, &a, &x, &mut y_st);
        assert_eq!(y_csr, y_st);
        assert!((s_csr - s_st).abs() <= 1e-12 * s_csr.abs().max(1.0));
    }

    #[test]
    fn short_runs_stay_csr() {
        let a = difference(MIN_RUN - 1);
        let op = StencilOperator::build(&a);
        assert_eq!(op.runs(), 0);
        assert_eq!(
            op.matrix_bytes(),
            12.0 * a.nnz() as f64 + 8.0 * a.rows() as f64 + 12.0
        );
    }
}
