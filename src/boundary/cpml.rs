//! Building the convolutional PML of the `pml` faces from assembled operators.

use super::pml_stage::{PmlStage, PmlTerm};
use crate::maxwell::{e_terms, h_terms, CurlOperators, CurlTerm, Medium};
use crate::operator::SparseMatrix;
use crate::particles::Arrangement;
use crate::scene::{BoundarySpec, FaceKind, PmlSpec};
use serde::Serialize;

/// The graded CPML profile of one layer (see [`PmlSpec`] for the formulas).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PmlProfile {
    /// σ_max (S/m).
    pub sigma_max: f64,
    /// κ_max.
    pub kappa_max: f64,
    /// α_max (S/m).
    pub alpha_max: f64,
    /// Grading exponent m.
    pub order: f64,
    /// Thickness d (m).
    pub thickness: f64,
}

impl PmlProfile {
    /// The profile of `spec` for spacing `dx` in a medium of impedance `eta`:
    /// σ_max = −(m + 1) ln R₀ / (2 η d) (Taflove & Hagness, 3rd ed., eq. 7.61).
    pub fn new(spec: &PmlSpec, dx: f64, eta: f64) -> Self {
        let d = spec.layers * dx;
        PmlProfile {
            sigma_max: -(spec.order + 1.0) * spec.reflection.ln() / (2.0 * eta * d),
            kappa_max: spec.kappa_max,
            alpha_max: spec.alpha_max,
            order: spec.order,
            thickness: d,
        }
    }

    /// `(σ, κ, α)` at relative depth ρ ∈ [0, 1].
    pub fn at(&self, rho: f64) -> (f64, f64, f64) {
        let g = rho.powf(self.order);
        (
            self.sigma_max * g,
            1.0 + (self.kappa_max - 1.0) * g,
            self.alpha_max * (1.0 - rho),
        )
    }

    /// The recursive-convolution coefficients `(b, c)` at depth ρ for step `dt` in a
    /// medium of permittivity `eps` (see [`PmlStage`]).
    pub fn coefficients(&self, rho: f64, dt: f64, eps: f64) -> (f64, f64, f64) {
        let (sigma, kappa, alpha) = self.at(rho);
        let b = (-(sigma / kappa + alpha) * dt / eps).exp();
        let denom = sigma * kappa + kappa * kappa * alpha;
        let c = if denom > 0.0 {
            sigma * (b - 1.0) / denom
        } else {
            0.0
        };
        (b, c, kappa)
    }
}

/// What the PML covers.
#[derive(Debug, Clone, Default, Serialize)]
pub struct CpmlReport {
    /// Thickness in cells.
    pub layers: f64,
    /// σ_max (S/m).
    pub sigma_max: f64,
    /// E rows with an auxiliary field (counted per term).
    pub e_rows: usize,
    /// H rows with an auxiliary field (counted per term).
    pub h_rows: usize,
}

/// Depth ρ ∈ (0, 1] of coordinate `x` into the PML of axis faces `kinds`, or `None`
/// outside every layer.
fn depth(x: f64, lo: f64, hi: f64, d: f64, kinds: [FaceKind; 2]) -> Option<f64> {
    let mut rho: Option<f64> = None;
    if kinds[0] == FaceKind::Pml && x < lo + d {
        rho = Some(((lo + d - x) / d).min(1.0));
    }
    if kinds[1] == FaceKind::Pml && x > hi - d {
        let r = ((x - (hi - d)) / d).min(1.0);
        rho = Some(rho.map_or(r, |q| q.max(r)));
    }
    rho.filter(|&r| r > 0.0)
}

/// One term's layer rows: extracts the entries of `term` on rows inside the layer of
/// its derivative axis into a [`PmlTerm`] and divides them by κ in the operator.
#[allow(clippy::too_many_arguments)]
fn term_layer(
    m: &mut SparseMatrix,
    ops_blocks: (usize, usize, usize, usize),
    positions: &dyn Fn(usize) -> f64,
    lo: f64,
    hi: f64,
    kinds: [FaceKind; 2],
    profile: &PmlProfile,
    dt: f64,
    eps: f64,
) -> Option<PmlTerm> {
    let (row_off, row_len, col_off, col_len) = ops_blocks;
    let cols = m.cols();
    let ptr: Vec<usize> = m.indptr().raw_storage().to_vec();
    let idx: Vec<u32> = m.indices().to_vec();
    let mut rows = Vec::new();
    let mut indptr = vec![0usize];
    let mut indices = Vec::new();
    let mut data = Vec::new();
    let mut bs = Vec::new();
    let mut cs = Vec::new();
    let values = m.data_mut();
    for i in 0..row_len {
        let Some(rho) = depth(positions(i), lo, hi, profile.thickness, kinds) else {
            continue;
        };
        let (b, c, kappa) = profile.coefficients(rho, dt, eps);
        let r = row_off + i;
        for p in ptr[r]..ptr[r + 1] {
            let j = idx[p] as usize;
            if j >= col_off && j < col_off + col_len {
                indices.push(j as u32);
                data.push(values[p]);
                values[p] /= kappa;
            }
        }
        indptr.push(indices.len());
        rows.push(r as u32);
        bs.push(b);
        cs.push(c);
    }
    if rows.is_empty() {
        return None;
    }
    let d = SparseMatrix::new((rows.len(), cols), indptr, indices, data);
    Some(PmlTerm::new(rows, d, bs, cs))
}

/// The CPML of every `pml` face of `spec` for operators already scaled to their
/// final dt (`ops.dt`): returns the E and H stages and folds 1/κ into the operators.
/// `lo`, `hi` are the domain box; the layers lie inside it.
pub fn build_cpml(
    arr: &Arrangement,
    ops: &mut CurlOperators,
    spec: &BoundarySpec,
    lo: &[f64],
    hi: &[f64],
    medium: Medium,
) -> (PmlStage, PmlStage, CpmlReport) {
    let dim = arr.polarization.dim();
    let eta = (medium.mu / medium.eps).sqrt();
    let profile = PmlProfile::new(&spec.pml, arr.dx, eta);
    let dt = ops.dt;
    let mut e = PmlStage::default();
    let mut h = PmlStage::default();
    let terms: Vec<CurlTerm> = e_terms(ops.polarization)
        .iter()
        .chain(h_terms(ops.polarization))
        .copied()
        .collect();
    for term in terms {
        let kinds = spec.faces(dim, term.axis);
        if !kinds.contains(&FaceKind::Pml) {
            continue;
        }
        let rb = ops.block(term.target).expect("target block");
        let cb = ops.block(term.source).expect("source block");
        let set = &arr.sets[rb.set];
        let axis = term.axis;
        let pos = |i: usize| set.position(i)[axis];
        let electric = term.target.is_electric();
        let m = if electric {
            &mut ops.c_eh
        } else {
            &mut ops.c_he
        };
        if let Some(t) = term_layer(
            m,
            (rb.offset, rb.len, cb.offset, cb.len),
            &pos,
            lo[axis],
            hi[axis],
            kinds,
            &profile,
            dt,
            medium.eps,
        ) {
            if electric {
                e.push(t);
            } else {
                h.push(t);
            }
        }
    }
    let report = CpmlReport {
        layers: spec.pml.layers,
        sigma_max: profile.sigma_max,
        e_rows: e.rows(),
        h_rows: h.rows(),
    };
    (e, h, report)
}
