//! Time-harmonic scattering of a plane wave by an infinite circular cylinder (the 2-D
//! Mie series), for TMz (Ez) and TEz (Hz), dielectric or perfectly conducting.

use super::bessel::{j_upto, jy_upto};
use crate::error::{Error, Result};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Which field component the series describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MiePolarization {
    /// E = ẑ Ez (H in the xy plane); the series gives Ez.
    TMz,
    /// H = ẑ Hz (E in the xy plane); the series gives Hz.
    TEz,
}

/// Which of the two series [`MieCylinder::series_polar`] evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MieRegion {
    /// The interior series Σ i^n c_n J_n(k1 r) e^{in(θ−φ)} (0 for a PEC).
    Inside,
    /// The exterior field: incident plane wave plus Σ i^n a_n H_n(k0 r) e^{in(θ−φ)}.
    Outside,
}

/// Largest number of series terms accepted (guards against absurd electrical sizes).
const MAX_TERMS: u32 = 20_000;

/// A plane wave scattered by an infinite circular cylinder along z.
///
/// # Set-up
/// Time factor e^{−iωt} (suppressed). The cylinder of radius a is centred at
/// (xc, yc) and is either a homogeneous dielectric of real ε_r, μ_r > 0 (wavenumber
/// k1 = k0 √(ε_r μ_r) inside) or a perfect electric conductor (PEC). The incident
/// wave travels in the direction (cos φ, sin φ) of the xy plane and has amplitude 1 at
/// the centre: with (r, θ) polar coordinates about the centre,
/// ```text
/// u_inc = e^{i k0 r cos(θ − φ)} = Σ_{n=−∞}^{∞} i^n J_n(k0 r) e^{in(θ−φ)}   (Jacobi–Anger)
/// ```
/// where u = Ez for [`TMz`](MiePolarization::TMz) and u = Hz for
/// [`TEz`](MiePolarization::TEz).
///
/// # Series
/// ```text
/// r ≥ a:  u = u_inc + Σ_n i^n a_n H_n^(1)(k0 r) e^{in(θ−φ)}
/// r < a:  u = Σ_n i^n c_n J_n(k1 r) e^{in(θ−φ)}            (u = 0 in a PEC)
/// ```
/// Since J_{−n} = (−1)^n J_n and H_{−n} = (−1)^n H_n, a_{−n} = a_n and c_{−n} = c_n,
/// and the terms ±n combine to `2 i^n a_n H_n(k0 r) cos(n(θ − φ))` (n ≥ 1).
///
/// # Coefficients
/// The tangential fields Ez and Hθ = (1/(iωμ)) ∂Ez/∂r (TMz), or Hz and
/// Eθ = −(1/(iωε)) ∂Hz/∂r (TEz), are continuous at r = a, i.e. u and (1/μ_r) ∂u/∂r
/// (TMz) or u and (1/ε_r) ∂u/∂r (TEz). With x0 = k0 a, x1 = k1 a, m = √(ε_r μ_r) and
/// q = m/μ_r = √(ε_r/μ_r) (TMz) or q = m/ε_r = √(μ_r/ε_r) (TEz), this is
/// ```text
/// J_n(x0) + a_n H_n(x0)   = c_n J_n(x1)
/// J_n'(x0) + a_n H_n'(x0) = q c_n J_n'(x1)
/// ```
/// whence, with D_n = J_n(x1) H_n'(x0) − q J_n'(x1) H_n(x0) and the Wronskian
/// J_n H_n' − J_n' H_n = 2i/(π x0),
/// ```text
/// a_n = (q J_n'(x1) J_n(x0) − J_n(x1) J_n'(x0)) / D_n,    c_n = (2i/(π x0)) / D_n.
/// ```
/// PEC: Ez = 0 at r = a gives a_n = −J_n(x0)/H_n(x0) (TMz); Eθ = 0, i.e.
/// ∂Hz/∂r = 0, gives a_n = −J_n'(x0)/H_n'(x0) (TEz). For any lossless cylinder
/// the scattered and interior powers balance the incident one term by term:
/// Re a_n = −|a_n|² (|1 + 2a_n| = 1).
///
/// Sources: C. F. Bohren & D. R. Huffman, *Absorption and Scattering of Light by Small
/// Particles* (Wiley, 1983), §8.4 (normally incident cylinder, there with e^{−iωt} and
/// a_n, b_n for the two polarisations); C. A. Balanis, *Advanced Engineering
/// Electromagnetics* (2nd ed., Wiley, 2012), ch. 11 (scattering by a circular
/// cylinder, PEC, there with e^{+jωt},
/// i.e. H^(2) and j^{−n} instead of H^(1) and i^n).
///
/// # Truncation
/// The series are summed for |n| ≤ N with N = ⌈x + 4.05 x^{1/3} + 2⌉ + 10,
/// x = max(k0, k1) a (Wiscombe's criterion plus a margin), raised in steps of 5 until
/// the last term bound |a_N H_N(x0)| + |c_N J_N(x1)| is below 1e-15. Because
/// |H_n(k0 r)| decreases with r (Nicholson's formula) and J_n(k1 r) increases with r
/// on 0 ≤ r ≤ a for n > x1, the same N serves every r ≥ a outside and every r ≤ a
/// inside; the terms beyond N decay faster than geometrically, so the truncation error
/// is below 1e-14 of the incident amplitude. The incident wave itself is evaluated in
/// closed form, not as a series.
#[derive(Debug, Clone)]
pub struct MieCylinder {
    radius: f64,
    eps_r: f64,
    mu_r: f64,
    pec: bool,
    polarization: MiePolarization,
    k0: f64,
    center: [f64; 2],
    incidence_angle: f64,
    /// a_n for n = 0..=N.
    a: Vec<Complex64>,
    /// c_n for n = 0..=N (empty for a PEC).
    c: Vec<Complex64>,
}

fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::arg(name, format!("must be finite and > 0, got {v}")))
    }
}

/// i^n.
fn i_pow(n: usize) -> Complex64 {
    match n % 4 {
        0 => Complex64::new(1.0, 0.0),
        1 => Complex64::new(0.0, 1.0),
        2 => Complex64::new(-1.0, 0.0),
        _ => Complex64::new(0.0, -1.0),
    }
}

impl MieCylinder {
    /// A dielectric cylinder of radius `radius` (m), relative permittivity `eps_r` and
    /// permeability `mu_r` (real, > 0), lit by a plane wave of vacuum wavelength
    /// `wavelength` (m, k0 = 2π/λ0) travelling along +x, centred at the origin.
    pub fn dielectric(
        polarization: MiePolarization,
        radius: f64,
        eps_r: f64,
        mu_r: f64,
        wavelength: f64,
    ) -> Result<Self> {
        positive("eps_r", eps_r)?;
        positive("mu_r", mu_r)?;
        Self::build(polarization, radius, eps_r, mu_r, false, wavelength)
    }

    /// A perfectly conducting cylinder of radius `radius` (m) lit by a plane wave of
    /// vacuum wavelength `wavelength` (m) travelling along +x, centred at the origin.
    pub fn pec(polarization: MiePolarization, radius: f64, wavelength: f64) -> Result<Self> {
        Self::build(polarization, radius, 1.0, 1.0, true, wavelength)
    }

    /// Moves the cylinder's axis (and the incident wave's phase reference) to `center`.
    pub fn with_center(mut self, center: [f64; 2]) -> Self {
        self.center = center;
        self
    }

    /// Sets the incidence direction angle φ (rad, from +x towards +y): the incident
    /// wave travels along (cos φ, sin φ).
    pub fn with_incidence_angle(mut self, angle: f64) -> Self {
        self.incidence_angle = angle;
        self
    }

    fn build(
        polarization: MiePolarization,
        radius: f64,
        eps_r: f64,
        mu_r: f64,
        pec: bool,
        wavelength: f64,
    ) -> Result<Self> {
        positive("radius", radius)?;
        positive("wavelength", wavelength)?;
        let k0 = 2.0 * PI / wavelength;
        let mut cyl = MieCylinder {
            radius,
            eps_r,
            mu_r,
            pec,
            polarization,
            k0,
            center: [0.0, 0.0],
            incidence_angle: 0.0,
            a: Vec::new(),
            c: Vec::new(),
        };
        let x = cyl.k0.max(cyl.k1()) * radius;
        let mut n_max = (x + 4.05 * x.cbrt() + 2.0).ceil() as u32 + 10;
        loop {
            if n_max > MAX_TERMS {
                return Err(Error::arg(
                    "radius",
                    format!("the cylinder is too large electrically (k a = {x:.3e})"),
                ));
            }
            cyl.coefficients_upto(n_max);
            if cyl.last_term_bound() < 1e-15 {
                return Ok(cyl);
            }
            n_max += 5;
        }
    }

