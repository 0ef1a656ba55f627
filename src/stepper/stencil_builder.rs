//! Building a [`StencilOperator`] from CSR rows given in order, block by block, so
//! that the full matrix need never exist.
//!
//! Rows are scanned for runs of at least [`MIN_RUN`] consecutive rows with the same
//! relative column offsets `o_k = j_k − i`; each distinct offset pattern and each
//! bitwise-distinct value row is stored once (see [`StencilOperator`]). A run that
//! crosses the boundary between two blocks is cut there: its two halves are runs of
//! their own, or CSR rows when shorter than [`MIN_RUN`]. The cut changes what is
//! stored, never a product (every row is summed in the CSR order either way).

use super::stencil::{Piece, CSR_PIECE, MIN_VALUE_KEYS, MIXED_VALUES};
use super::{StencilOperator, LANES, MIN_RUN};
use std::collections::HashMap;

/// A [`StencilOperator`] under construction: rows `0 .. rows_pushed()` are in.
#[derive(Debug)]
pub struct StencilBuilder {
    op: StencilOperator,
    patterns: HashMap<Vec<isize>, u32>,
    value_keys: HashMap<Vec<u64>, u32>,
    max_keys: usize,
    next_row: usize,
    csr_rows: u32,
    starts: Vec<u32>,
    last_value_row: Option<u32>,
}

impl StencilBuilder {
    /// An empty builder for a `rows × cols` operator.
    ///
    /// # Panics
    /// If `rows` does not fit `u32`.
    pub fn new(rows: usize, cols: usize) -> Self {
        StencilBuilder {
            op: StencilOperator::empty(rows, cols),
            patterns: HashMap::new(),
            value_keys: HashMap::new(),
            max_keys: MIN_VALUE_KEYS.max(rows / 8),
            next_row: 0,
            csr_rows: 0,
            starts: Vec::new(),
            last_value_row: None,
        }
    }

    /// Rows pushed so far.
    pub fn rows_pushed(&self) -> usize {
        self.next_row
    }

    /// Appends the next `ptr.len() − 1` rows: row `r` of the block has the columns
    /// `idx[ptr[r] − ptr[0] .. ptr[r + 1] − ptr[0]]` (ascending) and the values at the
    /// same places of `val`. Rows outside runs are copied into the CSR remainder.
    ///
    /// # Panics
    /// If the rows pass the operator's row count or a column its column count.
    pub fn push_rows(&mut self, ptr: &[usize], idx: &[u32], val: &[f64]) {
        self.scan(ptr, idx, val, true);
    }

    /// The operator; every row must have been pushed.
    ///
    /// # Panics
    /// If fewer rows were pushed than the operator has.
    pub fn finish(self) -> StencilOperator {
        let mut op = self.op;
        assert_eq!(self.next_row, op.rows, "stencil builder: rows missing");
        op.pieces.shrink_to_fit();
        op.stencil_start.shrink_to_fit();
        op.offsets.shrink_to_fit();
        op.values.shrink_to_fit();
        op.value_start.shrink_to_fit();
        op.rem_ptr.shrink_to_fit();
        op.rem_idx.shrink_to_fit();
        op.rem_val.shrink_to_fit();
        op
    }

