//! Recovering the gradient matrix of each curl term from assembled curl operators.

use super::{e_terms, h_terms, CurlOperators, CurlTerm};
use crate::operator::SparseMatrix;

/// The gradient `G_a(T ← S)` of `term`, read back from the block of `C_EH` (or `C_HE`)
/// that the term filled: `block = sign · dt/m · G` with `m = ε` or `μ`.
pub fn term_gradient(ops: &CurlOperators, term: &CurlTerm, eps: f64, mu: f64) -> SparseMatrix {
    let electric = term.target.is_electric();
    let (m, material) = if electric {
        (&ops.c_eh, eps)
    } else {
        (&ops.c_he, mu)
    };
    let rb = ops.block(term.target).expect("target block");
    let cb = ops.block(term.source).expect("source block");
    let scale = material / (f64::from(term.sign) * ops.dt);
    let mut indptr = vec![0usize];
    let mut indices = Vec::new();
    let mut data = Vec::new();
    for i in rb.offset..rb.offset + rb.len {
        let row = m.outer_view(i).expect("row in range");
        for (j, &v) in row.iter() {
            if j >= cb.offset && j < cb.offset + cb.len {
                indices.push((j - cb.offset) as u32);
                data.push(v * scale);
            }
        }
        indptr.push(indices.len());
    }
    SparseMatrix::new((rb.len, cb.len), indptr, indices, data)
}

/// All curl terms of the operators' polarization, E update first.
pub fn all_terms(ops: &CurlOperators) -> Vec<CurlTerm> {
    e_terms(ops.polarization)
        .iter()
        .chain(h_terms(ops.polarization))
        .copied()
        .collect()
}
