//! The sparse matrix type of the crate.

use faer::{Mat, MatRef};

/// CSR matrix with `f64` values, `u32` column indices and `usize` row pointers.
///
/// Row = destination (target particle), column = source particle. The `u32` column
/// index keeps the traffic at 12 bytes per nonzero in the stepping kernel.
pub type SparseMatrix = sprs::CsMatI<f64, u32, usize>;

/// Dense copy of `m` (faer's column-major `Mat`), for tests and small analyses.
pub fn sparse_to_dense(m: &SparseMatrix) -> Mat<f64> {
    let mut d = Mat::zeros(m.rows(), m.cols());
    for (v, (i, j)) in m.iter() {
        d[(i as usize, j as usize)] += *v;
    }
    d
}

/// CSR copy of a dense matrix, keeping entries that are not exactly zero.
pub fn dense_to_sparse(d: MatRef<'_, f64>) -> SparseMatrix {
    let mut indptr = vec![0usize];
    let mut indices = Vec::new();
    let mut data = Vec::new();
    for i in 0..d.nrows() {
        for j in 0..d.ncols() {
            if d[(i, j)] != 0.0 {
                indices.push(j as u32);
                data.push(d[(i, j)]);
            }
        }
        indptr.push(indices.len());
    }
    SparseMatrix::new((d.nrows(), d.ncols()), indptr, indices, data)
}
