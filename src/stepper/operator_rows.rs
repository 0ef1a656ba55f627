//! The rows of an operator as the active-set tracker reads them: their lengths and
//! columns, from the CSR matrix or from the stepper's storage of it
//! ([`ValueStore`]), and the check that lets the tracker find the readers of an entry
//! without a transposed pattern.

use super::ValueStore;
use crate::operator::SparseMatrix;
use rayon::prelude::*;

/// Row lengths and columns of a sparse operator.
pub trait OperatorRows: Sync {
    /// Number of rows.
    fn rows(&self) -> usize;
    /// Number of stored entries.
    fn nnz(&self) -> usize;
    /// Stored entries of row `i`.
    fn row_len(&self, i: usize) -> usize;
    /// Calls `f(column)` for the stored entries of row `i`, columns ascending.
    /// `hint` speeds up a storage's lookup of rows near the last one looked up with
    /// it (start it at 0); it never changes the answer.
    fn for_each_column(&self, i: usize, hint: &mut usize, f: &mut dyn FnMut(u32));
    /// Whether row `i` stores an entry in column `j` (`hint` as above).
    fn has_entry(&self, i: usize, j: usize, hint: &mut usize) -> bool;
}

impl OperatorRows for SparseMatrix {
    fn rows(&self) -> usize {
        SparseMatrix::rows(self)
    }

    fn nnz(&self) -> usize {
        SparseMatrix::nnz(self)
    }

    fn row_len(&self, i: usize) -> usize {
        let ptr = self.indptr();
        let ptr = ptr.raw_storage();
        ptr[i + 1] - ptr[i]
    }

    fn for_each_column(&self, i: usize, _hint: &mut usize, f: &mut dyn FnMut(u32)) {
        self.outer_view(i)
            .expect("row in range")
            .indices()
            .iter()
            .for_each(|&j| f(j));
    }

    fn has_entry(&self, i: usize, j: usize, _hint: &mut usize) -> bool {
        self.outer_view(i)
            .expect("row in range")
            .indices()
            .binary_search(&(j as u32))
            .is_ok()
    }
}

/// An operator as the stepper stores it: the stencil storage, or the CSR matrix for
/// the storages that step from it.
#[derive(Debug, Clone, Copy)]
pub struct StoredRows<'a> {
    store: &'a ValueStore,
    csr: &'a SparseMatrix,
    rows: usize,
    nnz: usize,
}

impl<'a> StoredRows<'a> {
    /// The operator stored as `store`, `csr` its CSR matrix (not read by the stencil
    /// storage, which may have dropped it), with `rows` rows and `nnz` stored entries.
    pub fn new(store: &'a ValueStore, csr: &'a SparseMatrix, rows: usize, nnz: usize) -> Self {
        StoredRows {
            store,
            csr,
            rows,
            nnz,
        }
    }
}

impl OperatorRows for StoredRows<'_> {
    fn rows(&self) -> usize {
        self.rows
    }

    fn nnz(&self) -> usize {
        self.nnz
    }

    fn row_len(&self, i: usize) -> usize {
        self.store.row_len(self.csr, i)
    }

    fn for_each_column(&self, i: usize, hint: &mut usize, f: &mut dyn FnMut(u32)) {
        match self.store {
            ValueStore::Stencil(op) => op.for_each_column_of_row(i, hint, f),
            ValueStore::F64 => self.csr.for_each_column(i, hint, f),
        }
    }

    fn has_entry(&self, i: usize, j: usize, hint: &mut usize) -> bool {
        match self.store {
            ValueStore::Stencil(op) => op.has_entry(i, j, hint),
            ValueStore::F64 => self.csr.has_entry(i, j, hint),
        }
    }
}

/// Rows per parallel task of [`pattern_within_transpose`].
const CHECK_ROWS: usize = 4096;

