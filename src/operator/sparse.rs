//! The sparse matrix type of the crate.

/// CSR matrix with `f64` values, `u32` column indices and `usize` row pointers.
///
/// Row = destination (target particle), column = source particle. The `u32` column
/// index keeps the traffic at 12 bytes per nonzero in the stepping kernel.
pub type SparseMatrix = sprs::CsMatI<f64, u32, usize>;

/// Dense row-major copy of `m`, for tests and small analyses.
pub fn sparse_to_dense(m: &SparseMatrix) -> nalgebra::DMatrix<f64> {
    let mut d = nalgebra::DMatrix::zeros(m.rows(), m.cols());
    for (v, (i, j)) in m.iter() {
        d[(i as usize, j as usize)] += *v;
    }
    d
}

/// CSR copy of a dense matrix, keeping entries that are not exactly zero.
pub fn dense_to_sparse(d: &nalgebra::DMatrix<f64>) -> SparseMatrix {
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
