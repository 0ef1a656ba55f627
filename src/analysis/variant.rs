//! How an operator pair is built beyond kernel and b: volumes, drop tolerance,
//! correction and pairing.

use crate::error::{Error, Result};
use crate::maxwell::{Correction, CorrectionObjective, Pairing};
use crate::particles::VolumeRule;
use crate::scene::Scene;
use serde::Serialize;

/// The construction options of an operator pair, written as `+`-joined tokens:
/// `plain` (nothing), `sph` (SPH volumes), `voronoi` (Voronoi volumes, 1-D), `quadrature` (quadrature volumes of degree 2p − 1, 1-D), `moments` (moment-fitted volumes), `hats` (fitted to the hats alone), `drop=1e-3` (row-relative drop tolerance),
/// `linear` (row-wise correction), `global` / `global2` / `global3` (the global
/// correction of degree 1, 2, 3), `compact` (the global correction's compact objective,
/// see [`CorrectionObjective`]), `skew` / `skew_mean` (pairing), e.g.
/// `sph+linear+skew_mean`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OperatorVariant {
    /// Particle volumes.
    pub volumes: VolumeRule,
    /// Relative drop threshold of assembled entries.
    pub drop_tolerance: f64,
    /// Correction of the derivatives (row-wise or global).
    pub correction: Correction,
    /// Degree of the global correction.
    pub correction_degree: usize,
    /// Objective of the global correction.
    pub correction_objective: CorrectionObjective,
    /// How C_HE is related to C_EH.
    pub pairing: Pairing,
}

impl Default for OperatorVariant {
    fn default() -> Self {
        OperatorVariant {
            volumes: VolumeRule::Nominal,
            drop_tolerance: 0.0,
            correction: Correction::None,
            correction_degree: 1,
            correction_objective: CorrectionObjective::Sph,
            pairing: Pairing::Independent,
        }
    }
}

/// b_V/Δx of the SPH volume estimate used by the analyses (the scene default).
pub const VOLUME_B: f64 = 1.0;

impl OperatorVariant {
    /// Parses `plain` or `+`-joined tokens (see the type docs).
    pub fn parse(text: &str, flag: &str) -> Result<Self> {
        let mut v = OperatorVariant::default();
        for tok in text.split('+').map(str::trim) {
            match tok {
                "plain" | "" => {}
                "sph" => v.volumes = VolumeRule::Sph,
                "voronoi" => v.volumes = VolumeRule::Voronoi,
                "quadrature" => v.volumes = VolumeRule::Quadrature,
                "moments" => v.volumes = VolumeRule::Moments,
                "hats" => v.volumes = VolumeRule::Hats,
                "linear" => v.correction = Correction::Linear,
                "global" | "global1" => {
                    v.correction = Correction::Global;
                    v.correction_degree = 1;
                }
                "global2" => {
                    v.correction = Correction::Global;
                    v.correction_degree = 2;
                }
                "global3" => {
                    v.correction = Correction::Global;
                    v.correction_degree = 3;
                }
                "compact" => v.correction_objective = CorrectionObjective::Compact,
                "skew" => v.pairing = Pairing::Skew,
                "skew_mean" => v.pairing = Pairing::SkewMean,
                t if t.starts_with("drop=") => {
                    let x: f64 = t[5..]
                        .parse()
                        .map_err(|_| Error::arg(flag, format!("bad drop tolerance in `{t}`")))?;
                    if !(x.is_finite() && (0.0..1.0).contains(&x)) {
                        return Err(Error::arg(
                            flag,
                            format!("drop tolerance {x} not in [0, 1)"),
                        ));
                    }
                    v.drop_tolerance = x;
                }
                other => {
                    return Err(Error::arg(
                        flag,
                        format!(
                            "unknown variant token `{other}` (expected plain, sph, voronoi, quadrature, moments, hats, \
                             drop=TOL, linear, global, global2, global3, compact, skew or skew_mean, joined by +)"
                        ),
                    ))
                }
            }
        }
        Ok(v)
    }

    /// The canonical name (`plain` when nothing is set).
    pub fn name(&self) -> String {
        let mut parts: Vec<String> = Vec::new();
        match self.volumes {
            VolumeRule::Sph => parts.push("sph".into()),
            VolumeRule::Voronoi => parts.push("voronoi".into()),
            VolumeRule::Quadrature => parts.push("quadrature".into()),
            VolumeRule::Moments => parts.push("moments".into()),
            VolumeRule::Hats => parts.push("hats".into()),
            VolumeRule::Nominal => {}
        }
        if self.drop_tolerance > 0.0 {
            parts.push(format!("drop={:e}", self.drop_tolerance));
        }
        match (self.correction, self.correction_degree) {
            (Correction::Linear, _) => parts.push("linear".into()),
            (Correction::Global, 1) => parts.push("global".into()),
            (Correction::Global, p) => parts.push(format!("global{p}")),
            (Correction::None, _) => {}
        }
        if self.correction_objective != CorrectionObjective::Sph {
            parts.push(self.correction_objective.name().into());
        }
        if self.pairing != Pairing::Independent {
            parts.push(self.pairing.name().into());
        }
        if parts.is_empty() {
            "plain".into()
        } else {
            parts.join("+")
        }
    }

    /// The assembly options of the variant (volumes are set on the particles).
    pub fn options(&self) -> crate::simulation::OperatorOptions {
        crate::simulation::OperatorOptions {
            drop_tolerance: self.drop_tolerance,
            correction: self.correction,
            correction_degree: self.correction_degree,
            correction_objective: self.correction_objective,
            pairing: self.pairing,
            walls: None,
        }
    }

    /// Writes the variant into a scene's keys (`domain.volumes`, `domain.volume_b`,
    /// `kernel.drop_tolerance`, `kernel.correction`, `kernel.pairing`).
    pub fn apply_to_scene(&self, scene: &mut Scene) {
        scene.domain.volumes = self.volumes;
        scene.domain.volume_b = VOLUME_B;
        scene.kernel.drop_tolerance = self.drop_tolerance;
        scene.kernel.correction = self.correction;
        scene.kernel.correction_degree = self.correction_degree;
        scene.kernel.correction_objective = self.correction_objective;
        scene.kernel.pairing = self.pairing;
    }
}
