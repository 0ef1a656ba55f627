//! TMz (Ez, Hx, Hy) field of an infinite electric line current in vacuum.

use super::retarded::{retarded_integral, Weight};
use crate::error::{Error, Result};
use crate::source::Signal;
use crate::units::{C0, MU0};
use std::f64::consts::PI;

/// Default relative tolerance of the quadratures (relative to ∫|integrand|).
pub const DEFAULT_REL_TOL: f64 = 1e-10;

/// An infinite line current I(t) (A, flowing along +z) through (x0, y0) in vacuum,
/// switched on at t = 0 (I = 0 before), with no other sources or boundaries.
///
/// # Formulas
/// With J = I(t) δ(x − x0) δ(y − y0) ẑ, Maxwell's equations give the inhomogeneous
/// wave equation `(1/c0²) ∂²Ez/∂t² − ∇²Ez = −μ0 ∂Jz/∂t`. Its 2-D retarded Green's
/// function `g(r, τ) = c0 H(c0τ − r) / (2π √(c0²τ² − r²))` gives, with τ = (r/c0) cosh u,
/// ```text
/// Ez(r, t) = −(μ0/2π) ∫_{r/c0}^∞ I'(t − τ) / √(τ² − r²/c0²) dτ
///          = −(μ0/2π) ∫_0^{acosh(c0 t/r)} I'(t − (r/c0) cosh u) du
/// ```
/// (the upper limit because I'(τ) = 0 for τ < 0). Faraday's law
/// `∂H/∂t = −(1/μ0) ∇×E` for E = Ez(r) ẑ reads `∂Hφ/∂t = (1/μ0) ∂Ez/∂r`;
/// differentiating under the integral, `∂Ez/∂r = (μ0/(2π c0)) ∫ I''(…) cosh u du`, and
/// integrating in time from the quiet state,
/// ```text
/// Hφ(r, t) = (1/(2π c0)) ∫_0^{acosh(c0 t/r)} I'(t − (r/c0) cosh u) cosh u du
///          = (1/(2π r)) ∫_{r/c0}^∞ I'(t − τ) τ / √(τ² − r²/c0²) dτ,
/// Hx = −Hφ (y − y0)/r,   Hy = Hφ (x − x0)/r.
/// ```
/// Check: for a step I = I0 H(t), Hφ = (I0/(2π r)) · c0t/√(c0²t² − r²) → I0/(2π r)
/// (Ampère) as t → ∞. Both fields vanish for t ≤ r/c0 (causality).
///
/// # Evaluation
/// The u-integrals are evaluated in v = acosh(c0 t/r) − u, in which the retarded time
/// σ = t − (r/c0) cosh u = √(t² − r²/c0²) sinh v − 2t sinh²(v/2) keeps full relative
/// precision even when c0 t ≫ r (no cancellation), by adaptive Gauss–Kronrod (7, 15) to
/// `rel_tol` relative to the integral of the absolute integrand, split at the
/// retarded images of the signal's [`breakpoints`](Signal::breakpoints) and stopped
/// where the signal has become negligible ([`active_until`](Signal::active_until)).
/// A signal whose derivative is confined to a short span inside a long quiet one must
/// name that span in its breakpoints, or the first quadrature nodes may miss it
/// ([`TimeProfile`](crate::source::TimeProfile) does this for its pulses).
///
/// # Singularity
/// On the line itself (r = 0) Ez diverges like ln r and Hφ like 1/r; all field
/// functions return NaN there.
#[derive(Debug, Clone)]
pub struct LineCurrent2d<S> {
    /// x0 (m).
    pub x0: f64,
    /// y0 (m).
    pub y0: f64,
    /// I(t) (A) with its derivative.
    pub current: S,
    rel_tol: f64,
}

impl<S: Signal> LineCurrent2d<S> {
    /// A line current at (x0, y0) with the default tolerance 1e-10.
    pub fn new(x0: f64, y0: f64, current: S) -> Self {
        LineCurrent2d {
            x0,
            y0,
            current,
            rel_tol: DEFAULT_REL_TOL,
        }
    }

    /// Sets the relative quadrature tolerance; it must lie in [1e-15, 1e-2].
    pub fn with_tolerance(mut self, rel_tol: f64) -> Result<Self> {
        if !(1e-15..=1e-2).contains(&rel_tol) {
            return Err(Error::arg(
                "rel_tol",
                format!("must lie in [1e-15, 1e-2], got {rel_tol}"),
            ));
        }
        self.rel_tol = rel_tol;
        Ok(self)
    }

    /// The relative quadrature tolerance.
    pub fn tolerance(&self) -> f64 {
        self.rel_tol
    }

    /// Ez (V/m) at distance r (m) from the line and time t (s); NaN at r = 0.
    pub fn ez_radial(&self, r: f64, t: f64) -> f64 {
        if r == 0.0 {
            return f64::NAN;
        }
        -MU0 / (2.0 * PI) * retarded_integral(&self.current, r, t, Weight::One, self.rel_tol)
    }

    /// Hφ (A/m) at distance r (m) and time t (s), positive counter-clockwise seen from
    /// +z; NaN at r = 0.
    pub fn h_phi(&self, r: f64, t: f64) -> f64 {
        if r == 0.0 {
            return f64::NAN;
        }
        retarded_integral(&self.current, r, t, Weight::Cosh, self.rel_tol) / (2.0 * PI * C0)
    }

    /// Ez (V/m) at (x, y) and time t.
    pub fn ez(&self, x: f64, y: f64, t: f64) -> f64 {
        self.ez_radial((x - self.x0).hypot(y - self.y0), t)
    }

    /// (Hx, Hy) (A/m) at (x, y) and time t.
    pub fn h(&self, x: f64, y: f64, t: f64) -> [f64; 2] {
        let (dx, dy) = (x - self.x0, y - self.y0);
        let r = dx.hypot(dy);
        let h_phi = self.h_phi(r, t);
        [-h_phi * dy / r, h_phi * dx / r]
    }

    /// Hx (A/m) at (x, y) and time t.
    pub fn hx(&self, x: f64, y: f64, t: f64) -> f64 {
        self.h(x, y, t)[0]
    }

    /// Hy (A/m) at (x, y) and time t.
    pub fn hy(&self, x: f64, y: f64, t: f64) -> f64 {
        self.h(x, y, t)[1]
    }

    /// Time (s) at which the front reaches (x, y): r/c0. Every field is 0 before.
    pub fn arrival_time(&self, x: f64, y: f64) -> f64 {
        (x - self.x0).hypot(y - self.y0) / C0
    }
}