    fn coefficients_upto(&mut self, n_max: u32) {
        let x0 = self.k0 * self.radius;
        let (j0, jp0, y0, yp0) = jy_upto(n_max, x0);
        let h = |n: usize| Complex64::new(j0[n], y0[n]);
        let hp = |n: usize| Complex64::new(jp0[n], yp0[n]);
        let len = n_max as usize + 1;
        if self.pec {
            self.a = (0..len)
                .map(|n| match self.polarization {
                    MiePolarization::TMz => -j0[n] / h(n),
                    MiePolarization::TEz => -jp0[n] / hp(n),
                })
                .collect();
            self.c.clear();
            return;
        }
        let x1 = self.k1() * self.radius;
        let (j1, jp1) = j_upto(n_max, x1);
        let q = match self.polarization {
            MiePolarization::TMz => (self.eps_r / self.mu_r).sqrt(),
            MiePolarization::TEz => (self.mu_r / self.eps_r).sqrt(),
        };
        let wronskian = Complex64::new(0.0, 2.0 / (PI * x0));
        self.a.clear();
        self.c.clear();
        for n in 0..len {
            let d = j1[n] * hp(n) - q * jp1[n] * h(n);
            self.a.push((q * jp1[n] * j0[n] - j1[n] * jp0[n]) / d);
            self.c.push(wronskian / d);
        }
    }

    /// Bound on the size of the last retained term on r = a.
    fn last_term_bound(&self) -> f64 {
        let n = self.a.len() - 1;
        let x0 = self.k0 * self.radius;
        let h = Complex64::new(
            super::bessel::jn(n as u32, x0),
            super::bessel::yn(n as u32, x0),
        );
        let mut b = (self.a[n] * h).norm();
        if !self.pec {
            b += self.c[n].norm() * super::bessel::jn(n as u32, self.k1() * self.radius).abs();
        }
        if b.is_finite() {
            b
        } else {
            f64::INFINITY
        }
    }

    /// Vacuum wavenumber k0 = 2π/λ0 (1/m).
    pub fn k0(&self) -> f64 {
        self.k0
    }

    /// Interior wavenumber k1 = k0 √(ε_r μ_r) (1/m; k0 for a PEC, where it is unused).
    pub fn k1(&self) -> f64 {
        self.k0 * (self.eps_r * self.mu_r).sqrt()
    }

    /// Radius a (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Relative permittivity ε_r (1 for a PEC).
    pub fn eps_r(&self) -> f64 {
        self.eps_r
    }

    /// Relative permeability μ_r (1 for a PEC).
    pub fn mu_r(&self) -> f64 {
        self.mu_r
    }

    /// Whether the cylinder is a perfect electric conductor.
    pub fn is_pec(&self) -> bool {
        self.pec
    }

    /// The polarisation (which component the field functions return).
    pub fn polarization(&self) -> MiePolarization {
        self.polarization
    }

    /// Centre (xc, yc) (m).
    pub fn center(&self) -> [f64; 2] {
        self.center
    }

    /// Incidence direction angle φ (rad).
    pub fn incidence_angle(&self) -> f64 {
        self.incidence_angle
    }

    /// Highest order N kept in the series.
    pub fn n_max(&self) -> u32 {
        self.a.len() as u32 - 1
    }

    /// Scattering coefficients a_n, n = 0..=N (a_{−n} = a_n).
    pub fn scattering_coefficients(&self) -> &[Complex64] {
        &self.a
    }

    /// Interior coefficients c_n, n = 0..=N (c_{−n} = c_n); empty for a PEC.
    pub fn interior_coefficients(&self) -> &[Complex64] {
        &self.c
    }

