//! Checks of `[boundary]` against the scene's dimension, and the periodic axes it
//! asks for.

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

/// Refuses keys of axes the scene does not have (`y` in 1-D, `z` in 2-D), `periodic`
/// on one face of an axis only (a period joins both faces), and `periodic` on an axis
/// that also has a `pml` face.
pub fn check_boundary(scene: &Scene) -> Result<()> {
    let dim = scene.dim();
    let b = &scene.boundary;
    let present: &[(&str, bool)] = &[
        ("x", b.x.is_some()),
        ("y", b.y.is_some()),
        ("z", b.z.is_some()),
    ];
    let axes: &[&str] = if dim == 1 { &["z"] } else { &["x", "y"] };
    for &(name, set) in present {
        if set && !axes.contains(&name) {
            return Err(Error::scene(
                format!("boundary.{name}"),
                format!(
                    "a {dim}-D scene has no {name} axis (its axes are {})",
                    axes.join(" and ")
                ),
            ));
        }
    }
    for (a, name) in axes.iter().enumerate() {
        let faces = b.faces(dim, a);
        let periodic = faces.map(|f| f == FaceKind::Periodic);
        if periodic.contains(&true) && faces.contains(&FaceKind::Pml) {
            return Err(Error::scene(
                format!("boundary.{name}"),
                "a periodic axis has no face for a pml: use \"periodic\" or \"pml\" on \
                 both faces"
                    .to_string(),
            ));
        }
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
/// `[origin, origin + L)` of a periodic axis (the images would overlap), naming
/// `domain.particles`.
pub fn check_periodic_particles(scene: &Scene, set: &ParticleSet, path: &Path) -> Result<()> {
    let p = scene.periodicity();
    for a in 0..set.dim() {
        let Some(l) = p.period(a) else { continue };
        let (lo, hi) = (p.origin(a), p.origin(a) + l);
        if let Some(i) = set.axis(a).iter().position(|&x| !(x >= lo && x < hi)) {
            return Err(Error::scene(
                "domain.particles",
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
