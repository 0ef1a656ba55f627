//! 1-D field (Ex, Hy along z) radiated by a hard (imposed) E source in vacuum.

use crate::source::Signal;
use crate::units::{C0, ETA0};

/// A hard source at z0 imposing Ex(z0, t) = s(t) in an unbounded vacuum line, quiet
/// before t = 0 (the paper's 1-D test, eq. 15, with s = the half-sine).
///
/// # Formulas
/// With no incoming waves the solution of `∂Ex/∂t = −(1/ε0) ∂Hy/∂z`,
/// `∂Hy/∂t = −(1/μ0) ∂Ex/∂z` is two waves leaving z0:
/// ```text
/// Ex(z, t) = s(t − |z − z0|/c0)
/// Hy(z, t) = sign(z − z0) · Ex(z, t)/η0,   η0 = μ0 c0
/// ```
/// Derivation of the sign: for z > z0, Ex = s(t − (z − z0)/c0) so
/// ∂Ex/∂z = −s'/c0 and ∂Hy/∂t = −(1/μ0) ∂Ex/∂z = s'/(μ0 c0), Hy = +Ex/η0; for z < z0,
/// ∂Ex/∂z = +s'/c0 and Hy = −Ex/η0. Hy jumps at z0 (the source acts as a current
/// sheet); [`hy`](Self::hy) returns 0 there, the mean of the two sides.
///
/// # Validity
/// The formulas describe a line without ends. On a finite domain [z_left, z_right]
/// they are exact everywhere until [`reach_time`](Self::reach_time), when the front
/// reaches the nearer end; afterwards reflections or boundary treatment intervene.
#[derive(Debug, Clone)]
pub struct HardSource1d<S> {
    /// Source position z0 (m).
    pub z0: f64,
    /// Imposed Ex(z0, t) = s(t) (V/m).
    pub source: S,
}

impl<S: Signal> HardSource1d<S> {
    /// A hard source at z0.
    pub fn new(z0: f64, source: S) -> Self {
        HardSource1d { z0, source }
    }

    /// Ex(z, t) = s(t − |z − z0|/c0) (V/m).
    pub fn ex(&self, z: f64, t: f64) -> f64 {
        self.source.value(t - (z - self.z0).abs() / C0)
    }

    /// Hy(z, t) = sign(z − z0) Ex(z, t)/η0 (A/m); 0 at z = z0.
    pub fn hy(&self, z: f64, t: f64) -> f64 {
        let side = z - self.z0;
        if side == 0.0 {
            0.0
        } else {
            side.signum() * self.ex(z, t) / ETA0
        }
    }

    /// min(z0 − z_left, z_right − z0)/c0: the time (s) at which the front first
    /// touches an end of [z_left, z_right].
    pub fn reach_time(&self, z_left: f64, z_right: f64) -> f64 {
        (self.z0 - z_left).min(z_right - self.z0) / C0
    }
}
