//! The retarded integrals of a line source in 2-D, shared by the TMz and TEz
//! references.

use super::quadrature::integrate;
use crate::source::Signal;
use crate::units::C0;

/// Weight of the retarded integral.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Weight {
    /// ∫ s'(t − (r/c) cosh u) du (the field along z, Ez or Hz).
    One,
    /// ∫ s'(t − (r/c) cosh u) cosh u du (the azimuthal field, Hφ or Eφ).
    Cosh,
}

/// `∫_0^∞ s'(t − (r/c0) cosh u) w(u) du` for a causal signal s (s = 0 before 0).
///
/// The retarded time σ = t − (r/c0) cosh u is negative for cosh u > c0 t/r, so the
/// integral runs over u ≤ U = acosh(c0 t/r) (zero for c0 t ≤ r: causality).
///
/// # Variable
/// It is evaluated in v = U − u, which is 0 where the signal starts (σ = 0). With
/// a = r/c0, cosh U = t/a and sinh U = √(t² − a²)/a, so
/// ```text
/// σ(v) = √((t − a)(t + a)) sinh v − 2t sinh²(v/2),   cosh u = (t − σ)/a,
/// ```
/// which keeps σ to full relative precision at late times (c0 t ≫ r), where
/// t − (r/c0) cosh u would cancel catastrophically. The inverse used for the window
/// and the breakpoints, v(σ) = ln[(t + A)/((t − σ) + B)] with A = √(t² − a²),
/// B = √((t − σ)² − a²), is evaluated as
/// `ln_1p(σ (1 + (2t − σ)/(A + B)) / ((t − σ) + B))`.
///
/// # Quadrature
/// The integral stops at v(t_a), t_a = `active_until()` (the signal is negligible
/// after it), and is split at v(σ_k) for the signal's breakpoints σ_k; adaptive
/// Gauss–Kronrod to `rel_tol` relative to ∫|integrand|.
pub(crate) fn retarded_integral(
    signal: &(impl Signal + ?Sized),
    r: f64,
    t: f64,
    weight: Weight,
    rel_tol: f64,
) -> f64 {
    let a = r / C0;
    if t <= a || t.is_nan() {
        return 0.0;
    }
    let big_a = ((t - a) * (t + a)).sqrt();
    let upper = (t / a).acosh();
    // v(σ) for 0 ≤ σ ≤ t − a.
    let v_of = |sigma: f64| -> f64 {
        let rest = t - sigma;
        let big_b = ((rest - a) * (rest + a)).max(0.0).sqrt();
        (sigma * (1.0 + (2.0 * t - sigma) / (big_a + big_b)) / (rest + big_b)).ln_1p()
    };
    let active = signal.active_until();
    let end = if active < t - a { v_of(active) } else { upper };
    if end <= 0.0 || end.is_nan() {
        return 0.0;
    }
    let cuts: Vec<f64> = signal
        .breakpoints()
        .into_iter()
        .filter(|&sigma| sigma > 0.0 && sigma < t - a)
        .map(v_of)
        .collect();
    let sigma_of = |v: f64| {
        let half = (0.5 * v).sinh();
        big_a * v.sinh() - 2.0 * t * half * half
    };
    match weight {
        Weight::One => integrate(
            |v: f64| signal.derivative(sigma_of(v)),
            0.0,
            end,
            &cuts,
            rel_tol,
        ),
        Weight::Cosh => integrate(
            |v: f64| {
                let sigma = sigma_of(v);
                signal.derivative(sigma) * (t - sigma) / a
            },
            0.0,
            end,
            &cuts,
            rel_tol,
        ),
    }
}
