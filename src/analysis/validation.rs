//! The validation scenes with exact references, re-parameterised for the analyses.

use super::{Geometry, OperatorVariant};
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::scan::SmoothingLength;
use crate::scene::{parse_scene, AutoTag, Scene, SmoothingSpec};
use crate::source::TimeProfile;
use crate::units::C0;
use std::path::Path;

const PULSE_1D: &str = include_str!("../../data/scenes/validation_1d_pulse.toml");
const LINE_CURRENT_TMZ: &str =
    include_str!("../../data/scenes/validation_2d_line_current_tmz.toml");

/// A validation scene with an exact reference (`data/scenes/validation_*.toml`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValidationScene {
    /// `validation_1d_pulse`: a Gaussian pulse `exp(−((z − z0 − c t)/w)²)`, w = 1 m,
    /// travelling 30 m. Its wavelength is taken as `λ = π w` (the wavelength at which
    /// the spectrum `exp(−k²w²/4)` has fallen to 1/e), so the scene's Δx = 0.1 m is
    /// 31.4 particles per wavelength.
    Pulse1d,
    /// `validation_2d_line_current_tmz`: a Ricker line current (peak 149.9 MHz,
    /// λ = 2 m) against the exact 2-D Green's function after 30 ns; Δx = 0.1 m is 20
    /// particles per wavelength.
    LineCurrentTmz,
}

/// What to change in a validation scene.
#[derive(Debug, Clone, Copy)]
pub struct SceneSettings {
    /// Geometry (the layout is written into the scene; the polarization must match).
    pub geometry: Geometry,
    /// Kernel.
    pub kernel: KernelKind,
    /// Smoothing length.
    pub b: SmoothingLength,
    /// Jitter as a fraction of Δx.
    pub jitter: f64,
    /// Volumes, drop tolerance, correction, pairing.
    pub variant: OperatorVariant,
    /// dt as a fraction of dt_max.
    pub courant: f64,
    /// Particles per wavelength (sets Δx); `None` keeps the scene's Δx.
    pub ppw: Option<f64>,
}

impl ValidationScene {
    /// Short name: `1d` or `2d`.
    pub fn name(self) -> &'static str {
        match self {
            ValidationScene::Pulse1d => "1d",
            ValidationScene::LineCurrentTmz => "2d",
        }
    }

    /// The scene of the short name.
    pub fn parse(text: &str, flag: &str) -> Result<Self> {
        match text {
            "1d" | "validation_1d_pulse" => Ok(ValidationScene::Pulse1d),
            "2d" | "validation_2d_line_current_tmz" => Ok(ValidationScene::LineCurrentTmz),
            other => Err(Error::arg(
                flag,
                format!("unknown scene `{other}` (expected 1d or 2d)"),
            )),
        }
    }

    /// The scene as stored.
    pub fn base(self) -> Scene {
        let text = match self {
            ValidationScene::Pulse1d => PULSE_1D,
            ValidationScene::LineCurrentTmz => LINE_CURRENT_TMZ,
        };
        parse_scene(text, "<embedded validation scene>", Path::new("."))
            .expect("embedded validation scene parses")
    }

    /// The wavelength (m) that "particles per wavelength" refers to.
    pub fn wavelength(self) -> f64 {
        let scene = self.base();
        match self {
            ValidationScene::Pulse1d => {
                std::f64::consts::PI * scene.initial.as_ref().expect("pulse").width
            }
            ValidationScene::LineCurrentTmz => match scene.sources[0].profile {
                TimeProfile::Ricker { frequency, .. } => C0 / frequency,
                _ => unreachable!("the 2-D validation scene is driven by a Ricker wavelet"),
            },
        }
    }

    /// The geometry of the stored scene.
    pub fn default_geometry(self) -> Geometry {
        let s = self.base();
        Geometry::new(s.domain.polarization, s.layout())
    }

    /// The scene with `settings` applied. Δx = λ/ppw; the domain size, sources, the
    /// reference and the duration are kept (the cell count is `round(size/Δx)`).
    pub fn scene(self, settings: &SceneSettings) -> Result<Scene> {
        let mut s = self.base();
        if settings.geometry.polarization != s.domain.polarization {
            return Err(Error::arg(
                "geometry",
                format!(
                    "scene {} is {}, not {}",
                    self.name(),
                    s.domain.polarization.name(),
                    settings.geometry.polarization.name()
                ),
            ));
        }
        s.domain.layout = Some(settings.geometry.layout);
        if let Some(ppw) = settings.ppw {
            s.domain.dx = self.wavelength() / ppw;
        }
        s.domain.jitter = settings.jitter;
        s.kernel.name = settings.kernel.name().into();
        if let KernelKind::Gaussian { sigma } = settings.kernel {
            s.kernel.sigma = sigma;
        }
        s.kernel.b = match settings.b {
            SmoothingLength::Ratio(r) => SmoothingSpec::Ratio(r),
            SmoothingLength::Auto => SmoothingSpec::Auto(AutoTag::Auto),
        };
        settings.variant.apply_to_scene(&mut s);
        s.time.courant = settings.courant;
        s.name = format!("{}_{}", s.name, settings.geometry.name());
        Ok(s)
    }
}
