//! Time-harmonic plane wave at normal incidence on a homogeneous slab between two
//! vacuum half-spaces (Fresnel coefficients with all multiple reflections).

use crate::error::{Error, Result};
use num_complex::Complex64;

/// A slab front ≤ z ≤ front + d of real ε_r, μ_r > 0 in vacuum, lit at normal
/// incidence from z < front.
///
/// # Set-up
/// Time factor e^{−iωt}; E = x̂ E(z), H = ŷ H(z). The incident wave
/// `E_inc = e^{i k0 (z − front)}` has amplitude 1 and phase 0 at the front face. With
/// k1 = k0 √(ε_r μ_r) and z_b = front + d,
/// ```text
/// z < front:          E = e^{i k0 (z − front)} + r e^{−i k0 (z − front)}
/// front ≤ z ≤ z_b:    E = A e^{i k1 (z − front)} + B e^{−i k1 (z − front)}
/// z > z_b:            E = t e^{i k0 (z − z_b)}
/// ```
/// so r is referenced to the front face and t to the back face (a vanishing slab has
/// r = 0, t = 1). The tangential E and H = (1/(iωμ)) dE/dz are continuous at both
/// faces, i.e. E and (1/μ_r) dE/dz.
///
/// # Formulas
/// With the slab's relative impedance Z = √(μ_r/ε_r), the single-face coefficient
/// r12 = (Z − 1)/(Z + 1) and δ = k1 d, the Airy sum of the multiple reflections is
/// (M. Born & E. Wolf, *Principles of Optics*, 7th ed., §1.6.4, a homogeneous film,
/// r = (r12 + r23 e^{2iδ})/(1 + r12 r23 e^{2iδ}) with r23 = −r12, also with e^{−iωt}):
/// ```text
/// r = r12 (1 − e^{2iδ}) / (1 − r12² e^{2iδ})
/// t = (1 − r12²) e^{iδ} / (1 − r12² e^{2iδ})
/// A = (1 + r + Z (1 − r))/2,   B = (1 + r − Z (1 − r))/2
/// ```
/// For the lossless slab |r|² + |t|² = 1. A quarter-wave slab (δ = π/2) of μ_r = 1,
/// n = √ε_r has r = (1 − n²)/(1 + n²); a half-wave slab (δ = π) has r = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FresnelSlab {
    eps_r: f64,
    mu_r: f64,
    thickness: f64,
    front: f64,
}

