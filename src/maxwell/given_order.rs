//! The operators renumbered into the order the particles were given in.
//!
//! A set read from a file is stepped in scanline order
//! ([`crate::particles::Arrangement::into_scanline_order`]); what is written for the
//! user (the run outputs, the exported matrices) comes back in the file's order. For
//! a field vector whose blocks are the components' sets, entry `offset + i` of the
//! vector as given is entry `offset + u[i]` as stepped, `u` the set's
//! [`crate::particles::Arrangement::given_order`]; the operators as given are
//! `A' = Π_E A Π_Hᵀ` with those permutations.

use super::{ComponentBlock, CurlOperators};
use crate::error::Result;
use crate::memory::try_with_capacity;
use crate::operator::SparseMatrix;
use crate::particles::Arrangement;

/// For every entry of a field vector with blocks `blocks`, in the order given, its index
/// in the vector as stepped; `None` when every block's set is stepped in the order
/// given.
pub fn given_vector_order(arr: &Arrangement, blocks: &[ComponentBlock]) -> Option<Vec<usize>> {
    if blocks.iter().all(|b| arr.given_order(b.set).is_none()) {
        return None;
    }
    let len = blocks.iter().map(|b| b.offset + b.len).max().unwrap_or(0);
    let mut order: Vec<usize> = (0..len).collect();
    for b in blocks {
        if let Some(u) = arr.given_order(b.set) {
            for (i, &k) in u.iter().enumerate().take(b.len) {
                order[b.offset + i] = b.offset + k;
            }
        }
    }
    Some(order)
}

/// `A'` with `A'[r, c] = A[rows[r], cols[c]]`: row `r` of the result is row `rows[r]`
/// of `a` with every column `j` renamed `col_of[j]` (the inverse of `cols`), sorted.
fn renumbered(a: &SparseMatrix, rows: &[usize], col_of: &[usize]) -> Result<SparseMatrix> {
    const WHAT: &str = "the operators in the order given";
    let mut indptr = try_with_capacity(rows.len() + 1, WHAT)?;
    let mut indices = try_with_capacity(a.nnz(), WHAT)?;
    let mut data = try_with_capacity(a.nnz(), WHAT)?;
    indptr.push(0);
    let mut row: Vec<(u32, f64)> = Vec::new();
    for &r in rows {
        row.clear();
        if let Some(v) = a.outer_view(r) {
            row.extend(v.iter().map(|(j, &x)| (col_of[j] as u32, x)));
        }
        row.sort_unstable_by_key(|e| e.0);
        indices.extend(row.iter().map(|e| e.0));
        data.extend(row.iter().map(|e| e.1));
        indptr.push(indices.len());
    }
    Ok(SparseMatrix::new(
        (rows.len(), col_of.len()),
        indptr,
        indices,
        data,
    ))
}

/// The inverse permutation of `order`.
fn inverse(order: &[usize]) -> Vec<usize> {
    let mut inv = vec![0; order.len()];
    for (k, &i) in order.iter().enumerate() {
        inv[i] = k;
    }
    inv
}

/// The vectors as given: `v'[k] = v[order[k]]`.
pub fn vector_in_given_order(v: &[f64], order: &[usize]) -> Vec<f64> {
    order.iter().map(|&i| v[i]).collect()
}

impl CurlOperators {
    /// The operators with the rows and columns of every block in the order its set's
    /// particles were given in (see the module docs); `None` when every set is stepped
    /// in that order.
    ///
    /// # Errors
    /// When the copy cannot be allocated.
    pub fn in_given_order(&self, arr: &Arrangement) -> Result<Option<CurlOperators>> {
        let e = given_vector_order(arr, &self.e_blocks);
        let h = given_vector_order(arr, &self.h_blocks);
        if e.is_none() && h.is_none() {
            return Ok(None);
        }
        let e = e.unwrap_or_else(|| (0..self.e_len()).collect());
        let h = h.unwrap_or_else(|| (0..self.h_len()).collect());
        let (e_of, h_of) = (inverse(&e), inverse(&h));
        Ok(Some(CurlOperators {
            polarization: self.polarization,
            e_blocks: self.e_blocks.clone(),
            h_blocks: self.h_blocks.clone(),
            c_eh: renumbered(&self.c_eh, &e, &h_of)?,
            c_he: renumbered(&self.c_he, &h, &e_of)?,
            dt: self.dt,
        }))
    }
}
