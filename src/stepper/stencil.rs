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
//! Rows that are not in a run of at least [`MIN_RUN`] rows stay CSR: the operator
//! keeps its own copy of those rows (the remainder, indexed by remainder row, so the
//! run rows cost no row pointer), and the full matrix is not needed after the build
//! ([`StencilOperator::build_from`] consumes it; [`StencilOperator::to_csr`] gives it
//! back, bitwise). A stretch of at least [`LANES`] run rows that share one value row
//! (nearly every run row on a lattice) is a piece of its own, evaluated as a
//! constant-coefficient stencil over blocks of rows ([`super::uniform_block`]); it
//! reads no per-row value start. The other run rows are evaluated [`LANES`] at a time:
//! for each pattern entry k the kernel reads `x[i + o_k .. i + o_k + LANES]`,
//! contiguous memory, and updates one accumulator per row with that row's value.
//! Every row's sum is formed in the CSR kernel's order (start at 0, add `v_k · x_j` in
//! column order, then add the sum to `y_i`), with no fused multiply–add, so the fields
//! are bitwise equal to those of plain CSR stepping.

use super::spmv::{listed, row_dot, rows_add, split, Gather};
use super::uniform_block::{uniform_block_add, BLOCK};
use super::{SpmvKernel, StencilBuilder};
use crate::operator::{RowBuffer, RowEntries, SparseMatrix};
use std::mem::size_of;

/// Shortest run of rows stored by stencil; shorter ones stay CSR.
pub const MIN_RUN: usize = 8;

/// Rows evaluated together by the run kernel (one accumulator per row).
pub const LANES: usize = 8;

/// The build's map of distinct value rows keeps at most `max(rows / 8, MIN_VALUE_KEYS)`
/// keys: past that, new value rows are stored as they come, undeduplicated, so the
/// map's size is bounded by the rows (the memory estimate, `scene::budget`, counts
/// on it).
pub(super) const MIN_VALUE_KEYS: usize = 16;

/// Marks a piece of CSR rows.
pub(super) const CSR_PIECE: u32 = u32::MAX;

/// Marks a piece of run rows whose value rows differ (each row's start is in
/// `value_start`).
pub(super) const MIXED_VALUES: u32 = u32::MAX;

/// Consecutive rows `start .. start + len`, all with the stencil `stencil` or, if it
/// is [`CSR_PIECE`], in the CSR remainder, where row `start` is remainder row `first`.
/// A piece of run rows that all share one value row (at least [`LANES`] of them) has
/// its start in `values`; otherwise `values` is [`MIXED_VALUES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Piece {
    pub(super) start: u32,
    pub(super) len: u32,
    pub(super) stencil: u32,
    pub(super) first: u32,
    pub(super) values: u32,
}

impl Piece {
    pub(super) fn end(&self) -> usize {
        (self.start + self.len) as usize
    }
}

/// The operator as runs of shared offset patterns plus a CSR remainder.
///
/// # Invariants
/// The pieces cover `0..rows` in order without gaps or overlaps; pattern `s` has the
/// entries `stencil_start[s] .. stencil_start[s + 1]` of `offsets`; row `i` of a run
/// of pattern `s` has the values `values[v ..][..len(s)]`, `v` the piece's `values`
/// when its rows share one value row, else `value_start[first + i − start]` (only
/// the rows of mixed pieces have a value start); for every
/// such row, `i + offsets[k]` is a valid column (a column of row `i` of the matrix the
/// operator was built from). The CSR pieces' rows, in order, are the rows of the
/// remainder `rem_ptr`, `rem_idx`, `rem_val` (once [`StencilOperator::build_from`]
/// has attached it; `rem_ptr` is `[0]` before).
#[derive(Debug, Clone)]
pub struct StencilOperator {
    pub(super) rows: usize,
    pub(super) cols: usize,
    pub(super) nnz: usize,
    pub(super) pieces: Vec<Piece>,
    pub(super) stencil_start: Vec<usize>,
    pub(super) offsets: Vec<isize>,
    pub(super) values: Vec<f64>,
    pub(super) value_start: Vec<u32>,
    pub(super) value_rows: usize,
    pub(super) run_rows: usize,
    pub(super) run_nnz: usize,
    pub(super) rem_ptr: Vec<usize>,
    pub(super) rem_idx: Vec<u32>,
    pub(super) rem_val: Vec<f64>,
}

