//! First-order correction of the assembled SPH derivatives, row by row.

use super::{all_terms, CurlOperators};
use crate::particles::Arrangement;
use serde::{Deserialize, Serialize};

/// How the assembled derivatives are corrected (scene key `kernel.correction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Correction {
    /// The plain SPH sums `G_a[i, j] = V_j ∂_a W(x_i − x_j)` (default).
    #[default]
    None,
    /// Every row of every curl term is rescaled so that (8) and the diagonal of (9)
    /// hold exactly on that row (see [`correct_curl`]).
    Linear,
    /// The pair is corrected as one object: exact for polynomials of degree
    /// `kernel.correction_degree` in both directions on interior rows, and skew-adjoint
    /// by construction (see [`super::correct_curl_global`]).
    Global,
}

impl Correction {
    /// Name as written in scenes.
    pub fn name(self) -> &'static str {
        match self {
            Correction::None => "none",
            Correction::Linear => "linear",
            Correction::Global => "global",
        }
    }
}

/// What [`correct_curl`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct CorrectionStats {
    /// Rows (per curl term) given the full linear correction.
    pub rows: usize,
    /// Rows where the 2 × 2 system was singular (e.g. a single neighbour) and only the
    /// diagonal of (9) was restored, `α = 1/S1, β = 0`.
    pub fallback_rows: usize,
    /// Rows with no entry, left alone.
    pub empty_rows: usize,
}

/// Applies the linear correction to every term block of `ops` (both operators).
///
/// For a target particle i and a curl term `∂_a S` with gradient entries g_j (the block
/// of the curl operator divided by its factor `sign · dt/ε` or `sign · dt/μ`) and
/// offsets `d_j = (x_j − x_i)_a`, the corrected entries are
/// ```text
/// g̃_j = g_j (α + β d_j),   [S0 S1; S1 S2] [α; β] = [0; 1],   S_k = Σ_j g_j d_j^k,
/// ```
/// so that `Σ_j g̃_j = 0` (condition 8) and `Σ_j g̃_j d_j = 1` (the a = r entry of 9)
/// hold to rounding on every row, boundary rows included: constants are
/// differentiated to zero and linear functions along the axis exactly. In 1-D this is
/// all of (8) and (9). On a uniform lattice's interior rows S0 = S2 = 0 and the
/// correction reduces to the renormalisation `g_j / S1`; the off-diagonal (9) entries
/// of 2-D rows are left as assembled. This is a kernel-gradient correction in the sense
/// of Bonet & Lok (Comput. Methods Appl. Mech. Engrg. 180 (1999) 97) and of the
/// corrective formulation of Ala et al. (J. Comput. Appl. Math. 210 (2007) 34),
/// restricted to the terms a curl update needs. It breaks the structure
/// `G(H←E) = −(V_E/V_H) G(E←H)ᵀ`, so the corrected pair is no longer skew-adjoint;
/// see [`super::pair_operators`] for the remedy.
///
/// `eps`, `mu` are the materials folded into the rows. Rows where `D = S0 S2 − S1²` is
/// below `1e-8 S1²` in magnitude fall back to `α = 1/S1, β = 0`. Along a periodic axis
/// `d_j` is the minimum-image offset.
pub fn correct_curl(
    ops: &mut CurlOperators,
    arr: &Arrangement,
    eps: f64,
    mu: f64,
) -> CorrectionStats {
    let mut stats = CorrectionStats::default();
    let dt = ops.dt;
    for t in all_terms(ops) {
        let rb = ops.block(t.target).expect("target block");
        let cb = ops.block(t.source).expect("source block");
        let (target, source) = (&arr.sets[rb.set], &arr.sets[cb.set]);
        let electric = t.target.is_electric();
        let factor = f64::from(t.sign) * dt / if electric { eps } else { mu };
        let m = if electric {
            &mut ops.c_eh
        } else {
            &mut ops.c_he
        };
        let indptr: Vec<usize> = m.indptr().raw_storage().to_vec();
        let indices: Vec<u32> = m.indices().to_vec();
        let data = m.data_mut();
        let (lo, hi) = (cb.offset as u32, (cb.offset + cb.len) as u32);
        for i in 0..rb.len {
            let row = rb.offset + i;
            let xi = target.position(i)[t.axis];
            let periodic = arr.periodicity;
            let span = indptr[row]..indptr[row + 1];
            let first = span.start + indices[span.clone()].partition_point(|&j| j < lo);
            let last = span.start + indices[span].partition_point(|&j| j < hi);
            if first == last {
                stats.empty_rows += 1;
                continue;
            }
            let offsets: Vec<f64> = indices[first..last]
                .iter()
                .map(|&j| {
                    periodic.reduce(t.axis, source.position(j as usize - cb.offset)[t.axis] - xi)
                })
                .collect();
            let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
            for (&v, &d) in data[first..last].iter().zip(&offsets) {
                let g = v / factor;
                s0 += g;
                s1 += g * d;
                s2 += g * d * d;
            }
            let det = s0 * s2 - s1 * s1;
            let (alpha, beta) = if det.is_finite() && det.abs() > 1e-8 * s1 * s1 {
                stats.rows += 1;
                (-s1 / det, s0 / det)
            } else if s1 != 0.0 {
                stats.fallback_rows += 1;
                (1.0 / s1, 0.0)
            } else {
                stats.empty_rows += 1;
                continue;
            };
            for (v, &d) in data[first..last].iter_mut().zip(&offsets) {
                *v *= alpha + beta * d;
            }
        }
    }
    stats
}
