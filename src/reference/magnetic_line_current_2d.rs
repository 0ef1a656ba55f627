//! TEz (Hz, Ex, Ey) field of an infinite magnetic line current in vacuum, by duality
//! from [`LineCurrent2d`](super::LineCurrent2d).

use super::line_current_2d::DEFAULT_REL_TOL;
use super::retarded::{retarded_integral, Weight};
use crate::error::{Error, Result};
use crate::source::Signal;
use crate::units::{C0, EPS0};
use std::f64::consts::PI;

/// An infinite magnetic line current M(t) (V, along +z) through (x0, y0) in vacuum,
/// switched on at t = 0, with no other sources or boundaries.
///
/// # Duality
/// With a magnetic current density M the curl equations are
/// `∇×E = −μ0 ∂H/∂t − M`, `∇×H = ε0 ∂E/∂t + J`. The map
/// ```text
/// E → H,   H → −E,   J → M,   M → −J,   ε0 ↔ μ0   (c0 unchanged)
/// ```
/// takes one equation into the other, so the TMz field of an electric line current
/// I(t) gives the TEz field of a magnetic line current M(t):
/// ```text
/// Hz(r, t) = −(ε0/2π) ∫_0^{acosh(c0 t/r)} M'(t − (r/c0) cosh u) du
/// Eφ(r, t) = −(1/(2π c0)) ∫_0^{acosh(c0 t/r)} M'(t − (r/c0) cosh u) cosh u du
/// Ex = −Eφ (y − y0)/r,   Ey = Eφ (x − x0)/r
/// ```
/// (Hz is Ez with μ0 → ε0; Eφ is −Hφ, whose formula has no ε0 or μ0). Away from the
/// line these satisfy `∂Hz/∂t = −(1/μ0)(∂Ey/∂x − ∂Ex/∂y)`, `∂Ex/∂t = (1/ε0) ∂Hz/∂y`,
/// `∂Ey/∂t = −(1/ε0) ∂Hz/∂x`. Quadrature and the r = 0 convention (NaN) as for
/// [`LineCurrent2d`](super::LineCurrent2d).
#[derive(Debug, Clone)]
pub struct MagneticLineCurrent2d<S> {
    /// x0 (m).
    pub x0: f64,
    /// y0 (m).
    pub y0: f64,
    /// M(t) (V) with its derivative.
    pub current: S,
    rel_tol: f64,
}

impl<S: Signal> MagneticLineCurrent2d<S> {
    /// A magnetic line current at (x0, y0) with the default tolerance 1e-10.
    pub fn new(x0: f64, y0: f64, current: S) -> Self {
        MagneticLineCurrent2d {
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

    /// Hz (A/m) at distance r (m) and time t (s); NaN at r = 0.
    pub fn hz_radial(&self, r: f64, t: f64) -> f64 {
        if r == 0.0 {
            return f64::NAN;
        }
        -EPS0 / (2.0 * PI) * retarded_integral(&self.current, r, t, Weight::One, self.rel_tol)
    }

    /// Eφ (V/m) at distance r (m) and time t (s); NaN at r = 0.
    pub fn e_phi(&self, r: f64, t: f64) -> f64 {
        if r == 0.0 {
            return f64::NAN;
        }
        -retarded_integral(&self.current, r, t, Weight::Cosh, self.rel_tol) / (2.0 * PI * C0)
    }

    /// Hz (A/m) at (x, y) and time t.
    pub fn hz(&self, x: f64, y: f64, t: f64) -> f64 {
        self.hz_radial((x - self.x0).hypot(y - self.y0), t)
    }

    /// (Ex, Ey) (V/m) at (x, y) and time t.
    pub fn e(&self, x: f64, y: f64, t: f64) -> [f64; 2] {
        let (dx, dy) = (x - self.x0, y - self.y0);
        let r = dx.hypot(dy);
        let e_phi = self.e_phi(r, t);
        [-e_phi * dy / r, e_phi * dx / r]
    }

    /// Ex (V/m) at (x, y) and time t.
    pub fn ex(&self, x: f64, y: f64, t: f64) -> f64 {
        self.e(x, y, t)[0]
    }

    /// Ey (V/m) at (x, y) and time t.
    pub fn ey(&self, x: f64, y: f64, t: f64) -> f64 {
        self.e(x, y, t)[1]
    }
}