/// The columns of one row of a [`StencilOperator`]: listed, for a row of the CSR
/// remainder, or as offsets from the row, for a row of a stencil run.
enum RowColumns<'a> {
    Listed(&'a [u32]),
    Offsets(&'a [isize]),
}

impl StencilOperator {
    /// The stencil operator of `a`, keeping a copy of the rows outside runs (the CSR
    /// remainder): `a` itself is not needed afterwards.
    ///
    /// # Panics
    /// If `a` has more than `u32::MAX` rows.
    pub fn build(a: &SparseMatrix) -> Self {
        let mut op = Self::runs_of(a);
        op.attach_remainder(a.indptr().raw_storage(), a.indices(), a.data());
        op
    }

    /// [`StencilOperator::build`] if `accept` takes its runs (see
    /// [`StencilOperator::matrix_bytes`]), else `None` — without copying the rows
    /// outside runs first, so a matrix with few runs costs no second copy.
    ///
    /// # Panics
    /// If `a` has more than `u32::MAX` rows.
    pub fn build_if(
        a: &SparseMatrix,
        accept: impl FnOnce(&StencilOperator) -> bool,
    ) -> Option<Self> {
        let mut op = Self::runs_of(a);
        if !accept(&op) {
            return None;
        }
        op.attach_remainder(a.indptr().raw_storage(), a.indices(), a.data());
        Some(op)
    }

    /// The stencil operator of `a` if `accept` takes its runs (see
    /// [`StencilOperator::matrix_bytes`]), else `a` back untouched. On acceptance `a`
    /// is consumed: its column indices and values are compacted in place into the
    /// remainder, so the build never holds two copies of the CSR arrays.
    ///
    /// # Panics
    /// If `a` has more than `u32::MAX` rows.
    pub fn build_from(
        a: SparseMatrix,
        accept: impl FnOnce(&StencilOperator) -> bool,
    ) -> std::result::Result<Self, SparseMatrix> {
        let mut op = Self::runs_of(&a);
        if !accept(&op) {
            return Err(a);
        }
        let (ptr, mut idx, mut val) = a.into_raw_storage();
        // Move the entries of the CSR pieces to the front (they only move down).
        let mut kept = 0;
        for p in op.pieces.iter().filter(|p| p.stencil == CSR_PIECE) {
            let (s, e) = (ptr[p.start as usize], ptr[p.end()]);
            idx.copy_within(s..e, kept);
            val.copy_within(s..e, kept);
            kept += e - s;
        }
        idx.truncate(kept);
        val.truncate(kept);
        idx.shrink_to_fit();
        val.shrink_to_fit();
        op.rem_ptr = Vec::with_capacity(op.rows - op.run_rows + 1);
        op.rem_ptr.push(0);
        for p in op.pieces.iter().filter(|p| p.stencil == CSR_PIECE) {
            for r in p.start as usize..p.end() {
                let last = *op.rem_ptr.last().expect("rem_ptr starts with 0");
                op.rem_ptr.push(last + ptr[r + 1] - ptr[r]);
            }
        }
        op.rem_idx = idx;
        op.rem_val = val;
        Ok(op)
    }

    /// Copies the rows of the CSR pieces of the matrix `(ptr, idx, val)` into the
    /// remainder.
    fn attach_remainder(&mut self, ptr: &[usize], idx: &[u32], val: &[f64]) {
        let csr_nnz = self.nnz - self.run_nnz;
        let mut rem_ptr = Vec::with_capacity(self.rows - self.run_rows + 1);
        rem_ptr.push(0);
        let (mut rem_idx, mut rem_val) = (Vec::with_capacity(csr_nnz), Vec::with_capacity(csr_nnz));
        for p in self.pieces.iter().filter(|p| p.stencil == CSR_PIECE) {
            let (s, e) = (ptr[p.start as usize], ptr[p.end()]);
            rem_idx.extend_from_slice(&idx[s..e]);
            rem_val.extend_from_slice(&val[s..e]);
            for r in p.start as usize..p.end() {
                rem_ptr.push(rem_ptr[rem_ptr.len() - 1] + ptr[r + 1] - ptr[r]);
            }
        }
        (self.rem_ptr, self.rem_idx, self.rem_val) = (rem_ptr, rem_idx, rem_val);
    }

    /// The runs and pieces of `a`, without the remainder.
    fn runs_of(a: &SparseMatrix) -> Self {
        let mut builder = StencilBuilder::new(a.rows(), a.cols());
        let ptr = a.indptr();
        builder.scan(ptr.raw_storage(), a.indices(), a.data(), false);
        builder.finish()
    }

    /// The empty operator of shape `rows × cols` that [`StencilBuilder`] fills.
    pub(super) fn empty(rows: usize, cols: usize) -> Self {
        assert!(rows < u32::MAX as usize, "stencil operator: too many rows");
        StencilOperator {
            rows,
            cols,
            nnz: 0,
            pieces: Vec::new(),
            stencil_start: vec![0],
            offsets: Vec::new(),
            values: Vec::new(),
            value_start: Vec::new(),
            value_rows: 0,
            run_rows: 0,
            run_nnz: 0,
            rem_ptr: vec![0],
            rem_idx: Vec::new(),
            rem_val: Vec::new(),
        }
    }

    /// Start in `values` of the value row of row `i` of `piece`.
    #[inline]
    fn value_row(&self, piece: &Piece, i: usize) -> usize {
        if piece.values == MIXED_VALUES {
            self.value_start[piece.first as usize + i - piece.start as usize] as usize
        } else {
            piece.values as usize
        }
    }

    /// Multiplies every value by `s` (as [`crate::maxwell::CurlOperators::set_dt`]
    /// does to the CSR values, so the products stay bitwise those of the scaled
    /// matrix).
    pub fn scale_values(&mut self, s: f64) {
        self.values.iter_mut().for_each(|v| *v *= s);
        self.rem_val.iter_mut().for_each(|v| *v *= s);
    }

    /// `max_i Σ_j |a_ij|`, the ∞-norm, each row summed in the CSR order.
    pub fn max_abs_row_sum(&self) -> f64 {
        let mut best = 0.0f64;
        let sum = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
        for p in &self.pieces {
            if p.stencil == CSR_PIECE {
                for r in p.first as usize..p.first as usize + p.len as usize {
                    best = best.max(sum(&self.rem_val[self.rem_ptr[r]..self.rem_ptr[r + 1]]));
                }
            } else {
                let w = self.stencil_start[p.stencil as usize + 1]
                    - self.stencil_start[p.stencil as usize];
                let rows = if p.values == MIXED_VALUES { p.len } else { 1 };
                for i in p.start as usize..p.start as usize + rows as usize {
                    let v = self.value_row(p, i);
                    best = best.max(sum(&self.values[v..v + w]));
                }
            }
        }
        best
    }

    /// Stored entries before each piece, and the total last (one more entry than
    /// pieces): the index [`StencilOperator::row_at_nnz`] searches.
    pub fn piece_nnz_prefix(&self) -> Vec<usize> {
        let mut prefix = Vec::with_capacity(self.pieces.len() + 1);
        let mut before = 0;
        prefix.push(0);
        for p in &self.pieces {
            before += if p.stencil == CSR_PIECE {
                let r = p.first as usize;
                self.rem_ptr[r + p.len as usize] - self.rem_ptr[r]
            } else {
                self.pattern_len(p) * p.len as usize
            };
            prefix.push(before);
        }
        prefix
    }

    /// Entries of every row of the run piece `p`.
    fn pattern_len(&self, p: &Piece) -> usize {
        self.stencil_start[p.stencil as usize + 1] - self.stencil_start[p.stencil as usize]
    }

    /// The first row `r` with at least `want` stored entries in rows `0..r` (the
    /// row count if there is none), with `prefix` from
    /// [`StencilOperator::piece_nnz_prefix`]: the row-partition search of
    /// [`super::spmv::RowPartition`] on CSR row pointers, in O(log rows).
    pub fn row_at_nnz(&self, prefix: &[usize], want: usize) -> usize {
        let idx = prefix.partition_point(|&x| x < want);
        if idx == 0 {
            return 0;
        }
        if idx > self.pieces.len() {
            return self.rows;
        }
        // The answer lies after the start of piece idx − 1, at the latest at its end.
        let p = &self.pieces[idx - 1];
        let need = want - prefix[idx - 1];
        let start = p.start as usize;
        let within = if p.stencil == CSR_PIECE {
            let r = p.first as usize;
            let ptr = &self.rem_ptr[r..=r + p.len as usize];
            ptr.partition_point(|&x| x - ptr[0] < need)
        } else {
            match self.pattern_len(p) {
                0 => p.len as usize,
                w => need.div_ceil(w),
            }
        };
        start + within.min(p.len as usize)
    }

    /// Rows of the operator.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns of the operator.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Nonzeros of the matrix the operator was built from.
    pub fn nnz(&self) -> usize {
        self.nnz
    }

    /// Bytes the operator holds: every array at its allocated capacity (pieces,
    /// patterns, distinct value rows, per-row value starts and the CSR remainder).
    pub fn held_bytes(&self) -> usize {
        self.pieces.capacity() * size_of::<Piece>()
            + self.stencil_start.capacity() * size_of::<usize>()
            + self.offsets.capacity() * size_of::<isize>()
            + self.values.capacity() * size_of::<f64>()
            + self.value_start.capacity() * size_of::<u32>()
            + self.rem_ptr.capacity() * size_of::<usize>()
            + self.rem_idx.capacity() * size_of::<u32>()
            + self.rem_val.capacity() * size_of::<f64>()
    }

    /// Index of the piece that holds row `i`.
    fn piece_of(&self, i: usize) -> usize {
        self.pieces.partition_point(|p| p.end() <= i)
    }

    /// The columns of row `i`, which piece `p` holds.
    fn columns_in(&self, p: Piece, i: usize) -> RowColumns<'_> {
        if p.stencil == CSR_PIECE {
            let r = p.first as usize + i - p.start as usize;
            RowColumns::Listed(&self.rem_idx[self.rem_ptr[r]..self.rem_ptr[r + 1]])
        } else {
            let k = p.stencil as usize;
            RowColumns::Offsets(&self.offsets[self.stencil_start[k]..self.stencil_start[k + 1]])
        }
    }

    /// Number of stored entries of row `i`.
    pub fn row_len(&self, i: usize) -> usize {
        match self.columns_in(self.pieces[self.piece_of(i)], i) {
            RowColumns::Listed(c) => c.len(),
            RowColumns::Offsets(o) => o.len(),
        }
    }

    /// Index of the piece that holds row `i`, looked up first at `*hint` and the
    /// piece after it (where consecutive lookups land), then by bisection; `*hint`
    /// becomes the answer.
    fn piece_near(&self, i: usize, hint: &mut usize) -> usize {
        let holds = |p: usize| {
            self.pieces
                .get(p)
                .is_some_and(|q| q.start as usize <= i && i < q.end())
        };
        let p = if holds(*hint) {
            *hint
        } else if holds(*hint + 1) {
            *hint + 1
        } else {
            self.piece_of(i)
        };
        *hint = p;
        p
    }

    /// Calls `f(column)` for the stored entries of row `i`, in the CSR order.
    /// `hint` is the index of the piece of the previous lookup (start at 0): the
    /// piece holding row `i` is looked up there and at the next piece first, then by
    /// bisection, and `hint` becomes it.
    pub fn for_each_column_of_row(&self, i: usize, hint: &mut usize, f: &mut dyn FnMut(u32)) {
        match self.columns_in(self.pieces[self.piece_near(i, hint)], i) {
            RowColumns::Listed(c) => c.iter().for_each(|&j| f(j)),
            RowColumns::Offsets(o) => o.iter().for_each(|&o| f((i as isize + o) as u32)),
        }
    }

    /// Whether row `i` stores an entry in column `j` (the columns of a row ascend, as
    /// in the CSR matrix the operator was built from; `hint`: as in
    /// [`StencilOperator::for_each_column_of_row`]).
    pub fn has_entry(&self, i: usize, j: usize, hint: &mut usize) -> bool {
        match self.columns_in(self.pieces[self.piece_near(i, hint)], i) {
            RowColumns::Listed(c) => c.binary_search(&(j as u32)).is_ok(),
            RowColumns::Offsets(o) => o.binary_search(&(j as isize - i as isize)).is_ok(),
        }
    }

    /// The matrix the operator was built from, bitwise (same columns in the same
    /// order, same values).
    pub fn to_csr(&self) -> SparseMatrix {
        let mut ptr = Vec::with_capacity(self.rows + 1);
        let mut idx = Vec::with_capacity(self.nnz);
        let mut val = Vec::with_capacity(self.nnz);
        ptr.push(0);
        let (mut hint, mut buffer) = (0, RowBuffer::default());
        for i in 0..self.rows {
            let (cols, vals) = self.row(i, &mut hint, &mut buffer);
            idx.extend_from_slice(cols);
            val.extend_from_slice(vals);
            ptr.push(idx.len());
        }
        SparseMatrix::try_new((self.rows, self.cols), ptr, idx, val)
            .map_err(|e| e.3)
            .expect("stencil operator: rebuilt CSR structure")
    }

    /// Number of distinct offset patterns.
    pub fn stencils(&self) -> usize {
        self.stencil_start.len() - 1
    }

    /// Number of value rows stored for the runs: the bitwise-distinct ones while
    /// there are fewer than an eighth of the rows, then every new one.
    pub fn value_rows(&self) -> usize {
        self.value_rows
    }

    /// Number of runs (maximal stretches of rows with one offset pattern; a run is
    /// stored as one or more pieces, split where its rows stop sharing a value row).
    pub fn runs(&self) -> usize {
        let continues =
            |a: &Piece, b: &Piece| a.stencil == b.stencil && a.end() == b.start as usize;
        self.pieces
            .iter()
            .enumerate()
            .filter(|&(k, p)| {
                p.stencil != CSR_PIECE && (k == 0 || !continues(&self.pieces[k - 1], p))
            })
            .count()
    }

    /// Rows in pieces whose rows all share one value row.
    pub fn uniform_rows(&self) -> usize {
        self.pieces
            .iter()
            .filter(|p| p.stencil != CSR_PIECE && p.values != MIXED_VALUES)
            .map(|p| p.len as usize)
            .sum()
    }

    /// Rows covered by runs.
    pub fn run_rows(&self) -> usize {
        self.run_rows
    }

    /// Matrix bytes one product reads: the CSR remainder at 12 B per nonzero and 8 B
    /// per row pointer, 4 B per mixed run row (its value start; rows of a uniform
    /// piece read none), 20 B per piece, 8 B per pattern entry and per stored value.
    pub fn matrix_bytes(&self) -> f64 {
        let csr_rows = self.rows - self.run_rows;
        let csr_nnz = self.nnz - self.run_nnz;
        12.0 * csr_nnz as f64
            + 8.0 * csr_rows as f64
            + 4.0 * (self.run_rows - self.uniform_rows()) as f64
            + size_of::<Piece>() as f64 * self.pieces.len() as f64
            + 8.0 * (self.offsets.len() + self.values.len()) as f64
    }

    /// `y ← y + A·x` with `A` the matrix the operator was built from, in parallel
    /// over the row partition of `kernel` (made for `A`); returns the sum of the
    /// updated entries (the non-finite guard, see [`SpmvKernel::apply_add`]).
    ///
    /// # Panics
    /// If the lengths of `x` and `y` do not match the operator's shape.
    pub fn apply_add(&self, kernel: &SpmvKernel, x: &[f64], y: &mut [f64]) -> f64 {
        self.product(kernel, x, y, false)
    }

    /// `y ← A·x`: [`StencilOperator::apply_add`] on a zeroed `y`, each part of the
    /// row partition zeroed by the task that sums it, bitwise the same as zeroing `y`
    /// first.
    ///
    /// # Panics
    /// If the lengths of `x` and `y` do not match the operator's shape.
    pub fn apply(&self, kernel: &SpmvKernel, x: &[f64], y: &mut [f64]) -> f64 {
        self.product(kernel, x, y, true)
    }

    /// [`StencilOperator::apply_add`], on `y` zeroed part by part first when
    /// `overwrite`.
    fn product(&self, kernel: &SpmvKernel, x: &[f64], y: &mut [f64], overwrite: bool) -> f64 {
        assert_eq!(x.len(), self.cols, "spmv: x length");
        assert_eq!(y.len(), self.rows, "spmv: y length");
        split(kernel.partition().bounds(), y, &|first, ys| {
            if overwrite {
                ys.fill(0.0);
            }
            self.rows_add(x, first, ys)
        })
    }

    /// Serial rows `first .. first + ys.len()` of `y ← y + A·x` (the pieces they
    /// cross, each row summed in the CSR order); returns the sum of the updated
    /// entries.
    ///
    /// # Panics
    /// If `x` is not as long as the operator has columns or the rows pass its end.
    pub(super) fn rows_add<X: Gather + ?Sized>(&self, x: &X, first: usize, ys: &mut [f64]) -> f64 {
        assert_eq!(x.len(), self.cols, "spmv: x length");
        let end = first + ys.len();
        assert!(end <= self.rows, "spmv: rows past the end");
        let (ptr, idx, val) = (&self.rem_ptr[..], &self.rem_idx[..], &self.rem_val[..]);
        let mut p = self.pieces.partition_point(|p| p.end() <= first);
        let mut sum = 0.0;
        while p < self.pieces.len() && (self.pieces[p].start as usize) < end {
            let piece = self.pieces[p];
            let s = (piece.start as usize).max(first);
            let e = piece.end().min(end);
            let part = &mut ys[s - first..e - first];
            sum += if piece.stencil == CSR_PIECE {
                let r = piece.first as usize + s - piece.start as usize;
                rows_add(&ptr[r..], idx, val, x, 0, part)
            } else {
                let k = piece.stencil as usize;
                let offs = &self.offsets[self.stencil_start[k]..self.stencil_start[k + 1]];
                if piece.values == MIXED_VALUES {
                    let from = piece.first as usize + s - piece.start as usize;
                    run_add(
                        offs,
                        &self.values,
                        &self.value_start[from..from + e - s],
                        x,
                        s,
                        part,
                    )
                } else {
                    let v = &self.values[piece.values as usize..][..offs.len()];
                    uniform_run_add(offs, v, x, s, part)
                }
            };
            p += 1;
        }
        sum
    }

    /// Calls `f(row, column)` for every stored entry, rows in order and each row's
    /// columns in the CSR order.
    pub fn for_each_entry(&self, mut f: impl FnMut(usize, usize)) {
        for p in &self.pieces {
            for i in p.start as usize..p.end() {
                if p.stencil == CSR_PIECE {
                    let r = p.first as usize + i - p.start as usize;
                    for &j in &self.rem_idx[self.rem_ptr[r]..self.rem_ptr[r + 1]] {
                        f(i, j as usize);
                    }
                } else {
                    let k = p.stencil as usize;
                    for &o in &self.offsets[self.stencil_start[k]..self.stencil_start[k + 1]] {
                        f(i, (i as isize + o) as usize);
                    }
                }
            }
        }
    }
}