    /// [`StencilBuilder::push_rows`]; with `copy_remainder` false the CSR pieces are
    /// recorded but their rows are not copied (the caller attaches them).
    pub(super) fn scan(&mut self, ptr: &[usize], idx: &[u32], val: &[f64], copy_remainder: bool) {
        let rows = ptr.len().saturating_sub(1);
        let base = self.next_row;
        assert!(
            base + rows <= self.op.rows,
            "stencil builder: too many rows"
        );
        let at = |k: usize| ptr[k] - ptr[0];
        let same_offsets = |i: usize, j: usize| {
            let (a, b) = (&idx[at(i)..at(i + 1)], &idx[at(j)..at(j + 1)]);
            let shift = j as i64 - i as i64;
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(&ca, &cb)| i64::from(cb) - i64::from(ca) == shift)
        };
        self.op.nnz += at(rows);
        let mut i = 0;
        while i < rows {
            let mut j = i + 1;
            while j < rows && same_offsets(i, j) {
                j += 1;
            }
            let len = j - i;
            let (s, e) = (at(i), at(i + 1));
            // Value starts must fit u32.
            let fits = self.op.values.len() + len * (e - s) < u32::MAX as usize;
            if len >= MIN_RUN && fits {
                let row0 = (base + i) as isize;
                let offs: Vec<isize> = idx[s..e].iter().map(|&c| c as isize - row0).collect();
                let id = self.pattern_id(offs);
                self.starts.clear();
                for r in i..j {
                    let start = self.value_row_start(&val[at(r)..at(r + 1)]);
                    self.starts.push(start);
                }
                self.push_run_pieces(base + i, base + j, id);
                self.op.run_rows += len;
                self.op.run_nnz += len * (e - s);
            } else {
                let csr_rows = self.csr_rows;
                match self.op.pieces.last_mut() {
                    Some(p) if p.stencil == CSR_PIECE && p.end() == base + i => p.len += len as u32,
                    _ => self.op.pieces.push(Piece {
                        start: (base + i) as u32,
                        len: len as u32,
                        stencil: CSR_PIECE,
                        first: csr_rows,
                        values: MIXED_VALUES,
                    }),
                }
                self.csr_rows += len as u32;
                if copy_remainder {
                    let (s, e) = (at(i), at(j));
                    self.op.rem_idx.extend_from_slice(&idx[s..e]);
                    self.op.rem_val.extend_from_slice(&val[s..e]);
                    for r in i..j {
                        let last = *self.op.rem_ptr.last().expect("rem_ptr starts with 0");
                        self.op.rem_ptr.push(last + at(r + 1) - at(r));
                    }
                }
            }
            i = j;
        }
        self.next_row += rows;
    }

    /// The id of offset pattern `offs`, stored on first sight.
    fn pattern_id(&mut self, offs: Vec<isize>) -> u32 {
        let next = (self.op.stencil_start.len() - 1) as u32;
        let op = &mut self.op;
        *self.patterns.entry(offs).or_insert_with_key(|offs| {
            op.offsets.extend_from_slice(offs);
            op.stencil_start.push(op.offsets.len());
            next
        })
    }

    /// The start in `values` of the value row `row`, stored unless a bitwise-equal
    /// row is known (the map keeps at most `max_keys` rows, see [`MIN_VALUE_KEYS`]).
    fn value_row_start(&mut self, row: &[f64]) -> u32 {
        // Consecutive rows of a lattice line mostly share their value row: compare
        // with the last one before hashing.
        if let Some(last) = self.last_value_row {
            let stored = self.op.values.get(last as usize..last as usize + row.len());
            if stored.is_some_and(|v| v.iter().zip(row).all(|(a, b)| a.to_bits() == b.to_bits())) {
                return last;
            }
        }
        let start = self.lookup_value_row(row);
        self.last_value_row = Some(start);
        start
    }

    /// [`StencilBuilder::value_row_start`] through the map.
    fn lookup_value_row(&mut self, row: &[f64]) -> u32 {
        let key: Vec<u64> = row.iter().map(|v| v.to_bits()).collect();
        if let Some(&start) = self.value_keys.get(&key) {
            return start;
        }
        let at = self.op.values.len() as u32;
        self.op.values.extend_from_slice(row);
        self.op.value_rows += 1;
        if self.value_keys.len() < self.max_keys {
            self.value_keys.insert(key, at);
        }
        at
    }

    /// Pieces for the run `i .. j` of stencil `id` (value starts in `starts`): each
    /// stretch of at least [`LANES`] rows with one value row is a piece of its own,
    /// the rows between them are mixed pieces, whose value starts go to the
    /// operator's `value_start`.
    fn push_run_pieces(&mut self, i: usize, j: usize, id: u32) {
        let mut mixed_from = i;
        let mut r = i;
        while r < j {
            let s0 = self.starts[r - i];
            let same = self.starts[r - i..]
                .iter()
                .take_while(|&&s| s == s0)
                .count();
            if same >= LANES {
                if mixed_from < r {
                    self.push_mixed(mixed_from, r, i, id);
                }
                self.push_piece(r, r + same, id, 0, s0);
                mixed_from = r + same;
            }
            r += same;
        }
        if mixed_from < j {
            self.push_mixed(mixed_from, j, i, id);
        }
    }

    /// A mixed piece of rows `from .. to` of the run starting at row `run`.
    fn push_mixed(&mut self, from: usize, to: usize, run: usize, id: u32) {
        let first = self.op.value_start.len() as u32;
        self.op
            .value_start
            .extend_from_slice(&self.starts[from - run..to - run]);
        self.push_piece(from, to, id, first, MIXED_VALUES);
    }

    fn push_piece(&mut self, start: usize, end: usize, stencil: u32, first: u32, values: u32) {
        self.op.pieces.push(Piece {
            start: start as u32,
            len: (end - start) as u32,
            stencil,
            first,
            values,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operator::SparseMatrix;
    use crate::stepper::stencil::tests::mixed_with;
    use crate::stepper::SpmvKernel;

    /// Runs, irregular rows and value rows that change along the runs.
    fn matrix(n: usize) -> SparseMatrix {
        mixed_with(n, |i| {
            if i % 50 < 20 {
                1.0 / 3.0
            } else {
                0.1 * (i % 7) as f64
            }
        })
    }

    #[test]
    fn rows_pushed_in_blocks_give_the_matrix_back_and_its_products_bitwise() {
        let a = matrix(2000);
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let whole = StencilOperator::build(&a);
        let kernel = SpmvKernel::new(&a);
        let x: Vec<f64> = (0..a.cols()).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut y_csr = vec![0.25; a.rows()];
        kernel.apply_add(&a, &x, &mut y_csr);
        for block in [1, 5, 13, 64, 700, 2000] {
            let mut b = StencilBuilder::new(a.rows(), a.cols());
            let mut r = 0;
            while r < a.rows() {
                let e = (r + block).min(a.rows());
                let (s, t) = (ptr[r], ptr[e]);
                b.push_rows(&ptr[r..=e], &a.indices()[s..t], &a.data()[s..t]);
                r = e;
            }
            let op = b.finish();
            assert_eq!(op.to_csr(), a, "block {block}");
            assert_eq!(op.nnz(), a.nnz());
            for i in (0..a.rows()).step_by(7) {
                assert_eq!(op.row_len(i), a.outer_view(i).unwrap().nnz());
            }
            let mut y = vec![0.25; a.rows()];
            op.apply_add(&kernel, &x, &mut y);
            assert_eq!(y, y_csr, "block {block}");
            let rows: Vec<u32> = (0..a.rows() as u32).filter(|i| i % 3 != 1).collect();
            let cuts = [0, 100, rows.len()];
            let (mut y1, mut y2) = (vec![0.5; a.rows()], vec![0.5; a.rows()]);
            kernel.apply_add_listed(&a, &x, &mut y1, &rows, &cuts);
            op.apply_add_listed(&x, &mut y2, &rows, &cuts);
            assert_eq!(y1, y2, "block {block}");
            if block == 2000 {
                assert_eq!(op.held_bytes(), whole.held_bytes());
            }
        }
    }

    #[test]
    fn the_norm_scaling_and_row_search_are_those_of_the_matrix() {
        let a = matrix(900);
        let op = StencilOperator::build(&a);
        let inf = a
            .outer_iterator()
            .map(|r| r.data().iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        assert_eq!(op.max_abs_row_sum(), inf);
        let ptr = a.indptr();
        let ptr = ptr.raw_storage();
        let prefix = op.piece_nnz_prefix();
        assert_eq!(prefix.last(), Some(&a.nnz()));
        for want in (0..=a.nnz() + 5).step_by(3).chain([a.nnz() - 1, a.nnz()]) {
            let r = ptr.partition_point(|&x| x < want).min(a.rows());
            assert_eq!(op.row_at_nnz(&prefix, want), r, "want {want}");
        }
        let mut scaled = op.clone();
        scaled.scale_values(0.37);
        let mut b = a.clone();
        b.data_mut().iter_mut().for_each(|v| *v *= 0.37);
        assert_eq!(scaled.to_csr(), b);
    }

    #[test]
    #[should_panic(expected = "rows missing")]
    fn finishing_early_is_refused() {
        StencilBuilder::new(10, 10).finish();
    }
}