    fn polar(&self, x: f64, y: f64) -> (f64, f64) {
        let dx = x - self.center[0];
        let dy = y - self.center[1];
        (dx.hypot(dy), dy.atan2(dx))
    }

    /// The incident plane wave e^{i k0 ((x − xc) cos φ + (y − yc) sin φ)} at (x, y).
    pub fn incident(&self, x: f64, y: f64) -> Complex64 {
        let (s, c) = self.incidence_angle.sin_cos();
        let phase = self.k0 * ((x - self.center[0]) * c + (y - self.center[1]) * s);
        Complex64::from_polar(1.0, phase)
    }

    /// The total field (Ez for TMz, Hz for TEz) at (x, y): the exterior series for
    /// r ≥ a, the interior one for r < a (0 inside a PEC).
    pub fn field(&self, x: f64, y: f64) -> Complex64 {
        let (r, theta) = self.polar(x, y);
        let region = if r >= self.radius {
            MieRegion::Outside
        } else {
            MieRegion::Inside
        };
        self.series_polar(region, r, theta).0
    }

    /// The scattered field, total − incident, at (x, y) (inside the cylinder too, where
    /// it is the interior field minus the incident wave).
    pub fn scattered(&self, x: f64, y: f64) -> Complex64 {
        self.field(x, y) - self.incident(x, y)
    }

    /// The total field and its radial derivative ∂/∂r at polar coordinates (r, θ)
    /// about the centre (θ from +x), from the series of `region` whatever r is — so
    /// both sides of r = a can be compared exactly there. `Outside` needs r > 0;
    /// `Inside` gives (0, 0) for a PEC.
    pub fn series_polar(&self, region: MieRegion, r: f64, theta: f64) -> (Complex64, Complex64) {
        let rel = theta - self.incidence_angle;
        let n_max = self.n_max();
        let mut u = Complex64::new(0.0, 0.0);
        let mut du = Complex64::new(0.0, 0.0);
        let (coef, k, f, fp) = match region {
            MieRegion::Inside => {
                if self.pec {
                    return (u, du);
                }
                let k1 = self.k1();
                let (j, jp) = j_upto(n_max, k1 * r);
                let f: Vec<Complex64> = j.iter().map(|&v| Complex64::new(v, 0.0)).collect();
                let fp: Vec<Complex64> = jp.iter().map(|&v| Complex64::new(v, 0.0)).collect();
                (&self.c, k1, f, fp)
            }
            MieRegion::Outside => {
                let kr = self.k0 * r;
                let (j, jp, y, yp) = jy_upto(n_max, kr);
                let f = j
                    .iter()
                    .zip(&y)
                    .map(|(&a, &b)| Complex64::new(a, b))
                    .collect();
                let fp = jp
                    .iter()
                    .zip(&yp)
                    .map(|(&a, &b)| Complex64::new(a, b))
                    .collect();
                let phase = kr * rel.cos();
                u = Complex64::from_polar(1.0, phase);
                du = Complex64::new(0.0, self.k0 * rel.cos()) * u;
                (&self.a, self.k0, f, fp)
            }
        };
        for n in 0..=n_max as usize {
            let weight = if n == 0 {
                1.0
            } else {
                2.0 * (n as f64 * rel).cos()
            };
            let cn = i_pow(n) * coef[n] * weight;
            u += cn * f[n];
            du += cn * fp[n] * k;
        }
        (u, du)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vacuum_cylinder_scatters_nothing() {
        for pol in [MiePolarization::TMz, MiePolarization::TEz] {
            let c = MieCylinder::dielectric(pol, 0.3, 1.0, 1.0, 1.0).unwrap();
            for a in c.scattering_coefficients() {
                assert!(a.norm() < 1e-15, "{a}");
            }
            for cn in c.interior_coefficients() {
                assert!((cn - 1.0).norm() < 1e-12, "{cn}");
            }
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(MieCylinder::dielectric(MiePolarization::TMz, 0.0, 2.0, 1.0, 1.0).is_err());
        assert!(MieCylinder::dielectric(MiePolarization::TMz, 1.0, -2.0, 1.0, 1.0).is_err());
        assert!(MieCylinder::pec(MiePolarization::TEz, 1.0, f64::NAN).is_err());
    }
}