impl StencilOperator {
    /// `y_i ← y_i + (A·x)_i` for the listed rows only (ascending, distinct), in
    /// parallel over the chunks `rows[cuts[k]..cuts[k+1]]`, each row summed in the CSR
    /// order (bitwise the CSR kernel's listed product); returns the sum of the updated
    /// entries.
    ///
    /// # Panics
    /// If the lengths of `x` and `y` do not match the operator's shape.
    pub fn apply_add_listed(&self, x: &[f64], y: &mut [f64], rows: &[u32], cuts: &[usize]) -> f64 {
        assert_eq!(x.len(), self.cols, "spmv: x length");
        assert_eq!(y.len(), self.rows, "spmv: y length");
        if rows.is_empty() {
            return 0.0;
        }
        listed(rows, cuts, 0, y, &|list, first, ys| {
            let mut sum = 0.0;
            let mut p = self.piece_of(list[0] as usize);
            for &r in list {
                let i = r as usize;
                while self.pieces[p].end() <= i {
                    p += 1;
                }
                let piece = self.pieces[p];
                let acc = if piece.stencil == CSR_PIECE {
                    let l = piece.first as usize + i - piece.start as usize;
                    let (s, e) = (self.rem_ptr[l], self.rem_ptr[l + 1]);
                    row_dot(&self.rem_idx[s..e], &self.rem_val[s..e], x)
                } else {
                    let k = piece.stencil as usize;
                    let offs = &self.offsets[self.stencil_start[k]..self.stencil_start[k + 1]];
                    let v = &self.values[self.value_row(&piece, i)..][..offs.len()];
                    let mut acc = 0.0;
                    for (&o, &vk) in offs.iter().zip(v) {
                        acc += vk * x[(i as isize + o) as usize];
                    }
                    acc
                };
                let yi = &mut ys[i - first];
                *yi += acc;
                sum += *yi;
            }
            sum
        })
    }
}

