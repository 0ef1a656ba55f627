//! How the stepping kernel stores an operator: plain CSR (f64 values), an f32 copy
//! of the values, a dictionary of distinct value rows, or stencil runs with a CSR
//! remainder ([`StencilOperator`]). The first three step from the CSR matrix the
//! caller holds; the stencil storage holds everything it steps from, so the caller
//! drops the CSR matrix.
//!
//! On a uniform lattice most rows carry the same value sequence: the default scene's
//! C_EH has 160 801 rows but only 576 bitwise-distinct value rows, C_HE 320 800 rows
//! and 44. A [`ValueDictionary`] keeps each distinct sequence once plus one 4-byte
//! entry id per row, so a row costs its column indices, its row pointer and the id
//! instead of 12 bytes per nonzero — with bitwise the same products, since the values
//! are the same numbers summed in the same order.

use super::spmv::{rows_add, Gather, ValueSource};
use super::{SpmvKernel, StencilOperator};
use crate::operator::SparseMatrix;
use std::collections::HashMap;
use std::mem::{size_of, size_of_val};

/// Distinct value rows of a matrix.
///
/// # Invariants
/// Row i's values are `values[start[entry[i]] .. start[entry[i]] + len_i]` where
/// `len_i` is the row's length in the matrix it was built from.
#[derive(Debug, Clone)]
pub struct ValueDictionary {
    entry: Vec<u32>,
    start: Vec<u32>,
    values: Vec<f64>,
}

impl ValueDictionary {
    /// The dictionary of `a`, or `None` when it would not pay: more distinct rows than
    /// an eighth of the rows (irregular particles), or more values than fit 32-bit
    /// offsets.
    pub fn build(a: &SparseMatrix) -> Option<Self> {
        let rows = a.rows();
        let mut seen: HashMap<Vec<u64>, u32> = HashMap::new();
        let mut entry = Vec::with_capacity(rows);
        let mut start = Vec::new();
        let mut values = Vec::new();
        for row in a.outer_iterator() {
            let key: Vec<u64> = row.data().iter().map(|v| v.to_bits()).collect();
            let id = match seen.get(&key) {
                Some(&id) => id,
                None => {
                    if start.len() > rows / 8 + 16 || values.len() + key.len() > u32::MAX as usize {
                        return None;
                    }
                    let id = start.len() as u32;
                    start.push(values.len() as u32);
                    values.extend_from_slice(row.data());
                    seen.insert(key, id);
                    id
                }
            };
            entry.push(id);
        }
        Some(ValueDictionary {
            entry,
            start,
            values,
        })
    }

    /// Number of distinct value rows.
    pub fn entries(&self) -> usize {
        self.start.len()
    }

    /// Bytes the dictionary holds (its arrays at their allocated capacity).
    pub fn held_bytes(&self) -> usize {
        (self.entry.capacity() + self.start.capacity()) * size_of::<u32>()
            + self.values.capacity() * size_of::<f64>()
    }

    /// Values of row `i` of length `len`.
    #[inline(always)]
    pub fn row(&self, i: usize, len: usize) -> &[f64] {
        let s = self.start[self.entry[i] as usize] as usize;
        &self.values[s..s + len]
    }
}

impl ValueSource for ValueDictionary {
    type Value = f64;
    fn stored_len(&self) -> Option<usize> {
        None
    }
    #[inline(always)]
    fn row(&self, i: usize, s: usize, e: usize) -> &[f64] {
        ValueDictionary::row(self, i, e - s)
    }
}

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
    /// CSR with an f32 copy of the values (not lossless).
    F32,
    /// CSR pattern with a dictionary of distinct value rows, where one pays.
    Dictionary,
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
                Ok(op) => (ValueStore::Stencil(op), None),
                Err(a) => (ValueStore::F64, Some(a)),
            },
            OperatorStorage::F32 => (
                ValueStore::F32(a.data().iter().map(|&v| v as f32).collect()),
                Some(a),
            ),
            OperatorStorage::Dictionary => (
                ValueDictionary::build(&a).map_or(ValueStore::F64, ValueStore::Dictionary),
                Some(a),
            ),
        }
    }

    /// Short name: `csr`, `f32`, `dictionary` or `stencil`.
    pub fn name(&self) -> &'static str {
        match self {
            ValueStore::F64 => "csr",
            ValueStore::F32(_) => "f32",
            ValueStore::Dictionary(_) => "dictionary",
            ValueStore::Stencil(_) => "stencil",
        }
    }
}