/// Whether every stored entry `(i, j)` of `b` has a stored entry `(j, i)` in `a`:
/// then the rows of `b` that read entry `j` of its input are among the columns of
/// row `j` of `a`. Holds both ways for a pair assembled from the same particle
/// pairs, such as a skew-paired `C_HE = −M_H⁻¹ C_EHᵀ M_E`.
pub fn pattern_within_transpose(b: &dyn OperatorRows, a: &dyn OperatorRows) -> bool {
    let n = b.rows();
    (0..n.div_ceil(CHECK_ROWS)).into_par_iter().all(|c| {
        // The k-th columns of consecutive rows are near one another: one hint each.
        let (mut row_hint, mut hints) = (0, Vec::new());
        (c * CHECK_ROWS..((c + 1) * CHECK_ROWS).min(n)).all(|i| {
            let (mut inside, mut k) = (true, 0);
            b.for_each_column(i, &mut row_hint, &mut |j| {
                if k == hints.len() {
                    hints.push(0);
                }
                inside &= (j as usize) < a.rows() && a.has_entry(j as usize, i, &mut hints[k]);
                k += 1;
            });
            inside
        })
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A matrix of shape `shape` with ones at the columns `rows[i]` of each row i.
    pub(crate) fn csr(shape: (usize, usize), rows: &[&[u32]]) -> SparseMatrix {
        let mut ptr = vec![0];
        let mut idx = Vec::new();
        for r in rows {
            idx.extend_from_slice(r);
            ptr.push(idx.len());
        }
        let val = vec![1.0; idx.len()];
        SparseMatrix::try_new(shape, ptr, idx, val)
            .map_err(|e| e.3)
            .unwrap()
    }

    #[test]
    fn a_transposed_pattern_is_within_and_a_missing_entry_is_found() {
        // a: 3 × 2, b = aᵀ's pattern (2 × 3).
        let a = csr((3, 2), &[&[0], &[0, 1], &[1]]);
        let b = csr((2, 3), &[&[0, 1], &[1, 2]]);
        assert!(pattern_within_transpose(&b, &a));
        assert!(pattern_within_transpose(&a, &b));
        // b reads a column that a's transpose lacks: (0, 2) without (2, 0).
        let wider = csr((2, 3), &[&[0, 1, 2], &[1, 2]]);
        assert!(!pattern_within_transpose(&wider, &a));
        // A subset is still within.
        let narrower = csr((2, 3), &[&[0], &[2]]);
        assert!(pattern_within_transpose(&narrower, &a));
        assert!(!pattern_within_transpose(&a, &narrower));
    }

    #[test]
    fn stencil_storage_reads_the_same_rows_as_its_csr() {
        // A banded lattice-like matrix: runs of one stencil plus edge rows.
        let n = 64;
        let rows: Vec<Vec<u32>> = (0..n as u32)
            .map(|i| {
                [i.wrapping_sub(1), i, i + 1]
                    .into_iter()
                    .filter(|&j| j < n as u32)
                    .collect()
            })
            .collect();
        let refs: Vec<&[u32]> = rows.iter().map(|r| r.as_slice()).collect();
        let a = csr((n, n), &refs);
        let op = super::super::StencilOperator::build(&a);
        let store = ValueStore::Stencil(Box::new(op));
        let empty = SparseMatrix::zero((0, 0));
        let stored = StoredRows::new(&store, &empty, n, a.nnz());
        for i in 0..n {
            let (mut x, mut y) = (Vec::new(), Vec::new());
            a.for_each_column(i, &mut 0, &mut |j| x.push(j));
            stored.for_each_column(i, &mut 0, &mut |j| y.push(j));
            assert_eq!(x, y, "row {i}");
            assert_eq!(stored.row_len(i), a.row_len(i));
            for j in 0..n {
                let mut hint = 0;
                assert_eq!(
                    stored.has_entry(i, j, &mut hint),
                    a.has_entry(i, j, &mut 0),
                    "({i}, {j})"
                );
            }
        }
        assert!(pattern_within_transpose(&stored, &a));
    }
}
