//! Resonant frequencies of a sampled probe signal by the matrix pencil method.
//!
//! A source-free cavity signal is a sum of damped modes,
//! `y_k = Σ_i c_i z_i^k` with `z_i = exp((−γ_i + i 2π f_i) Δt)` (Δt the sample
//! spacing). The matrix pencil method (Hua & Sarkar, IEEE Trans. Acoust. Speech Signal
//! Process. 38 (1990) 814; Sarkar & Pereira, IEEE Antennas Propag. Mag. 37 (1995) 48)
//! recovers the z_i from the samples without a Fourier transform, so its frequency
//! resolution is not limited to 1/(record length) — the role Harminv plays for MEEP:
//!
//! 1. the Hankel matrix `Y[r, j] = y_{r+j}`, `(N − L) × (L + 1)`, pencil parameter
//!    `L = N/3`;
//! 2. its SVD `Y = U Σ Vᵀ`, truncated to the `M` right singular vectors whose singular
//!    values exceed `rel_tol · σ_max` (the signal subspace; `M ≤ max_order`);
//! 3. with `V₁` (`V₂`) the first (last) `L` rows of the truncated `V`, the z_i are the
//!    eigenvalues of `V₁⁺ V₂` (least-squares pseudo-inverse);
//! 4. the amplitudes `c_i` by linear least squares on the samples.
//!
//! The SVDs, pseudo-inverses and eigenvalues are faer's dense solvers.
//!
//! A real signal gives conjugate pairs; one mode per pair (f > 0) is returned.

use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::traits::ComplexField;
use faer::{Col, Mat, MatRef};
use num_complex::Complex;
use serde::Serialize;

/// Most samples [`resonances`] takes: the Hankel matrix is `(2N/3) × (N/3)` (28 MB
/// at 4000) and its SVD costs O(N³).
pub const MAX_SAMPLES: usize = 4000;

/// Most complex exponentials [`resonances`] fits.
pub const MAX_ORDER: usize = 400;

/// One mode of a sampled signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Resonance {
    /// f_i (Hz), > 0.
    pub frequency: f64,
    /// γ_i (1/s): the mode decays like `exp(−γ t)` (≈ 0 in a lossless cavity).
    pub decay_rate: f64,
    /// |c_i| at the first sample, doubled for the conjugate pair (the peak of the real
    /// oscillation).
    pub amplitude: f64,
}

/// The modes of `y` sampled every `dt` seconds, sorted by frequency (see the module
/// docs). `max_order` caps the number of complex exponentials (twice the number of
/// real modes); `rel_tol` (e.g. 1e-9) sets the signal subspace.
///
/// # Errors
/// Fewer than 12 or more than [`MAX_SAMPLES`] samples, `max_order` above
/// [`MAX_ORDER`], a non-finite sample, a non-positive `dt`, or an SVD that leaves no
/// signal (an all-zero record).
pub fn resonances(y: &[f64], dt: f64, max_order: usize, rel_tol: f64) -> Result<Vec<Resonance>> {
    let n = y.len();
    if !(12..=MAX_SAMPLES).contains(&n) {
        return Err(Error::arg(
            "samples",
            format!("{n} samples: the matrix pencil takes 12 to {MAX_SAMPLES}"),
        ));
    }
    if max_order > MAX_ORDER {
        return Err(Error::arg(
            "max_order",
            format!("{max_order} is above {MAX_ORDER}"),
        ));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::arg("dt", format!("must be positive, got {dt}")));
    }
    if let Some(k) = y.iter().position(|v| !v.is_finite()) {
        return Err(Error::arg("samples", format!("sample {k} is not finite")));
    }
    let l = n / 3;
    let rows = n - l;
    let hankel = Mat::from_fn(rows, l + 1, |r, j| y[r + j]);
    // Singular values (non-increasing) and right singular vectors of the Hankel matrix.
    let (sigma, v_all) = right_svd(hankel.as_ref())
        .map_err(|e| Error::arg("samples", format!("Hankel SVD failed: {e:?}")))?;
    let s_max = sigma[0];
    if s_max <= 0.0 {
        return Err(Error::arg("samples", "the record is identically zero"));
    }
    let m = sigma
        .iter()
        .take_while(|&&s| s > rel_tol * s_max)
        .count()
        .clamp(1, max_order.max(1).min(l));
    // Truncated V, (L + 1) × M; V₁ its first L rows, V₂ its last L rows.
    let v1 = v_all.get(0..l, 0..m);
    let v2 = v_all.get(1..l + 1, 0..m);
    let pencil = pseudo_inverse(v1, PINV_TOLERANCE)
        .map_err(|e| Error::arg("samples", format!("pencil pseudo-inverse failed: {e}")))?
        * v2;
    let z: Vec<Complex<f64>> = pencil
        .eigenvalues()
        .map_err(|e| Error::arg("samples", format!("pencil eigenvalues failed: {e:?}")))?;
    // Amplitudes: least squares of y_k = Σ c_i z_i^k over all samples.
    let vander = Mat::from_fn(n, z.len(), |k, i| z[i].powu(k as u32));
    let rhs = Col::from_fn(n, |k| Complex::new(y[k], 0.0));
    let c = pseudo_inverse(vander.as_ref(), PINV_TOLERANCE)
        .map_err(|e| Error::arg("samples", format!("amplitude fit failed: {e}")))?
        * rhs;
    let two_pi_dt = 2.0 * std::f64::consts::PI * dt;
    let mut out: Vec<Resonance> = z
        .iter()
        .zip(c.iter())
        .filter(|(zi, _)| zi.im > 0.0)
        .map(|(zi, ci)| Resonance {
            frequency: zi.im.atan2(zi.re) / two_pi_dt,
            decay_rate: -zi.norm().ln() / dt,
            amplitude: 2.0 * ci.norm(),
        })
        .collect();
    out.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    Ok(out)
}