impl FresnelSlab {
    /// A slab of `eps_r`, `mu_r` (real, > 0) and `thickness` d ≥ 0 (m) whose front face
    /// is at z = `front` (m).
    pub fn new(eps_r: f64, mu_r: f64, thickness: f64, front: f64) -> Result<Self> {
        for (name, v) in [("eps_r", eps_r), ("mu_r", mu_r)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::arg(name, format!("must be finite and > 0, got {v}")));
            }
        }
        if !(thickness.is_finite() && thickness >= 0.0) {
            return Err(Error::arg(
                "thickness",
                format!("must be finite and ≥ 0, got {thickness}"),
            ));
        }
        if !front.is_finite() {
            return Err(Error::arg("front", format!("must be finite, got {front}")));
        }
        Ok(FresnelSlab {
            eps_r,
            mu_r,
            thickness,
            front,
        })
    }

    /// Relative permittivity ε_r.
    pub fn eps_r(&self) -> f64 {
        self.eps_r
    }

    /// Relative permeability μ_r.
    pub fn mu_r(&self) -> f64 {
        self.mu_r
    }

    /// Thickness d (m).
    pub fn thickness(&self) -> f64 {
        self.thickness
    }

    /// z of the front face (m).
    pub fn front(&self) -> f64 {
        self.front
    }

    /// z of the back face, front + d (m).
    pub fn back(&self) -> f64 {
        self.front + self.thickness
    }

    /// Relative impedance Z = √(μ_r/ε_r).
    fn impedance(&self) -> f64 {
        (self.mu_r / self.eps_r).sqrt()
    }

    /// Interior wavenumber k1 = k0 √(ε_r μ_r) (1/m).
    pub fn k1(&self, k0: f64) -> f64 {
        k0 * (self.eps_r * self.mu_r).sqrt()
    }

    /// Reflection coefficient r of the single vacuum → slab face.
    pub fn face_reflection(&self) -> f64 {
        let z = self.impedance();
        (z - 1.0) / (z + 1.0)
    }

    /// Reflection coefficient r (referenced to the front face) at vacuum wavenumber k0.
    pub fn reflection(&self, k0: f64) -> Complex64 {
        let r12 = self.face_reflection();
        let e2 = Complex64::from_polar(1.0, 2.0 * self.k1(k0) * self.thickness);
        r12 * (1.0 - e2) / (1.0 - r12 * r12 * e2)
    }

    /// Transmission coefficient t (referenced to the back face) at vacuum wavenumber k0.
    pub fn transmission(&self, k0: f64) -> Complex64 {
        let r12 = self.face_reflection();
        let delta = self.k1(k0) * self.thickness;
        let e1 = Complex64::from_polar(1.0, delta);
        (1.0 - r12 * r12) * e1 / (1.0 - r12 * r12 * e1 * e1)
    }

    /// Amplitudes (A, B) of the forward and backward waves inside, referenced to the
    /// front face.
    pub fn interior_amplitudes(&self, k0: f64) -> (Complex64, Complex64) {
        let r = self.reflection(k0);
        let z = self.impedance();
        (
            (1.0 + r + z * (1.0 - r)) / 2.0,
            (1.0 + r - z * (1.0 - r)) / 2.0,
        )
    }

    /// Total E(z) and dE/dz at z for vacuum wavenumber k0 (faces belong to the slab).
    fn field_and_slope(&self, z: f64, k0: f64) -> (Complex64, Complex64) {
        let i = Complex64::new(0.0, 1.0);
        if z < self.front {
            let s = z - self.front;
            let fwd = Complex64::from_polar(1.0, k0 * s);
            let bwd = self.reflection(k0) * Complex64::from_polar(1.0, -k0 * s);
            (fwd + bwd, i * k0 * (fwd - bwd))
        } else if z <= self.back() {
            let s = z - self.front;
            let k1 = self.k1(k0);
            let (a, b) = self.interior_amplitudes(k0);
            let fwd = a * Complex64::from_polar(1.0, k1 * s);
            let bwd = b * Complex64::from_polar(1.0, -k1 * s);
            (fwd + bwd, i * k1 * (fwd - bwd))
        } else {
            let fwd = self.transmission(k0) * Complex64::from_polar(1.0, k0 * (z - self.back()));
            (fwd, i * k0 * fwd)
        }
    }

    /// Total field E(z) (incident + reflected before the slab, two waves inside, the
    /// transmitted wave after it) at vacuum wavenumber k0.
    pub fn field(&self, z: f64, k0: f64) -> Complex64 {
        self.field_and_slope(z, k0).0
    }

    /// dE/dz at z (the one-sided derivative of the slab's series on its faces).
    pub fn field_dz(&self, z: f64, k0: f64) -> Complex64 {
        self.field_and_slope(z, k0).1
    }

    /// η0 H(z) = (1/(i k0 μ)) dE/dz with μ = μ_r inside the slab and 1 outside: the
    /// magnetic field H = ŷ H scaled by the vacuum impedance (continuous across the
    /// faces).
    pub fn eta0_h(&self, z: f64, k0: f64) -> Complex64 {
        let mu = if z >= self.front && z <= self.back() {
            self.mu_r
        } else {
            1.0
        };
        self.field_dz(z, k0) / Complex64::new(0.0, k0 * mu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vacuum_slab_is_transparent() {
        let s = FresnelSlab::new(1.0, 1.0, 0.37, 0.1).unwrap();
        let k0 = 7.3;
        assert!(s.reflection(k0).norm() < 1e-16);
        let t = s.transmission(k0);
        let expect = Complex64::from_polar(1.0, k0 * 0.37);
        assert!((t - expect).norm() < 1e-15);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(FresnelSlab::new(0.0, 1.0, 1.0, 0.0).is_err());
        assert!(FresnelSlab::new(2.0, 1.0, -1.0, 0.0).is_err());
        assert!(FresnelSlab::new(2.0, 1.0, 1.0, f64::INFINITY).is_err());
    }
}
