//! How the stepping kernel stores operator values: plain f64, an f32 copy, or a
//! dictionary of distinct rows.
//!
//! On a uniform lattice most rows carry the same value sequence: the default scene's
//! C_EH has 160 801 rows but only 576 bitwise-distinct value rows, C_HE 320 800 rows
//! and 44. A [`ValueDictionary`] keeps each distinct sequence once plus one 4-byte
//! entry id per row, so a row costs its column indices, its row pointer and the id
//! instead of 12 bytes per nonzero — with bitwise the same products, since the values
//! are the same numbers summed in the same order.

use super::SpmvKernel;
use crate::operator::SparseMatrix;
use std::collections::HashMap;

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

    /// Values of row `i` of length `len`.
    #[inline(always)]
    pub fn row(&self, i: usize, len: usize) -> &[f64] {
        let s = self.start[self.entry[i] as usize] as usize;
        &self.values[s..s + len]
    }
}

/// Value storage of one operator in the stepper.
#[derive(Debug, Clone)]
pub enum ValueStore {
    /// The matrix's own f64 values.
    F64,
    /// An f32 copy (8 bytes per nonzero with the index).
    F32(Vec<f32>),
    /// Distinct rows once, one id per row.
    Dictionary(ValueDictionary),
}

impl ValueStore {
    /// `y ← y + A x` over all rows, or over `listed = (rows, cuts)` only.
    pub fn apply(
        &self,
        kernel: &SpmvKernel,
        a: &SparseMatrix,
        x: &[f64],
        y: &mut [f64],
        listed: Option<(&[u32], &[usize])>,
    ) -> f64 {
        match (self, listed) {
            (ValueStore::F64, None) => kernel.apply_add(a, x, y),
            (ValueStore::F64, Some((r, c))) => kernel.apply_add_listed(a, x, y, r, c),
            (ValueStore::F32(v), None) => kernel.apply_add_values(a, v, x, y),
            (ValueStore::F32(v), Some((r, c))) => kernel.apply_add_listed_values(a, v, x, y, r, c),
            (ValueStore::Dictionary(d), l) => kernel.apply_add_dictionary(a, d, x, y, l),
        }
    }
}