/// Singular values below this are treated as zero by the pseudo-inverses of the
/// pencil and of the amplitude fit.
const PINV_TOLERANCE: f64 = 1e-14;

/// The singular values `σ` (non-increasing) and the thin right singular vectors `V`
/// of `a = U Σ Vᴴ` (faer's bidiagonal SVD; U is not formed).
fn right_svd(a: MatRef<'_, f64>) -> std::result::Result<(Vec<f64>, Mat<f64>), svd::SvdError> {
    let k = a.nrows().min(a.ncols());
    let par = faer::get_global_parallelism();
    let mut s = faer::diag::Diag::<f64>::zeros(k);
    let mut v = Mat::<f64>::zeros(a.ncols(), k);
    let mut buf = MemBuffer::new(svd::svd_scratch::<f64>(
        a.nrows(),
        a.ncols(),
        ComputeSvdVectors::No,
        ComputeSvdVectors::Thin,
        par,
        Default::default(),
    ));
    svd::svd(
        a,
        s.as_mut(),
        None,
        Some(v.as_mut()),
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )?;
    Ok((s.column_vector().iter().copied().collect(), v))
}

/// The Moore–Penrose pseudo-inverse `A⁺ = V Σ⁺ Uᴴ` from the thin SVD of `a`, with
/// `Σ⁺_ii = 1/σ_i` for `σ_i > tol` and 0 otherwise (an absolute threshold).
fn pseudo_inverse<T: ComplexField<Real = f64>>(
    a: MatRef<'_, T>,
    tol: f64,
) -> std::result::Result<Mat<T>, String> {
    let svd = a.thin_svd().map_err(|e| format!("{e:?}"))?;
    let par = faer::get_global_parallelism();
    let mut pinv = Mat::<T>::zeros(a.ncols(), a.nrows());
    let mut buf = MemBuffer::new(svd::pseudoinverse_from_svd_scratch::<T>(
        a.nrows(),
        a.ncols(),
        par,
    ));
    svd::pseudoinverse_from_svd_with_tolerance(
        pinv.as_mut(),
        svd.S(),
        svd.U(),
        svd.V(),
        tol,
        0.0,
        par,
        MemStack::new(&mut buf),
    );
    Ok(pinv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn recovers_close_modes_from_a_short_record() {
        let dt = 1e-10;
        let modes = [(2.40e8, 1.0, 0.3), (2.43e8, 0.5, 1.1), (3.1e8, 0.2, 2.0)];
        // 400 samples = 40 ns: 1/T = 2.5e7 Hz, coarser than the 3e6 Hz spacing.
        let y: Vec<f64> = (0..400)
            .map(|k| {
                let t = k as f64 * dt;
                modes
                    .iter()
                    .map(|(f, a, p)| a * (2.0 * PI * f * t + p).cos())
                    .sum()
            })
            .collect();
        let r = resonances(&y, dt, 12, 1e-10).expect("modes");
        assert_eq!(r.len(), 3, "{r:?}");
        for (got, (f, a, _)) in r.iter().zip(&modes) {
            assert!((got.frequency - f).abs() / f < 1e-9, "{got:?} vs {f}");
            assert!((got.amplitude - a).abs() < 1e-6, "{got:?} vs {a}");
            assert!(got.decay_rate.abs() < 1e-3 * f);
        }
    }

    #[test]
    fn refuses_short_or_bad_records() {
        assert!(resonances(&[1.0; 5], 1.0, 4, 1e-9).is_err());
        assert!(resonances(&[0.0; 30], 1.0, 4, 1e-9).is_err());
        let mut y = vec![1.0; 30];
        y[3] = f64::NAN;
        assert!(resonances(&y, 1.0, 4, 1e-9).is_err());
        assert!(resonances(&[1.0; 30], 0.0, 4, 1e-9).is_err());
        assert!(resonances(&vec![1.0; MAX_SAMPLES + 1], 1.0, 4, 1e-9).is_err());
        assert!(resonances(&[1.0; 30], 1.0, MAX_ORDER + 1, 1e-9).is_err());
    }
}