impl RowEntries for StencilOperator {
    fn rows(&self) -> usize {
        self.rows
    }

    fn cols(&self) -> usize {
        self.cols
    }

    /// A row of the CSR remainder is borrowed; a run row's columns `i + o_k` and its
    /// value row are written into `buffer` (`hint`: as in
    /// [`StencilOperator::for_each_column_of_row`]).
    fn row<'a>(
        &'a self,
        i: usize,
        hint: &mut usize,
        buffer: &'a mut RowBuffer,
    ) -> (&'a [u32], &'a [f64]) {
        let p = self.pieces[self.piece_near(i, hint)];
        if p.stencil == CSR_PIECE {
            let r = p.first as usize + i - p.start as usize;
            let range = self.rem_ptr[r]..self.rem_ptr[r + 1];
            return (&self.rem_idx[range.clone()], &self.rem_val[range]);
        }
        let k = p.stencil as usize;
        let offs = &self.offsets[self.stencil_start[k]..self.stencil_start[k + 1]];
        let v = self.value_row(&p, i);
        buffer.cols.clear();
        buffer
            .cols
            .extend(offs.iter().map(|&o| (i as isize + o) as u32));
        buffer.vals.clear();
        buffer
            .vals
            .extend_from_slice(&self.values[v..v + offs.len()]);
        (&buffer.cols, &buffer.vals)
    }

    /// Read in place: the offset `j − i` is looked up in the row's pattern (or `j` in
    /// the remainder row's columns), no row is written into `buffer`.
    fn entry(&self, i: usize, j: usize, hint: &mut usize, _buffer: &mut RowBuffer) -> Option<f64> {
        let p = self.pieces[self.piece_near(i, hint)];
        if p.stencil == CSR_PIECE {
            let r = p.first as usize + i - p.start as usize;
            let range = self.rem_ptr[r]..self.rem_ptr[r + 1];
            let k = self.rem_idx[range.clone()]
                .binary_search(&(j as u32))
                .ok()?;
            return Some(self.rem_val[range.start + k]);
        }
        let k = p.stencil as usize;
        let offs = &self.offsets[self.stencil_start[k]..self.stencil_start[k + 1]];
        let k = offs.binary_search(&(j as isize - i as isize)).ok()?;
        Some(self.values[self.value_row(&p, i) + k])
    }
}

