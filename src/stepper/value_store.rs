//! How the stepping kernel stores an operator: plain CSR (f64 values), or stencil
//! runs with a CSR remainder ([`StencilOperator`]). CSR steps from the matrix the
//! caller holds; the stencil storage holds everything it steps from, so the caller
//! drops the CSR matrix. Both give bitwise the same products.
//!
//! Two more storages, f32 values and a dictionary of distinct value rows, were
//! retired: they cut only the value stream of the CSR product, took 0.8–1.3× CSR's
//! time per step and 6–7× the stencil storage's (README, *Performance*), and f32 was
//! not lossless.

use super::spmv::{rows_add, Gather};
use super::{SpmvKernel, StencilOperator};
use crate::operator::SparseMatrix;
use std::mem::size_of_val;

/// How the stepper stores its operators (the scene's `time.operator_values`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OperatorStorage {
    /// Stencil runs where they cut the matrix bytes by a quarter, else CSR
    /// (per operator, see [`ValueStore::auto`]).
    #[default]
    Auto,
    /// Plain CSR with f64 values.
    Csr,
    /// Stencil runs and a CSR remainder, even where few rows repeat.
    Stencil,
}

impl ValueStore {
    /// The storage of `a` for `mode`, with `a` back unless the storage holds all it
    /// steps from (stencil: then `a` was consumed, see
    /// [`StencilOperator::build_from`]).
    pub fn for_mode(mode: OperatorStorage, a: SparseMatrix) -> (Self, Option<SparseMatrix>) {
        match mode {
            OperatorStorage::Auto => ValueStore::auto(a),
            OperatorStorage::Csr => (ValueStore::F64, Some(a)),
            OperatorStorage::Stencil => match StencilOperator::build_from(a, |_| true) {
                Ok(op) => (ValueStore::Stencil(Box::new(op)), None),
                Err(a) => (ValueStore::F64, Some(a)),
            },
        }
    }

    /// Short name: `csr` or `stencil`.
    pub fn name(&self) -> &'static str {
        match self {
            ValueStore::F64 => "csr",
            ValueStore::Stencil(_) => "stencil",
        }
    }
}

/// Storage of one operator in the stepper.
#[derive(Debug, Clone)]
pub enum ValueStore {
    /// The matrix's own CSR with f64 values.
    F64,
    /// Stencil runs and a CSR remainder (bitwise the same products).
    Stencil(Box<StencilOperator>),
}

impl ValueStore {
    /// Stencil runs when they cut the matrix bytes of a product by at least a quarter
    /// against CSR (then `a` is consumed), else plain CSR (`a` back).
    pub fn auto(a: SparseMatrix) -> (Self, Option<SparseMatrix>) {
        let csr = csr_matrix_bytes(&a);
        match StencilOperator::build_from(a, |op| op.matrix_bytes() <= 0.75 * csr) {
            Ok(op) => (ValueStore::Stencil(Box::new(op)), None),
            Err(a) => (ValueStore::F64, Some(a)),
        }
    }

    /// Whether the storage steps from the caller's CSR matrix (all but stencil).
    pub fn needs_csr(&self) -> bool {
        !matches!(self, ValueStore::Stencil(_))
    }

    /// Bytes held for stepping: the CSR arrays of `a` for CSR, the whole stencil
    /// operator (which does not read `a`) for the stencil storage.
    pub fn held_bytes(&self, a: &SparseMatrix) -> usize {
        match self {
            ValueStore::F64 => csr_held_bytes(a),
            ValueStore::Stencil(op) => op.held_bytes(),
        }
    }

    /// Stored entries of row `i` (`a` is read except by the stencil storage).
    pub fn row_len(&self, a: &SparseMatrix, i: usize) -> usize {
        match self {
            ValueStore::Stencil(op) => op.row_len(i),
            ValueStore::F64 => {
                let ptr = a.indptr();
                let ptr = ptr.raw_storage();
                ptr[i + 1] - ptr[i]
            }
        }
    }

    /// Matrix bytes one product over all rows reads (values, indices, row pointers
    /// or their replacement); `a` is the CSR matrix (not read by the stencil storage).
    pub fn matrix_bytes(&self, a: &SparseMatrix) -> f64 {
        match self {
            ValueStore::F64 => csr_matrix_bytes(a),
            ValueStore::Stencil(op) => op.matrix_bytes(),
        }
    }

    /// `y ← y + A x` over all rows, or over `listed = (rows, cuts)` only; `a` is the
    /// CSR matrix the storage steps from (the stencil storage does not read it: it
    /// serves listed rows from its runs and remainder, the same products).
    pub fn apply(
        &self,
        kernel: &SpmvKernel,
        a: &SparseMatrix,
        x: &[f64],
        y: &mut [f64],
        listed: Option<(&[u32], &[usize])>,
    ) -> f64 {
        match (self, listed) {
            (ValueStore::F64, Some((r, c))) => kernel.apply_add_listed(a, x, y, r, c),
            (ValueStore::Stencil(op), Some((r, c))) => op.apply_add_listed(x, y, r, c),
            (ValueStore::F64, None) => kernel.apply_add(a, x, y),
            (ValueStore::Stencil(op), None) => op.apply_add(kernel, x, y),
        }
    }
}

impl ValueStore {
    /// Serial rows `first .. first + ys.len()` of `y ← y + A·x`, each row summed as
    /// in [`ValueStore::apply`] (so the entries are bitwise those of a full
    /// product); returns the sum of the updated entries.
    pub(super) fn rows_add<X: Gather + ?Sized>(
        &self,
        a: &SparseMatrix,
        x: &X,
        first: usize,
        ys: &mut [f64],
    ) -> f64 {
        match self {
            ValueStore::F64 => {
                assert_eq!(x.len(), a.cols(), "spmv: x length");
                assert!(first + ys.len() <= a.rows(), "spmv: rows past the end");
                let ptr = a.indptr();
                rows_add(ptr.raw_storage(), a.indices(), a.data(), x, first, ys)
            }
            ValueStore::Stencil(op) => op.rows_add(x, first, ys),
        }
    }

    /// Calls `f(row, column)` for every stored entry of the operator (`a` is the CSR
    /// matrix, not read by the stencil storage).
    pub(super) fn for_each_entry(&self, a: &SparseMatrix, mut f: impl FnMut(usize, usize)) {
        match self {
            ValueStore::Stencil(op) => op.for_each_entry(f),
            ValueStore::F64 => {
                for (i, row) in a.outer_iterator().enumerate() {
                    for &j in row.indices() {
                        f(i, j as usize);
                    }
                }
            }
        }
    }
}

/// CSR matrix bytes of one product: 12 B per nonzero, 8 B per row pointer.
pub fn csr_matrix_bytes(a: &SparseMatrix) -> f64 {
    csr_bytes(a.rows(), a.nnz())
}

/// CSR bytes of a `rows`-row matrix with `nnz` nonzeros: 12 B per nonzero (f64 value
/// and u32 column), 8 B per row pointer.
pub fn csr_bytes(rows: usize, nnz: usize) -> f64 {
    12.0 * nnz as f64 + 8.0 * (rows + 1) as f64
}

/// Bytes of the CSR arrays of `a` (row pointers, column indices, values).
fn csr_held_bytes(a: &SparseMatrix) -> usize {
    size_of_val(a.indptr().raw_storage()) + size_of_val(a.indices()) + size_of_val(a.data())
}
