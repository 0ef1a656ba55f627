//! The retarded integrals of a line source in 2-D, shared by the TMz and TEz
//! references.

use super::quadrature::integrate;
use crate::source::Signal;
use crate::units::C0;

/// Weight of the retarded integral.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Weight {
    /// ∫ s'(t − (r/c) cosh u) du (the scalar potential-like field, Ez or Hz).
    One,
    /// ∫ s'(t − (r/c) cosh u) cosh u du (the azimuthal field, Hφ or Eφ).
    Cosh,
}

/// `∫_0^∞ s'(t − (r/c0) cosh u) w(u) du` for a causal signal s (s = 0 before 0).
///
/// The retarded time τ = t − (r/c0) cosh u is negative for cosh u > c0 t/r, so the
/// integral runs over u ≤ U = acosh(c0 t/r) (zero for c0 t ≤ r: causality). It starts
/// at acosh(c0 (t − t_a)/r) when that exceeds 0, t_a = `active_until()` (the signal is
/// negligible before). Signal breakpoints s_k map to u_k = acosh(c0 (t − s_k)/r), where
/// the interval is split. Adaptive Gauss–Kronrod to `rel_tol` relative to ∫|integrand|.
pub(crate) fn retarded_integral(
    signal: &(impl Signal + ?Sized),
    r: f64,
    t: f64,
    weight: Weight,
    rel_tol: f64,
) -> f64 {
    let ratio = C0 * t / r;
    if !(ratio > 1.0) {
        return 0.0;
    }
    let upper = ratio.acosh();
    let start = C0 * (t - signal.active_until()) / r;
    let lower = if start > 1.0 { start.acosh() } else { 0.0 };
    if !(upper > lower) {
        return 0.0;
    }
    let cuts: Vec<f64> = signal
        .breakpoints()
        .into_iter()
        .map(|s| C0 * (t - s) / r)
        .filter(|&q| q > 1.0)
        .map(f64::acosh)
        .collect();
    let delay = r / C0;
    match weight {
        Weight::One => integrate(
            |u: f64| signal.derivative(t - delay * u.cosh()),
            lower,
            upper,
            &cuts,
            rel_tol,
        ),
        Weight::Cosh => integrate(
            |u: f64| {
                let c = u.cosh();
                signal.derivative(t - delay * c) * c
            },
            lower,
            upper,
            &cuts,
            rel_tol,
        ),
    }
}