/// Rows `first .. first + ys.len()` of a piece whose rows all have the value row `v`:
/// [`uniform_block_add`] over blocks of [`BLOCK`] rows. Returns the sum of the
/// updated entries.
#[inline]
fn uniform_run_add<X: Gather + ?Sized>(
    offs: &[isize],
    v: &[f64],
    x: &X,
    first: usize,
    ys: &mut [f64],
) -> f64 {
    let mut sum = 0.0;
    for (b, block) in ys.chunks_mut(BLOCK).enumerate() {
        sum += uniform_block_add(v, offs, x, first + b * BLOCK, block);
    }
    sum
}

/// Rows `first .. first + ys.len()` of a mixed piece: `y_i += Σ_k v_{i,k} x_{i+o_k}`
/// with `v_{i,k} = values[starts[i − first] + k]`, [`LANES`] rows at a time, each row
/// summed in `k` order from 0 (the CSR order). Returns the sum of the updated entries.
#[inline]
fn run_add<X: Gather + ?Sized>(
    offs: &[isize],
    values: &[f64],
    starts: &[u32],
    x: &X,
    first: usize,
    ys: &mut [f64],
) -> f64 {
    let w = offs.len();
    // Every lane group read below, `x[i + o_k .. i + o_k + LANES]` for the rows of
    // the full chunks, lies inside `x`: checked once here, so `Gather::lanes` need
    // not check each read.
    let full = ys.len() / LANES * LANES;
    // An empty pattern (rows without entries, e.g. a kernel that underflows to zero)
    // reads nothing, whatever the row numbers.
    if full > 0 && w > 0 {
        let (lo, hi) = (
            offs.iter().copied().min().unwrap_or(0),
            offs.iter().copied().max().unwrap_or(0),
        );
        assert!(
            first as isize + lo >= 0 && (first + full) as isize + hi <= x.len() as isize,
            "stencil columns past the input"
        );
    }
    let mut sums = [0.0f64; LANES];
    let mut chunks = ys.chunks_exact_mut(LANES);
    let mut row = first;
    let mut st = starts.chunks_exact(LANES);
    for (yc, sc) in (&mut chunks).zip(&mut st) {
        let mut vrow = [&values[..0]; LANES];
        for l in 0..LANES {
            let s = sc[l] as usize;
            vrow[l] = &values[s..s + w];
        }
        let mut acc = [0.0f64; LANES];
        for (k, &o) in offs.iter().enumerate() {
            let j = (row as isize + o) as usize;
            let xs = x.lanes(j);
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
            let j = (row as isize + o) as usize;
            assert!(j < x.len(), "stencil column past the input");
            acc += vk * x.at(j);
        }
        *y += acc;
        sum += *y;
        row += 1;
    }
    sum
}

