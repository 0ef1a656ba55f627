//! Error of a DFT field against the Mie series of a circular cylinder.

use super::dft::DftAccumulator;
use super::plane_wave::IncidentWave;
use crate::error::{Error, Result};
use crate::maxwell::CurlRows;
use crate::particles::Arrangement;
use crate::reference::{MieCylinder, MiePolarization};
use crate::scene::{ReferenceKind, Scene};
use serde::Serialize;

/// rel L2 of the total field (DFT at f0, normalised by the incident wave) against the
/// Mie series, `√(Σ|F_i − F_mie(x_i)|² / Σ|F_mie(x_i)|²)` over the particles of the
/// reference component in each region.
#[derive(Debug, Clone, Serialize)]
pub struct ScatteringError {
    /// Compared component (Ez for TMz, Hz for TEz).
    pub component: String,
    /// Frequency (Hz).
    pub frequency: f64,
    /// Cylinder radius a (m).
    pub radius: f64,
    /// Annulus a ≤ r ≤ a + λ0.
    pub annulus_rel_l2: f64,
    /// Inside r < a (null for a PEC cylinder, whose inside carries no field).
    pub inside_rel_l2: Option<f64>,
    /// Both regions together.
    pub combined_rel_l2: f64,
    /// Particles in the annulus.
    pub annulus_particles: usize,
    /// Particles inside.
    pub inside_particles: usize,
}

/// The Mie comparison of a scene with `[reference] kind = "mie_cylinder"`, or `None`.
pub fn mie_error(
    scene: &Scene,
    arr: &Arrangement,
    ops: &CurlRows<'_>,
    dft: &DftAccumulator,
    incident: Option<&IncidentWave>,
) -> Result<Option<ScatteringError>> {
    if scene.reference.as_ref().map(|r| r.kind) != Some(ReferenceKind::MieCylinder) {
        return Ok(None);
    }
    let obj = &scene.objects[0];
    let wave = incident.expect("validated: a plane-wave source");
    let c = IncidentWave::reference_component(wave.polarization);
    let frequency = dft.frequency(c, 0).ok_or_else(|| {
        Error::scene(
            "dft[0].components",
            format!("mie_cylinder compares {}", c.name()),
        )
    })?;
    let values = dft.values(c, 0).expect("channel exists");
    let lambda = wave.c / frequency;
    let center = obj.center.clone().unwrap_or_default();
    let a = obj.radius.unwrap_or_default();
    let pol = match wave.polarization {
        crate::particles::Polarization::TEz => MiePolarization::TEz,
        _ => MiePolarization::TMz,
    };
    let bad = |e: crate::Error| Error::scene("object[0]", e.to_string());
    let mie = if obj.is_pec() {
        MieCylinder::pec(pol, a, lambda).map_err(bad)?
    } else {
        let bg_eps = scene.medium.eps_r;
        let bg_mu = scene.medium.mu_r;
        MieCylinder::dielectric(pol, a, obj.eps_r() / bg_eps, obj.mu_r() / bg_mu, lambda)
            .map_err(bad)?
    }
    .with_center([center[0], center[1]])
    .with_incidence_angle(wave.direction[1].atan2(wave.direction[0]));
    // The DFT is normalised at the wave's phase origin; the series at the cylinder
    // centre: shift the series' phase to the wave's origin.
    let shift = mie.incident(wave.origin[0], wave.origin[1]).conj();
    let blk = ops.block(c).expect("component");
    let set = &arr.sets[blk.set];
    let (mut na, mut da, mut ni, mut di) = (0.0, 0.0, 0.0, 0.0);
    let (mut count_a, mut count_i) = (0, 0);
    for (i, f) in values.iter().enumerate() {
        let p = set.position(i);
        let r = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
        let inside = r < a;
        if r > a + lambda || (inside && obj.is_pec()) {
            continue;
        }
        let exact = mie.field(p[0], p[1]) * shift;
        let e2 = (f - exact).norm_sqr();
        let x2 = exact.norm_sqr();
        if inside {
            ni += e2;
            di += x2;
            count_i += 1;
        } else {
            na += e2;
            da += x2;
            count_a += 1;
        }
    }
    let ratio = |n: f64, d: f64| if d > 0.0 { (n / d).sqrt() } else { f64::NAN };
    Ok(Some(ScatteringError {
        component: c.name().into(),
        frequency,
        radius: a,
        annulus_rel_l2: ratio(na, da),
        inside_rel_l2: (count_i > 0).then(|| ratio(ni, di)),
        combined_rel_l2: ratio(na + ni, da + di),
        annulus_particles: count_a,
        inside_particles: count_i,
    }))
}
