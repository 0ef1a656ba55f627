//! The full spectrum of the leapfrog iteration of a small operator pair.

use crate::maxwell::CurlOperators;
use crate::operator::sparse_to_dense;
use crate::stepper::skew_defect;
use faer::Side;
use num_complex::Complex;
use serde::Serialize;

/// Relative skew defect below which a pair is decomposed as skew-adjoint (the
/// tolerance of [`crate::stepper::stable_dt`]).
pub const SKEW_TOLERANCE: f64 = 1e-10;

/// Eigenvalues below this relative imaginary part count as real (Schur rounding on a
/// real spectrum stays many orders of magnitude below it).
pub const REAL_TOLERANCE: f64 = 1e-7;

/// The eigenvalues of the leapfrog matrix of a pair, by dense decomposition.
///
/// Leapfrog `E⁺ = E + A H`, `H⁺ = H + B E⁺` (A = C_EH, B = C_HE, dt folded in) has
/// `E^{n+½} − 2E^{n−½} + E^{n−3/2} = −K E^{n−½}` with `K = −A B`, and equally with
/// `−B A` on the H side; their non-zero eigenvalues coincide, so the smaller of the
/// two is decomposed. Each eigenvalue λ gives the two amplification factors z of
/// `z² − (2 − λ) z + 1 = 0`. Both lie on the unit circle iff λ is real and
/// `0 ≤ λ ≤ 4`; a complex λ makes one of them leave it for *every* dt, since λ scales
/// with dt². This is the exact stability criterion that the Lanczos or power estimate
/// of [`crate::stepper::stable_dt`] approximates (the power estimate sees |λ|, not
/// arg λ); it cannot see defective (Jordan) eigenvalues on the unit circle, whose
/// modes grow polynomially.
///
/// A skew-adjoint pair (`B = −M_H⁻¹ Aᵀ M_E` to the tolerance of
/// [`crate::stepper::stable_dt`]) has `K` similar to the Gram matrix of
/// `M_E^{1/2} A M_H^{−1/2}`, which is decomposed by the symmetric eigensolver (real
/// spectrum by construction). Any other pair goes through faer's general dense
/// eigenvalue solver (Hessenberg reduction and real Schur QR; `converged = false` if
/// it reports no convergence). Cost O(n³): for the small patches of the stress matrix
/// only.
#[derive(Debug, Clone)]
pub struct LeapfrogSpectrum {
    /// Eigenvalues of K at the operators' dt.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The dt folded into the operators when the spectrum was taken.
    pub dt: f64,
    /// `symmetric` (self-adjoint solver) or `schur` (general solver).
    pub method: &'static str,
    /// The decomposition finished.
    pub converged: bool,
}

/// Summary numbers of a [`LeapfrogSpectrum`].
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SpectrumSummary {
    /// Largest `|Im λ| / max |λ|`.
    pub max_imag_ratio: f64,
    /// Most negative `Re λ / max |λ|` (0 if none is negative).
    pub min_real_ratio: f64,
    /// `2 dt / √λ_max` when the spectrum is real and non-negative (to
    /// [`REAL_TOLERANCE`]); `None` when no dt is stable or the decomposition did not
    /// converge.
    pub dt_max: Option<f64>,
}

impl LeapfrogSpectrum {
    /// The spectrum of `ops` at their current dt, with the energy weights
    /// `e_weights = ε V_E`, `h_weights = μ V_H`.
    pub fn of(ops: &CurlOperators, e_weights: &[f64], h_weights: &[f64]) -> Self {
        let a = sparse_to_dense(&ops.c_eh);
        if skew_defect(ops, e_weights, h_weights) <= SKEW_TOLERANCE {
            let mut g = a.clone();
            for i in 0..g.nrows() {
                for j in 0..g.ncols() {
                    g[(i, j)] *= (e_weights[i] / h_weights[j]).sqrt();
                }
            }
            let gram = if g.nrows() <= g.ncols() {
                &g * g.transpose()
            } else {
                g.transpose() * &g
            };
            let eig = gram.self_adjoint_eigenvalues(Side::Lower);
            return LeapfrogSpectrum {
                converged: eig.is_ok(),
                // A Gram matrix is positive semi-definite: negative eigenvalues are
                // rounding (|λ| ≲ 1e-16 max λ) and are set to 0.
                eigenvalues: eig.map_or_else(
                    |_| Vec::new(),
                    |e| e.iter().map(|&l| Complex::new(l.max(0.0), 0.0)).collect(),
                ),
                dt: ops.dt,
                method: "symmetric",
            };
        }
        let b = sparse_to_dense(&ops.c_he);
        let k = if ops.e_len() <= ops.h_len() {
            -(&a * &b)
        } else {
            -(&b * &a)
        };
        let eig = k.eigenvalues();
        LeapfrogSpectrum {
            converged: eig.is_ok(),
            eigenvalues: eig.unwrap_or_default(),
            dt: ops.dt,
            method: "schur",
        }
    }

    /// Largest `|λ|`.
    pub fn max_abs(&self) -> f64 {
        self.eigenvalues
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// The summary: realness and the exact dt_max.
    pub fn summary(&self) -> SpectrumSummary {
        if !self.converged {
            return SpectrumSummary {
                max_imag_ratio: f64::NAN,
                min_real_ratio: f64::NAN,
                dt_max: None,
            };
        }
        let scale = self.max_abs();
        if scale == 0.0 {
            return SpectrumSummary {
                max_imag_ratio: 0.0,
                min_real_ratio: 0.0,
                dt_max: Some(f64::INFINITY),
            };
        }
        let imag = self
            .eigenvalues
            .iter()
            .map(|z| z.im.abs() / scale)
            .fold(0.0, f64::max);
        let neg = self
            .eigenvalues
            .iter()
            .map(|z| (z.re / scale).min(0.0))
            .fold(0.0, f64::min);
        let real = imag <= REAL_TOLERANCE && neg >= -REAL_TOLERANCE;
        let lmax = self.eigenvalues.iter().map(|z| z.re).fold(0.0, f64::max);
        SpectrumSummary {
            max_imag_ratio: imag,
            min_real_ratio: neg,
            dt_max: real.then(|| 2.0 * self.dt / lmax.sqrt()),
        }
    }

    /// Largest amplification factor `max |z|` per step when stepping with `dt`
    /// (λ scaled by `(dt/self.dt)²`). Exactly 1 up to rounding below dt_max for a real
    /// spectrum.
    pub fn amplification(&self, dt: f64) -> f64 {
        let s = (dt / self.dt).powi(2);
        self.eigenvalues
            .iter()
            .map(|&l| {
                let l = l * s;
                let p = Complex::new(2.0, 0.0) - l;
                let root = (p * p - Complex::new(4.0, 0.0)).sqrt();
                let z1 = (p + root) * 0.5;
                let z2 = (p - root) * 0.5;
                z1.norm().max(z2.norm())
            })
            .fold(0.0, f64::max)
    }
}
