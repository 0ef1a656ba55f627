//! The exact solution a scene names, evaluated at particles.

use super::drives::nearest_entry;
use crate::error::{Error, Result};
use crate::maxwell::CurlRows;
use crate::particles::{Arrangement, Component, Polarization};
use crate::reference::{
    DipoleKind, HardSource1d, HertzianDipole, LineCurrent2d, MagneticLineCurrent2d,
};
use crate::scene::{component_of, ReferenceKind, Scene, SpatialLaw};
use crate::source::TimeProfile;
use crate::units::{C0, ETA0};

/// An exact (or, for `RegionFormula`, the paper's "theoretical") field.
#[derive(Debug, Clone)]
pub enum ExactSolution {
    /// Hard source at z0.
    HardSource1d(HardSource1d<TimeProfile>),
    /// Travelling Gaussian: `A exp(−((z − z0 − d c t)/w)²)`.
    Pulse1d {
        /// z0.
        center: f64,
        /// w.
        width: f64,
        /// ±1.
        direction: f64,
        /// A.
        amplitude: f64,
    },
    /// Electric line current (TMz).
    LineCurrent(LineCurrent2d<TimeProfile>),
    /// Magnetic line current (TEz).
    MagneticLineCurrent(MagneticLineCurrent2d<TimeProfile>),
    /// Electric or magnetic Hertzian dipole (3-D).
    Dipole(Box<HertzianDipole<TimeProfile>>),
    /// `A(r) s(t − r/c)` around `center`.
    RegionFormula {
        /// Centre.
        center: Vec<f64>,
        /// Amplitude law.
        law: SpatialLaw,
        /// A.
        amplitude: f64,
        /// Cap radius of the inverse-r law.
        radius_min: f64,
        /// s(t).
        profile: TimeProfile,
        /// Retarded by r/c.
        retarded: bool,
    },
}

impl ExactSolution {
    /// The reference of `scene` (None if it names none), anchored at the particle the
    /// source acts on, with the components it is compared on (one, or every E or H
    /// component for `reference.component = "E"` / `"H"`).
    pub fn from_scene(
        scene: &Scene,
        arr: &Arrangement,
        ops: &CurlRows<'_>,
    ) -> Result<Option<(ExactSolution, Vec<Component>)>> {
        let Some(r) = &scene.reference else {
            return Ok(None);
        };
        if scene.medium.eps_r != 1.0 || scene.medium.mu_r != 1.0 {
            return Err(Error::scene(
                "reference",
                "the exact references are for vacuum (medium.eps_r = medium.mu_r = 1)",
            ));
        }
        let pol = scene.domain.polarization;
        let default = match (r.kind, pol) {
            (ReferenceKind::Dipole, _) => "E",
            (_, Polarization::OneD) => "Ex",
            (_, Polarization::TMz | Polarization::ThreeD) => "Ez",
            (_, Polarization::TEz) => "Hz",
        };
        let components = match r.component.as_deref().unwrap_or(default) {
            "E" => pol.e_components().to_vec(),
            "H" => pol.h_components().to_vec(),
            c => vec![component_of(c, pol, "reference.component")?],
        };
        let anchor = |k: usize| -> Result<Vec<f64>> {
            let s = &scene.sources[k];
            let c = component_of(&s.component, pol, "source[0].component")?;
            let (i, _) = nearest_entry(arr, ops, c, &s.position);
            let set = &arr.sets[ops.block(c).expect("block").set];
            Ok(set.position(i)[..set.dim()].to_vec())
        };
        let exact = match r.kind {
            // Compared in the frequency domain ([`super::scattering_error`]).
            ReferenceKind::MieCylinder => return Ok(None),
            ReferenceKind::HardSource1d => {
                let z0 = anchor(0)?[0];
                ExactSolution::HardSource1d(HardSource1d::new(z0, scene.sources[0].profile.clone()))
            }
            ReferenceKind::Pulse1d => {
                let i = scene.initial.as_ref().expect("validated");
                ExactSolution::Pulse1d {
                    center: i.center,
                    width: i.width,
                    direction: i.direction,
                    amplitude: i.amplitude,
                }
            }
            ReferenceKind::LineCurrent => {
                let p = anchor(0)?;
                let prof = scene.sources[0].profile.clone();
                let src = component_of(&scene.sources[0].component, pol, "source[0].component")?;
                match (pol, src) {
                    (Polarization::TMz, Component::Ez) => {
                        ExactSolution::LineCurrent(LineCurrent2d::new(p[0], p[1], prof))
                    }
                    (Polarization::TEz, Component::Hz) => ExactSolution::MagneticLineCurrent(
                        MagneticLineCurrent2d::new(p[0], p[1], prof),
                    ),
                    _ => {
                        return Err(Error::scene(
                            "reference.kind",
                            "line_current needs a current source on Ez (TMz) or Hz (TEz)",
                        ))
                    }
                }
            }
            ReferenceKind::Dipole => {
                let p = anchor(0)?;
                let s = &scene.sources[0];
                let src = component_of(&s.component, pol, "source[0].component")?;
                let kind = if src.is_electric() {
                    DipoleKind::Electric
                } else {
                    DipoleKind::Magnetic
                };
                let dipole = HertzianDipole::new(
                    kind,
                    [p[0], p[1], p[2]],
                    src.axis(),
                    s.profile.clone(),
                    crate::units::EPS0,
                    crate::units::MU0,
                )
                .map_err(|e| Error::scene("reference.kind", e.to_string()))?;
                ExactSolution::Dipole(Box::new(dipole))
            }
            ReferenceKind::RegionFormula => {
                let s = &scene.sources[0];
                ExactSolution::RegionFormula {
                    center: s.position.clone(),
                    law: s.law,
                    amplitude: s.amplitude,
                    radius_min: s.radius_min.unwrap_or(scene.domain.dx),
                    profile: s.profile.clone(),
                    retarded: s.retarded,
                }
            }
        };
        Ok(Some((exact, components)))
    }

