//! The periodic axes `[boundary]` asks for, and the checks they need.

use super::{FaceKind, Scene};
use crate::error::{Error, Result};
use crate::particles::{ParticleSet, Periodicity};
use std::path::Path;

impl Scene {
    /// Per axis, whether `[boundary]` makes it periodic.
    pub fn periodic_axes(&self) -> Vec<bool> {
        let dim = self.dim();
        (0..dim).map(|a| self.boundary.periodic(dim, a)).collect()
    }

    /// The periodic axes with their period cells `[origin, origin + cells·Δx)`.
    pub fn periodicity(&self) -> Periodicity {
        let (lo, hi) = self.bounds();
        let periods: Vec<Option<f64>> = self
            .periodic_axes()
            .iter()
            .enumerate()
            .map(|(a, &p)| p.then(|| hi[a] - lo[a]))
            .collect();
        Periodicity::new(&lo, &periods)
    }
}

/// Refuses `periodic` on one face of an axis only (a period joins both faces).
pub fn check_periodic_faces(scene: &Scene) -> Result<()> {
    let dim = scene.dim();
    for a in 0..dim {
        let name = crate::maxwell::axis_name(dim, a);
        let faces = scene.boundary.faces(dim, a);
        let periodic = faces.map(|f| f == FaceKind::Periodic);
        if periodic[0] != periodic[1] {
            return Err(Error::scene(
                format!("boundary.{name}"),
                format!(
                    "\"periodic\" joins the two faces of an axis and must be on both, got \
                     [\"{}\", \"{}\"] (write {name} = \"periodic\")",
                    faces[0].name(),
                    faces[1].name()
                ),
            ));
        }
    }
    Ok(())
}

/// Refuses particles read from `path` that lie outside the period cell
/// `[origin, origin + L)` of a periodic axis (the images would overlap), naming `key`
/// (`domain.particles`, or `domain.particles.E` etc. for per-set files).
pub fn check_periodic_particles(
    scene: &Scene,
    set: &ParticleSet,
    path: &Path,
    key: &str,
) -> Result<()> {
    let p = scene.periodicity();
    for a in 0..set.dim() {
        let Some(l) = p.period(a) else { continue };
        let (lo, hi) = (p.origin(a), p.origin(a) + l);
        if let Some(i) = set.axis(a).iter().position(|&x| !(x >= lo && x < hi)) {
            return Err(Error::scene(
                key,
                format!(
                    "{}: particle {i} at {:?} is outside the period [{lo}, {hi}) of \
                     periodic axis {} (the end {hi} is the image of {lo}: shift the \
                     particle by the period)",
                    path.display(),
                    &set.position(i)[..set.dim()],
                    crate::maxwell::axis_name(set.dim(), a)
                ),
            ));
        }
    }
    Ok(())
}
