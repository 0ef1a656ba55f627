//! A scene run on operators read from a file must describe the same domain: same
//! spacing, same box (for lattice files), every source and probe among the particles.

use crate::error::{Error, Result};
use crate::particles::Arrangement;
use crate::scene::Scene;

/// Refuses `scene` on `arr` (particles of an operator file) when the spacing or the
/// box differ, or a source or probe lies outside the particles' bounding box by more
/// than one Δx. Without this, a probe or source far outside would silently act on the
/// nearest corner particle.
pub fn check_scene_fits(scene: &Scene, arr: &Arrangement) -> Result<()> {
    let dim = scene.dim();
    let dx = arr.dx;
    let rel = (scene.domain.dx - dx).abs() / dx;
    if rel > 1e-9 {
        return Err(Error::scene(
            "domain.dx",
            format!(
                "{} m does not match the operator file's dx = {dx} m",
                scene.domain.dx
            ),
        ));
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for set in &arr.sets {
        if let Some((l, h)) = set.bounds() {
            for a in 0..dim {
                lo[a] = lo[a].min(l[a]);
                hi[a] = hi[a].max(h[a]);
            }
        }
    }
    let (slo, shi) = scene.bounds();
    let tol = 1e-6 * dx;
    if arr.layout.is_some() {
        for a in 0..dim {
            // Node sites include both ends of the box.
            if (slo[a] - lo[a]).abs() > tol || (shi[a] - hi[a]).abs() > tol {
                return Err(Error::scene(
                    "domain.size",
                    format!(
                        "the scene's box [{:?}, {:?}] does not match the operator file's \
                         particles, which span [{:?}, {:?}]",
                        &slo[..dim],
                        &shi[..dim],
                        &lo[..dim],
                        &hi[..dim]
                    ),
                ));
            }
        }
    }
    let within = |p: &[f64]| (0..dim).all(|a| p[a] >= lo[a] - dx && p[a] <= hi[a] + dx);
    let points = scene
        .sources
        .iter()
        .enumerate()
        .map(|(k, s)| (format!("source[{k}].position"), &s.position))
        .chain(
            scene
                .probes
                .iter()
                .enumerate()
                .map(|(k, p)| (format!("probe[{k}].position"), &p.position)),
        );
    for (key, p) in points {
        if p.len() == dim && !within(p) {
            return Err(Error::scene(
                key,
                format!(
                    "{p:?} lies outside the operator file's particles, which span [{:?}, \
                     {:?}]",
                    &lo[..dim],
                    &hi[..dim]
                ),
            ));
        }
    }
    Ok(())
}
