//! Consistency conditions (7)–(9) of the paper as row sums of assembled matrices.
//!
//! With the gradient taken with respect to the target particle (see
//! [`crate::operator::OperatorBuilder`]) the conditions read, for every target row i:
//!
//! ```text
//! (7, k = 0)  Σ_j W[i,j]                       = 1
//! (8)         Σ_j G_a[i,j]                     = 0
//! (9)         Σ_j (x_j − x_i)_r · G_a[i,j]      = δ_ar
//! ```
//! Condition (9) is evaluated as the sum of differences, not as `G_a·x_r − x_r∘(G_a·1)`,
//! to avoid cancellation far from the origin; the two are equal in exact arithmetic.
//! Residuals are reported separately for interior rows (the whole support of the
//! target lies inside the bounding box of the source set, so on a lattice every
//! source the kernel reaches exists) and boundary rows.

use super::SparseMatrix;
use crate::particles::{ball_inside, ParticleSet};
use serde::Serialize;

/// Max and RMS of a residual over interior and boundary rows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ResidualStats {
    /// max |residual| over interior rows (0 if there are none).
    pub interior_max: f64,
    /// RMS residual over interior rows.
    pub interior_rms: f64,
    /// max |residual| over boundary rows.
    pub boundary_max: f64,
    /// RMS residual over boundary rows.
    pub boundary_rms: f64,
    /// Number of interior rows.
    pub interior_rows: usize,
    /// Number of boundary rows.
    pub boundary_rows: usize,
}

impl ResidualStats {
    /// Statistics of `residual` (one value per row, possibly several per row flattened
    /// as `rows × k`) split by `interior`.
    pub fn from_rows(residual: &[f64], k: usize, interior: &[bool]) -> Self {
        let (mut imax, mut isum, mut bmax, mut bsum) = (0.0f64, 0.0, 0.0f64, 0.0);
        let (mut ni, mut nb) = (0usize, 0usize);
        for (i, &inside) in interior.iter().enumerate() {
            for v in &residual[i * k..(i + 1) * k] {
                let a = v.abs();
                if inside {
                    imax = imax.max(a);
                    isum += a * a;
                } else {
                    bmax = bmax.max(a);
                    bsum += a * a;
                }
            }
            if inside {
                ni += 1;
            } else {
                nb += 1;
            }
        }
        let rms = |s: f64, n: usize| {
            if n == 0 {
                0.0
            } else {
                (s / (n * k) as f64).sqrt()
            }
        };
        ResidualStats {
            interior_max: imax,
            interior_rms: rms(isum, ni),
            boundary_max: bmax,
            boundary_rms: rms(bsum, nb),
            interior_rows: ni,
            boundary_rows: nb,
        }
    }

    /// Element-wise worst of two statistics (max of maxima and of RMS values).
    pub fn worst(self, o: ResidualStats) -> ResidualStats {
        ResidualStats {
            interior_max: self.interior_max.max(o.interior_max),
            interior_rms: self.interior_rms.max(o.interior_rms),
            boundary_max: self.boundary_max.max(o.boundary_max),
            boundary_rms: self.boundary_rms.max(o.boundary_rms),
            interior_rows: self.interior_rows.max(o.interior_rows),
            boundary_rows: self.boundary_rows.max(o.boundary_rows),
        }
    }
}

/// Streaming version of [`ResidualStats::from_rows`]: feed rows one at a time.
#[derive(Debug, Clone, Copy, Default)]
pub struct ResidualAccumulator {
    imax: f64,
    isum: f64,
    bmax: f64,
    bsum: f64,
    ni: usize,
    nb: usize,
    k: usize,
}

impl ResidualAccumulator {
    /// Adds one row's residuals (`k` values, the same `k` for every row).
    pub fn push_row(&mut self, values: &[f64], interior: bool) {
        self.k = values.len();
        for v in values {
            let a = v.abs();
            if interior {
                self.imax = self.imax.max(a);
                self.isum += a * a;
            } else {
                self.bmax = self.bmax.max(a);
                self.bsum += a * a;
            }
        }
        if interior {
            self.ni += 1;
        } else {
            self.nb += 1;
        }
    }

    /// Adds the rows of `other` (fed after this one's): maxima and counts exactly,
    /// the sums of squares in the order of the merges.
    pub fn merge(&mut self, other: &ResidualAccumulator) {
        self.k = self.k.max(other.k);
        self.imax = self.imax.max(other.imax);
        self.bmax = self.bmax.max(other.bmax);
        self.isum += other.isum;
        self.bsum += other.bsum;
        self.ni += other.ni;
        self.nb += other.nb;
    }

    /// The statistics.
    pub fn finish(&self) -> ResidualStats {
        let k = self.k.max(1);
        let rms = |s: f64, n: usize| {
            if n == 0 {
                0.0
            } else {
                (s / (n * k) as f64).sqrt()
            }
        };
        ResidualStats {
            interior_max: self.imax,
            interior_rms: rms(self.isum, self.ni),
            boundary_max: self.bmax,
            boundary_rms: rms(self.bsum, self.nb),
            interior_rows: self.ni,
            boundary_rows: self.nb,
        }
    }
}

/// Rows of `target` whose support ball of `radius` lies inside the bounding box of
/// `source` (interior rows).
pub fn interior_rows(target: &ParticleSet, source: &ParticleSet, radius: f64) -> Vec<bool> {
    let dim = target.dim();
    let Some((lo, hi)) = source.bounds() else {
        return vec![false; target.len()];
    };
    (0..target.len())
        .map(|i| ball_inside(target.position(i), radius, lo, hi, dim))
        .collect()
}

/// Residuals of one gradient matrix `G_a` (axis `a`).
#[derive(Debug, Clone)]
pub struct GradientResiduals {
    /// (8): `Σ_j G_a[i,j]` per row.
    pub order0: Vec<f64>,
    /// (9): `Σ_j (x_j − x_i)_r G_a[i,j] − δ_ar`, `dim` values per row (r fastest).
    pub order1: Vec<f64>,
}

/// Residuals (8) and (9) of `G_a(T ← S)`.
pub fn gradient_residuals(
    g: &SparseMatrix,
    axis: usize,
    target: &ParticleSet,
    source: &ParticleSet,
) -> GradientResiduals {
    let dim = target.dim();
    let mut order0 = vec![0.0; g.rows()];
    let mut order1 = vec![0.0; g.rows() * dim];
    for (i, row) in g.outer_iterator().enumerate() {
        let p = target.position(i);
        let mut s0 = 0.0;
        let mut s1 = [0.0; 3];
        for (j, &v) in row.iter() {
            let q = source.position(j);
            s0 += v;
            for r in 0..dim {
                s1[r] += (q[r] - p[r]) * v;
            }
        }
        order0[i] = s0;
        for r in 0..dim {
            order1[i * dim + r] = s1[r] - if r == axis { 1.0 } else { 0.0 };
        }
    }
    GradientResiduals { order0, order1 }
}

/// Residual (7), k = 0: `Σ_j W[i,j] − 1` per row.
pub fn interpolation_residuals(w: &SparseMatrix) -> Vec<f64> {
    w.outer_iterator()
        .map(|row| row.data().iter().sum::<f64>() - 1.0)
        .collect()
}