/// Storage of one operator in the stepper.
#[derive(Debug, Clone)]
pub enum ValueStore {
    /// The matrix's own CSR with f64 values.
    F64,
    /// An f32 copy of the values (8 bytes per nonzero with the index).
    F32(Vec<f32>),
    /// Distinct value rows once, one id per row.
    Dictionary(ValueDictionary),
    /// Stencil runs and a CSR remainder (bitwise the same products).
    Stencil(StencilOperator),
}

impl ValueStore {
    /// Stencil runs when they cut the matrix bytes of a product by at least a quarter
    /// against CSR (then `a` is consumed), else plain CSR (`a` back).
    pub fn auto(a: SparseMatrix) -> (Self, Option<SparseMatrix>) {
        let csr = csr_matrix_bytes(&a);
        match StencilOperator::build_from(a, |op| op.matrix_bytes() <= 0.75 * csr) {
            Ok(op) => (ValueStore::Stencil(op), None),
            Err(a) => (ValueStore::F64, Some(a)),
        }
    }

    /// Whether the storage steps from the caller's CSR matrix (all but stencil).
    pub fn needs_csr(&self) -> bool {
        !matches!(self, ValueStore::Stencil(_))
    }

    /// Bytes held for stepping: the CSR arrays of `a` where the storage steps from
    /// them, plus the storage's own arrays (f32 copy, dictionary, or the whole
    /// stencil operator, which does not read `a`).
    pub fn held_bytes(&self, a: &SparseMatrix) -> usize {
        match self {
            ValueStore::F64 => csr_held_bytes(a),
            ValueStore::F32(v) => csr_held_bytes(a) + v.capacity() * size_of::<f32>(),
            ValueStore::Dictionary(d) => csr_held_bytes(a) + d.held_bytes(),
            ValueStore::Stencil(op) => op.held_bytes(),
        }
    }

    /// Stored entries of row `i` (`a` is read except by the stencil storage).
    pub fn row_len(&self, a: &SparseMatrix, i: usize) -> usize {
        match self {
            ValueStore::Stencil(op) => op.row_len(i),
            _ => {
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
            ValueStore::F32(_) => 8.0 * a.nnz() as f64 + 8.0 * a.rows() as f64,
            ValueStore::Dictionary(_) => 4.0 * a.nnz() as f64 + 12.0 * a.rows() as f64,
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
            (ValueStore::F64, Some((r, c))) => kernel.apply_add_listed(a, a.data(), x, y, r, c),
            (ValueStore::Stencil(op), Some((r, c))) => op.apply_add_listed(x, y, r, c),
            (ValueStore::F64, None) => kernel.apply_add(a, x, y),
            (ValueStore::Stencil(op), None) => op.apply_add(kernel, x, y),
            (ValueStore::F32(v), None) => kernel.apply_add_values(a, &v[..], x, y),
            (ValueStore::F32(v), Some((r, c))) => kernel.apply_add_listed(a, &v[..], x, y, r, c),
            (ValueStore::Dictionary(d), None) => kernel.apply_add_values(a, d, x, y),
            (ValueStore::Dictionary(d), Some((r, c))) => kernel.apply_add_listed(a, d, x, y, r, c),
        }
    }
}

impl ValueStore {
    /// Serial rows `first .. first + ys.len()` of `y ← y + A·x`, each row summed as
    /// in [`ValueStore::apply`] (so the entries are bitwise those of a full
    /// product); returns the sum of the updated entries. `None` for the storages the
    /// fused step does not serve (f32 values, the dictionary).
    pub(super) fn rows_add<X: Gather + ?Sized>(
        &self,
        a: &SparseMatrix,
        x: &X,
        first: usize,
        ys: &mut [f64],
    ) -> Option<f64> {
        match self {
            ValueStore::F64 => {
                assert_eq!(x.len(), a.cols(), "spmv: x length");
                assert!(first + ys.len() <= a.rows(), "spmv: rows past the end");
                let ptr = a.indptr();
                Some(rows_add(
                    ptr.raw_storage(),
                    a.indices(),
                    a.data(),
                    x,
                    first,
                    ys,
                ))
            }
            ValueStore::Stencil(op) => Some(op.rows_add(x, first, ys)),
            ValueStore::F32(_) | ValueStore::Dictionary(_) => None,
        }
    }

    /// Whether [`ValueStore::rows_add`] serves this storage.
    pub(super) fn has_rows_add(&self) -> bool {
        matches!(self, ValueStore::F64 | ValueStore::Stencil(_))
    }

    /// Calls `f(row, column)` for every stored entry of the operator (`a` is the CSR
    /// matrix, not read by the stencil storage).
    pub(super) fn for_each_entry(&self, a: &SparseMatrix, mut f: impl FnMut(usize, usize)) {
        match self {
            ValueStore::Stencil(op) => op.for_each_entry(f),
            _ => {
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