#[cfg(test)]
pub(super) mod tests {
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
        let s_st = op.apply_add(&kernel, &x, &mut y_st);
        assert_eq!(y_csr, y_st);
        assert!((s_csr - s_st).abs() <= 1e-12 * s_csr.abs().max(1.0));
    }

    /// A difference operator with irregular rows between runs (a CSR remainder).
    fn mixed(n: usize) -> SparseMatrix {
        mixed_with(n, |_| 1.0 / 3.0)
    }

    /// [`mixed`] with the difference weight `v(i)` in row `i`.
    pub(in crate::stepper) fn mixed_with(n: usize, v: impl Fn(usize) -> f64) -> SparseMatrix {
        let mut t = TriMatI::<f64, u32>::new((n, n + 3));
        for i in 0..n {
            t.add_triplet(i, i, -v(i));
            t.add_triplet(i, i + 1, v(i));
            if i % 37 < 3 {
                t.add_triplet(i, i + 3, 0.125 * i as f64);
            }
        }
        t.to_csr()
    }

    #[test]
    fn the_matrix_comes_back_bitwise_and_listed_rows_match_csr() {
        let a = mixed(300);
        let op = StencilOperator::build(&a);
        assert!(
            op.runs() > 1 && op.run_rows() < a.rows(),
            "{} runs",
            op.runs()
        );
        let back = op.to_csr();
        assert_eq!(back.indptr().raw_storage(), a.indptr().raw_storage());
        assert_eq!(back.indices(), a.indices());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        assert_eq!(bits(back.data()), bits(a.data()));
        for i in 0..a.rows() {
            assert_eq!(op.row_len(i), a.outer_view(i).unwrap().nnz(), "row {i}");
        }
        let x: Vec<f64> = (0..a.cols()).map(|i| (i as f64 * 0.71).cos()).collect();
        let rows: Vec<u32> = (0..300).filter(|i| i % 5 != 1).collect();
        let cuts = [0, 40, 41, rows.len()];
        let kernel = SpmvKernel::new(&a);
        let mut y_csr = vec![0.5; 300];
        let mut y_st = y_csr.clone();
        kernel.apply_add_listed(&a, &x, &mut y_csr, &rows, &cuts);
        op.apply_add_listed(&x, &mut y_st, &rows, &cuts);
        assert_eq!(bits(&y_csr), bits(&y_st));
    }

    #[test]
    fn built_from_the_matrix_the_operator_holds_less_and_steps_the_same() {
        let a = mixed(4000);
        let csr_bytes = 12 * a.nnz() + 8 * (a.rows() + 1);
        let copy = StencilOperator::build(&a);
        let kernel = SpmvKernel::new(&a);
        let x: Vec<f64> = (0..a.cols()).map(|i| (i as f64 * 0.13).sin()).collect();
        let mut y_csr = vec![0.0; a.rows()];
        kernel.apply_add(&a, &x, &mut y_csr);
        let op = StencilOperator::build_from(a, |_| true).expect("accepted");
        assert!(
            op.held_bytes() * 2 < csr_bytes,
            "{} of {csr_bytes}",
            op.held_bytes()
        );
        assert_eq!(op.held_bytes(), copy.held_bytes());
        let mut y_st = vec![0.0; op.rows()];
        op.apply_add(&kernel, &x, &mut y_st);
        assert_eq!(y_csr, y_st);
        let refused = StencilOperator::build_from(op.to_csr(), |_| false).expect_err("refused");
        assert_eq!(refused.nnz(), op.nnz());
    }

    /// Rows without entries past the column count (more rows than columns, as C_HE of
    /// a pair with more H than E particles when the kernel underflows to zero) form a
    /// run of the empty pattern; it reads nothing and leaves y as it is.
    #[test]
    fn empty_rows_past_the_column_count_are_a_harmless_run() {
        let (rows, cols) = (64, 20);
        let mut t = TriMatI::<f64, u32>::new((rows, cols));
        for i in 0..10 {
            t.add_triplet(i, i, 0.5);
            t.add_triplet(i, i + 1, -0.5);
        }
        let a: SparseMatrix = t.to_csr();
        let op = StencilOperator::build(&a);
        assert!(op.run_rows() > 40, "{} run rows", op.run_rows());
        let x: Vec<f64> = (0..cols).map(|i| (i as f64 * 0.37).sin()).collect();
        let kernel = SpmvKernel::new(&a);
        let mut y_csr: Vec<f64> = (0..rows).map(|i| i as f64 * 1e-3).collect();
        let mut y_st = y_csr.clone();
        kernel.apply_add(&a, &x, &mut y_csr);
        op.apply_add(&kernel, &x, &mut y_st);
        assert_eq!(y_csr, y_st);
    }

    #[test]
    fn short_runs_stay_csr() {
        let a = difference(MIN_RUN - 1);
        let op = StencilOperator::build(&a);
        assert_eq!(op.runs(), 0);
        assert_eq!(
            op.matrix_bytes(),
            12.0 * a.nnz() as f64 + 8.0 * a.rows() as f64 + size_of::<Piece>() as f64
        );
        // The remainder is the whole matrix.
        assert_eq!(op.to_csr(), a);
    }
}