    /// Source point the radii of the error mask are measured from.
    pub fn center(&self) -> Vec<f64> {
        match self {
            ExactSolution::HardSource1d(h) => vec![h.z0],
            ExactSolution::Pulse1d { center, .. } => vec![*center],
            ExactSolution::LineCurrent(l) => vec![l.x0, l.y0],
            ExactSolution::MagneticLineCurrent(l) => vec![l.x0, l.y0],
            ExactSolution::Dipole(d) => d.position().to_vec(),
            ExactSolution::RegionFormula { center, .. } => center.clone(),
        }
    }

    /// The field component `c` at `p` and time `t`.
    pub fn value(&self, c: Component, p: &[f64], t: f64) -> f64 {
        use Component::*;
        match self {
            ExactSolution::HardSource1d(h) => match c {
                Ex => h.ex(p[0], t),
                Hy => h.hy(p[0], t),
                _ => f64::NAN,
            },
            ExactSolution::Pulse1d {
                center,
                width,
                direction,
                amplitude,
            } => {
                let g = amplitude * (-((p[0] - center - direction * C0 * t) / width).powi(2)).exp();
                match c {
                    Ex => g,
                    Hy => direction * g / ETA0,
                    _ => f64::NAN,
                }
            }
            ExactSolution::LineCurrent(l) => match c {
                Ez => l.ez(p[0], p[1], t),
                Hx => l.hx(p[0], p[1], t),
                Hy => l.hy(p[0], p[1], t),
                _ => f64::NAN,
            },
            ExactSolution::MagneticLineCurrent(l) => match c {
                Hz => l.hz(p[0], p[1], t),
                Ex => l.ex(p[0], p[1], t),
                Ey => l.ey(p[0], p[1], t),
                _ => f64::NAN,
            },
            ExactSolution::Dipole(d) => {
                let x = [p[0], p[1], p[2]];
                let field = if c.is_electric() {
                    d.e(x, t)
                } else {
                    d.h(x, t)
                };
                field[c.axis()]
            }
            ExactSolution::RegionFormula {
                center,
                law,
                amplitude,
                radius_min,
                profile,
                retarded,
            } => {
                let r = p
                    .iter()
                    .zip(center)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt();
                let a = match law {
                    SpatialLaw::Uniform => *amplitude,
                    SpatialLaw::InverseR => amplitude / r.max(*radius_min),
                };
                let delay = if *retarded { r / C0 } else { 0.0 };
                a * profile.value(t - delay)
            }
        }
    }
}
