//! The per-entry materials of the E and H vectors and how they enter the operators.

use super::pec_surface::{surface_projection, SurfacePair};
use crate::maxwell::CurlOperators;
use crate::operator::SparseMatrix;

/// Material values per field-vector entry, relative to ε0 and μ0.
///
/// The curl operators are assembled for the homogeneous `[medium]`
/// (ε = ε0·ε_bg, μ = μ0·μ_bg); [`MaterialMap::apply`] turns them into those of the
/// sampled media. σ and σ_m are carried for the loss update of the stepper, not
/// applied here.
///
/// # Invariants
/// `eps_r`, `sigma`, `pec` have the length of the E vector, `mu_r`, `sigma_m` that of
/// the H vector; ε_r, μ_r > 0, σ, σ_m ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialMap {
    /// ε_r per E entry (the effective diagonal after subpixel averaging).
    pub eps_r: Vec<f64>,
    /// μ_r per H entry.
    pub mu_r: Vec<f64>,
    /// σ per E entry (S/m).
    pub sigma: Vec<f64>,
    /// σ_m per H entry (Ω/m).
    pub sigma_m: Vec<f64>,
    /// Whether the E entry lies in a perfect electric conductor (held at 0).
    pub pec: Vec<bool>,
    /// In-plane E particles on a PEC surface (2-D body-fitted rings): the entries of
    /// their x and y components and the unit normal `n` there. Only the tangential
    /// component is held at zero ([`MaterialMap::apply`]).
    pub pec_surface: Vec<SurfacePair>,
    /// Whether the H entry is a body-fitted particle inside a PEC object (held at 0).
    pub h_in_pec: Vec<bool>,
    /// Number of entries (E and H) whose cell or position met an object.
    pub touched: usize,
}

impl MaterialMap {
    /// Whether no object touched any particle (the map changes nothing).
    pub fn is_trivial(&self) -> bool {
        self.touched == 0
    }

    /// Folds the map into operators assembled for the background `[medium]`
    /// (ε_bg = `eps_bg_r`, μ_bg = `mu_bg_r`, relative to ε0, μ0) and into their energy
    /// weights `ε_bg ε0 V`, `μ_bg μ0 V`:
    ///
    /// ```text
    /// C_EH[i, :] ← (ε_bg/ε_r,i) C_EH[i, :]     w_E,i ← (ε_r,i/ε_bg) w_E,i
    /// C_HE[j, :] ← (μ_bg/μ_r,j) C_HE[j, :]     w_H,j ← (μ_r,j/μ_bg) w_H,j
    /// ```
    /// and for every PEC entry i the row i of C_EH and the column i of C_HE are zeroed
    /// (E_i is never updated, so it stays at its initial value — 0 — and no H sees it).
    ///
    /// With `M = diag(w)`, `M_E C_EH` and `M_H C_HE` are unchanged by the scaling, and
    /// zeroing row i of the one and column i of the other zeroes the same entries of
    /// `M_E C_EH` and `(M_H C_HE)ᵀ`; so `M_E C_EH = −(M_H C_HE)ᵀ` holds afterwards
    /// whenever it held before: a skew-adjoint pair stays skew-adjoint in the new
    /// energy inner product, and lossless media conserve the discrete energy.
    ///
    /// Every H entry of [`MaterialMap::h_in_pec`] has its row of C_HE and its column of
    /// C_EH zeroed, as a PEC E entry (the same argument keeps the pair skew-adjoint).
    ///
    /// For every particle of [`MaterialMap::pec_surface`], the projection onto the
    /// normal that is orthogonal in the energy inner product, `P = n nᵀ M / (nᵀ M n)` on
    /// its (Ex, Ey) entries with their weights `M = diag(w_x, w_y)` (identity
    /// elsewhere), is applied on both sides:
    ///
    /// ```text
    /// C_EH ← P C_EH,     C_HE ← C_HE P,
    /// ```
    /// so E stays in the range of P, span(n) (its tangential part is zero on the
    /// surface, E·t = 0, and its normal part, which a surface charge carries, is free).
    /// `M_E P = n nᵀ M_E·(…)` is symmetric, so `M_E P = Pᵀ M_E` and `M_E P C_EH =
    /// −(M_H C_HE P)ᵀ`: the pair stays skew-adjoint. (The two weights of a particle
    /// differ when the volumes are fitted per set, `domain.volumes = "moments"`.)
    pub fn apply(
        &self,
        ops: &mut CurlOperators,
        e_weights: &mut [f64],
        h_weights: &mut [f64],
        eps_bg_r: f64,
        mu_bg_r: f64,
    ) {
        assert_eq!(self.eps_r.len(), ops.e_len(), "MaterialMap: E length");
        assert_eq!(self.mu_r.len(), ops.h_len(), "MaterialMap: H length");
        let e_scale: Vec<f64> = self.eps_r.iter().map(|&e| eps_bg_r / e).collect();
        let h_scale: Vec<f64> = self.mu_r.iter().map(|&m| mu_bg_r / m).collect();
        scale_rows(&mut ops.c_eh, &e_scale);
        scale_rows(&mut ops.c_he, &h_scale);
        hold_at_zero(&mut ops.c_eh, &mut ops.c_he, &self.pec);
        hold_at_zero(&mut ops.c_he, &mut ops.c_eh, &self.h_in_pec);
        for (w, e) in e_weights.iter_mut().zip(&self.eps_r) {
            *w *= e / eps_bg_r;
        }
        if !self.pec_surface.is_empty() {
            let p = surface_projection(&self.pec_surface, e_weights);
            ops.c_eh = &p * &ops.c_eh;
            ops.c_he = &ops.c_he * &p;
        }
        for (w, m) in h_weights.iter_mut().zip(&self.mu_r) {
            *w *= m / mu_bg_r;
        }
    }
}

/// Holds the entries marked in `held` at zero: their rows of `rows` (the operator that
/// updates them) and their columns of `cols` (the one that reads them) are zeroed, so
/// they keep their initial value, 0, and nothing sees them.
fn hold_at_zero(rows: &mut SparseMatrix, cols: &mut SparseMatrix, held: &[bool]) {
    if !held.iter().any(|&h| h) {
        return;
    }
    let keep: Vec<f64> = held.iter().map(|&h| if h { 0.0 } else { 1.0 }).collect();
    scale_rows(rows, &keep);
    let indices: Vec<u32> = cols.indices().to_vec();
    for (v, j) in cols.data_mut().iter_mut().zip(indices) {
        if held[j as usize] {
            *v = 0.0;
        }
    }
}

fn scale_rows(m: &mut SparseMatrix, scale: &[f64]) {
    let indptr: Vec<usize> = m.indptr().raw_storage().to_vec();
    let data = m.data_mut();
    for (i, s) in scale.iter().enumerate() {
        if *s != 1.0 {
            data[indptr[i]..indptr[i + 1]]
                .iter_mut()
                .for_each(|v| *v *= s);
        }
    }
}
