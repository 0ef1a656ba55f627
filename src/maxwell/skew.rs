//! Making the leapfrog pair skew-adjoint in the energy inner product.

use super::CurlOperators;
use crate::operator::SparseMatrix;
use serde::{Deserialize, Serialize};

/// How C_HE is related to C_EH (scene key `kernel.pairing`).
///
/// With `M_E = diag(ε V_E)` and `M_H = diag(μ V_H)` (the energy weights), a pair with
/// `C_HE = −M_H⁻¹ C_EHᵀ M_E` is skew-adjoint: leapfrog conserves the discrete energy
/// exactly and is stable iff dt < dt_max (Lanczos). Plain SPH sums have this structure
/// for *any* volumes and positions, because `∂W` is odd:
/// `G(H←E)[j, i] = V_E,i ∂W(y_j − x_i) = −(V_E,i/V_H,j) G(E←H)[i, j]`. A row-relative
/// drop tolerance or a row-wise correction ([`super::correct_curl`]) breaks it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pairing {
    /// C_EH and C_HE as assembled (default).
    #[default]
    Independent,
    /// `C_HE ← −M_H⁻¹ C_EHᵀ M_E`: the E update keeps its (corrected) derivatives, the H
    /// update uses their adjoint.
    Skew,
    /// The skew-adjoint part of the assembled pair,
    /// `C_EH ← ½(C_EH − M_E⁻¹ C_HEᵀ M_H)`, `C_HE ← ½(C_HE − M_H⁻¹ C_EHᵀ M_E)`: the
    /// closest skew-adjoint pair in the energy norm, symmetric in E and H.
    SkewMean,
}

impl Pairing {
    /// Name as written in scenes.
    pub fn name(self) -> &'static str {
        match self {
            Pairing::Independent => "independent",
            Pairing::Skew => "skew",
            Pairing::SkewMean => "skew_mean",
        }
    }
}

/// The negative adjoint `−W_c⁻¹ Aᵀ W_r` of `a` in the weighted inner products, with
/// `W_r = diag(w_rows)` weighing the space `a` maps into (its rows) and
/// `W_c = diag(w_cols)` the space it maps from (its columns): entry
/// `[j, i] = −a[i, j] · w_rows[i] / w_cols[j]`. For `a = C_EH` and the energy weights
/// this is `−M_H⁻¹ C_EHᵀ M_E`.
///
/// # Panics
/// If the weights do not match the shape of `a`.
pub fn negative_adjoint(a: &SparseMatrix, w_rows: &[f64], w_cols: &[f64]) -> SparseMatrix {
    assert_eq!(a.rows(), w_rows.len(), "negative_adjoint: row weights");
    assert_eq!(a.cols(), w_cols.len(), "negative_adjoint: column weights");
    let mut t: SparseMatrix = a.transpose_view().to_csr();
    let indptr: Vec<usize> = t.indptr().raw_storage().to_vec();
    let indices: Vec<u32> = t.indices().to_vec();
    let data = t.data_mut();
    for j in 0..indptr.len() - 1 {
        for k in indptr[j]..indptr[j + 1] {
            data[k] *= -w_rows[indices[k] as usize] / w_cols[j];
        }
    }
    t
}

/// Rebuilds the pair according to `pairing` with the energy weights `e_weights = ε V_E`
/// and `h_weights = μ V_H` (see [`Pairing`]). `Independent` leaves it unchanged.
///
/// # Panics
/// If the weights do not match the vector lengths.
pub fn pair_operators(
    ops: &mut CurlOperators,
    e_weights: &[f64],
    h_weights: &[f64],
    pairing: Pairing,
) {
    assert_eq!(e_weights.len(), ops.e_len(), "pair_operators: E weights");
    assert_eq!(h_weights.len(), ops.h_len(), "pair_operators: H weights");
    match pairing {
        Pairing::Independent => {}
        Pairing::Skew => {
            ops.c_he = negative_adjoint(&ops.c_eh, e_weights, h_weights);
        }
        Pairing::SkewMean => {
            let from_he = negative_adjoint(&ops.c_he, h_weights, e_weights);
            let c_eh: SparseMatrix = &(&ops.c_eh + &from_he) * 0.5;
            ops.c_he = negative_adjoint(&c_eh, e_weights, h_weights);
            ops.c_eh = c_eh;
        }
    }
}
