//! Read access to the rows of a sparse operator (columns and values) whatever its
//! storage: the CSR matrix, or a compressed storage that keeps rows as patterns of
//! relative offsets and hands each row out through a small buffer.
//!
//! The checks that read every row of the assembled operators (the closed-form
//! spectrum of a lattice, the skew defect, the boundary rows' consistency) go through
//! this trait, so they run the same on the operators a run steps from as on the
//! matrices a file stores.

use super::SparseMatrix;

/// The columns and values of one row, for storages that build a row on request.
#[derive(Debug, Clone, Default)]
pub struct RowBuffer {
    /// Columns, ascending.
    pub cols: Vec<u32>,
    /// Values, at the same places.
    pub vals: Vec<f64>,
}

/// Rows of a sparse operator with their values.
pub trait RowEntries: Sync {
    /// Number of rows.
    fn rows(&self) -> usize;
    /// Number of columns.
    fn cols(&self) -> usize;
    /// The columns (ascending, as assembled) and values of row `i`: borrowed from the
    /// storage where it keeps them as a slice, written into `buffer` otherwise.
    /// `hint` speeds up the lookup of rows near the last one looked up with it (start
    /// it at 0); it never changes the answer.
    ///
    /// # Panics
    /// If `i` is not a row.
    fn row<'a>(
        &'a self,
        i: usize,
        hint: &mut usize,
        buffer: &'a mut RowBuffer,
    ) -> (&'a [u32], &'a [f64]);

    /// The value stored at `(i, j)`, if any.
    fn entry(&self, i: usize, j: usize, hint: &mut usize, buffer: &mut RowBuffer) -> Option<f64> {
        let (cols, vals) = self.row(i, hint, buffer);
        cols.binary_search(&(j as u32)).ok().map(|k| vals[k])
    }
}

impl RowEntries for SparseMatrix {
    fn rows(&self) -> usize {
        SparseMatrix::rows(self)
    }

    fn cols(&self) -> usize {
        SparseMatrix::cols(self)
    }

    #[inline]
    fn row<'a>(
        &'a self,
        i: usize,
        _hint: &mut usize,
        _buffer: &'a mut RowBuffer,
    ) -> (&'a [u32], &'a [f64]) {
        let range = self.indptr().outer_inds_sz(i);
        (&self.indices()[range.clone()], &self.data()[range])
    }
}
