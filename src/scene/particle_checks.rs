//! Checks of the particle sets read from `domain.particles`: enough particles, all
//! inside the domain box, no two at the same place; and of the keys that go with them
//! (`domain.dual`, `domain.layout`, `kernel.b`).

use super::particle_files::matching_layout;
use super::Scene;
use crate::error::{Error, Result};
use crate::particles::ParticleSet;
use std::path::Path;

/// Two particles closer than this fraction of Δx are coincident.
pub const COINCIDENT_FRACTION: f64 = 1e-6;

/// Refuses a set with fewer than two particles, a particle more than `dx/2` outside
/// `[lo, hi]` (a perturbed lattice may stick out a little), or two particles within
/// [`COINCIDENT_FRACTION`] · `dx` of each other (naming their rows). Errors name `key`
/// (`domain.particles`, or `domain.particles.E` etc. for per-set files) and the file.
pub fn check_file_particles(
    set: &ParticleSet,
    lo: &[f64],
    hi: &[f64],
    dx: f64,
    path: &Path,
    key: &str,
) -> Result<()> {
    let file = path.display();
    let n = set.len();
    if n < 2 {
        return Err(Error::scene(
            key,
            format!(
                "{file}: {n} particle(s); SPH derivatives need at least two particles \
                 (with one, the operators are zero and dt_max is infinite)"
            ),
        ));
    }
    let dim = set.dim();
    let slack = 0.5 * dx;
    for i in 0..n {
        let p = set.position(i);
        for a in 0..dim {
            if p[a] < lo[a] - slack || p[a] > hi[a] + slack {
                return Err(Error::scene(
                    key,
                    format!(
                        "{file}: particle {i} at {:?} is outside the domain box [{lo:?}, \
                         {hi:?}] by more than dx/2 (domain.origin, domain.size)",
                        &p[..dim]
                    ),
                ));
            }
        }
    }
    // Coordinates quantized to COINCIDENT_FRACTION · dx, sorted: equal neighbours in
    // the order are coincident particles.
    let q = COINCIDENT_FRACTION * dx;
    let key_of = |i: usize| -> [i64; 3] {
        let p = set.position(i);
        let mut k = [0i64; 3];
        for a in 0..dim {
            k[a] = ((p[a] - lo[a]) / q).round() as i64;
        }
        k
    };
    let mut order: Vec<usize> = Vec::new();
    order
        .try_reserve_exact(n)
        .map_err(|_| Error::scene(key, format!("{file}: out of memory for {n} particles")))?;
    order.extend(0..n);
    order.sort_unstable_by_key(|&i| (key_of(i), i));
    for w in order.windows(2) {
        if key_of(w[0]) == key_of(w[1]) {
            let (i, j) = (w[0].min(w[1]), w[0].max(w[1]));
            return Err(Error::scene(
                key,
                format!(
                    "{file}: particles {i} and {j} coincide (at {:?}; closer than \
                     {COINCIDENT_FRACTION:e} dx): duplicate particles double-count the \
                     volume and make the operators singular",
                    &set.position(i)[..dim]
                ),
            ));
        }
    }
    Ok(())
}

/// Resolves the files of `domain.particles` against `base_dir` (the scene file's
/// folder) and checks them: every file as [`check_file_particles`] and against the
/// period cells; `domain.dual` only with one file and in a dimension it supports;
/// `domain.layout`, if given, the layout the files' sets make; `kernel.b = "auto"`
/// only where that layout exists.
pub fn check_particle_files(scene: &mut Scene, base_dir: &Path) -> Result<()> {
    let dual = scene.domain.dual;
    let Some(files) = scene.domain.particles.as_mut() else {
        return match dual {
            Some(rule) => Err(Error::scene(
                "domain.dual",
                format!(
                    "\"{}\" generates the H set from the particles of domain.particles = \
                     \"file\", which the scene does not give (a generated lattice takes \
                     its H set from domain.layout)",
                    rule.name()
                ),
            )),
            None => Ok(()),
        };
    };
    files.resolve(base_dir);
    let files = files.clone();
    let pol = scene.domain.polarization;
    let dim = scene.dim();
    let listed = || {
        files
            .paths()
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(rule) = dual {
        if files.is_table() {
            return Err(Error::scene(
                "domain.dual",
                format!(
                    "\"{}\" generates the H set from one file, but domain.particles is a \
                     table of files ({}): give domain.particles = \"file\" or leave \
                     domain.dual out",
                    rule.name(),
                    listed()
                ),
            ));
        }
        if !rule.supports_dim(dim) {
            return Err(Error::scene(
                "domain.dual",
                format!(
                    "\"{}\" is implemented in 1-D only, not for polarization `{}` ({}): \
                     give the H particles in a file, domain.particles = {{ E = \"…\", \
                     H = \"…\" }}",
                    rule.name(),
                    pol.name(),
                    listed()
                ),
            ));
        }
    }
    let assignment = files.assignment(pol)?;
    let derived = scene.layout();
    if let Some(given) = scene.domain.layout.filter(|&l| l != derived) {
        let reason = if files.is_table() || dual.is_some() {
            format!(
                "layout `{}` does not match the particle sets of domain.particles{} \
                 (which group the components as layout `{}`): leave domain.layout out",
                given.name(),
                if dual.is_some() {
                    " and domain.dual"
                } else {
                    ""
                },
                derived.name()
            )
        } else {
            "particles from a file carry every component on one set: use layout = \
             \"same\" or leave it out"
                .to_string()
        };
        return Err(Error::scene("domain.layout", reason));
    }
    let (lo, hi) = scene.bounds();
    for (key, path) in &assignment.files {
        let set = crate::io::read_particles(path, dim, Some(scene.domain.dx.powi(dim as i32)))
            .map_err(|e| Error::scene(key.as_str(), e.to_string()))?;
        check_file_particles(&set, &lo, &hi, scene.domain.dx, path, key)?;
        super::periodic_checks::check_periodic_particles(scene, &set, path, key)?;
    }
    let auto = matches!(scene.kernel.b, super::SmoothingSpec::Auto(_));
    if auto && files.is_table() && matching_layout(pol, &assignment.component_set).is_none() {
        return Err(Error::scene(
            "kernel.b",
            format!(
                "\"auto\" takes b from the lattice layout whose sets match the particle \
                 files, and no layout of polarization `{}` groups the components as \
                 domain.particles does ({}): give kernel.b as a number (b/dx)",
                pol.name(),
                listed()
            ),
        ));
    }
    Ok(())
}
