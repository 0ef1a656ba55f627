//! `domain.particles`: one particle file for every component, or one per field set or
//! per component, and which component lives on which file's set.
//!
//! - `particles = "p.csv"`: every component on the one set (layout `same`);
//! - `particles = { E = "e.csv", H = "h.csv" }`: every E component on the E set, every
//!   H component on the H set (1-D: Ex on E, Hy on H; TMz: Ez on E, Hx and Hy on H;
//!   TEz: Ex and Ey on E, Hz on H; 3-D: Ex, Ey, Ez on E, Hx, Hy, Hz on H);
//! - per component, e.g. TMz `{ Ez = "ez.csv", Hx = "hx.csv", Hy = "hy.csv" }`, and a
//!   field key with component keys of the other field (`{ E = "e.csv", Hx = …, Hy = … }`).
//!
//! Every component of the polarization gets exactly one file, from its own key or its
//! field's; components naming the same file share one set.

use super::particle_files_de::ParticleFilesVisitor;
use super::Scene;
use crate::error::{Error, Result};
use crate::particles::{Arrangement, Component, Layout, Polarization};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The value of `domain.particles`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ParticleFiles {
    /// One file: every component on its set.
    One(PathBuf),
    /// A table from `E`, `H` or a component name (`Ez`, `Hx`, …) to a file.
    PerSet(BTreeMap<String, PathBuf>),
}

impl<'de> Deserialize<'de> for ParticleFiles {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(ParticleFilesVisitor)
    }
}

/// The distinct files of `domain.particles` and the set of every component.
#[derive(Debug, Clone, PartialEq)]
pub struct FileAssignment {
    /// Per set: the scene key errors about the file name (`domain.particles` or
    /// `domain.particles.E`, …) and the file.
    pub files: Vec<(String, PathBuf)>,
    /// Component → index into `files`, in the polarization's storage order.
    pub component_set: Vec<(Component, usize)>,
}

/// The field key (`E` or `H`) of a component.
fn field_key(c: Component) -> &'static str {
    if c.is_electric() {
        "E"
    } else {
        "H"
    }
}

/// `Ez, Hx, Hy` for error messages.
fn names(cs: &[Component]) -> String {
    cs.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
}

impl ParticleFiles {
    /// True for the table form.
    pub fn is_table(&self) -> bool {
        matches!(self, ParticleFiles::PerSet(_))
    }

    /// The distinct files, in key order.
    pub fn paths(&self) -> Vec<&Path> {
        let mut out: Vec<&Path> = Vec::new();
        let all: Vec<&Path> = match self {
            ParticleFiles::One(p) => vec![p.as_path()],
            ParticleFiles::PerSet(m) => m.values().map(PathBuf::as_path).collect(),
        };
        for p in all {
            if !out.contains(&p) {
                out.push(p);
            }
        }
        out
    }

    /// Every relative file name joined to `base_dir` (the scene file's folder).
    pub fn resolve(&mut self, base_dir: &Path) {
        let join = |p: &mut PathBuf| {
            if !p.is_absolute() {
                *p = base_dir.join(&*p);
            }
        };
        match self {
            ParticleFiles::One(p) => join(p),
            ParticleFiles::PerSet(m) => m.values_mut().for_each(join),
        }
    }

    /// The file of every component of `pol`.
    ///
    /// # Errors
    /// Naming `domain.particles.<key>`: a key that is neither `E`, `H` nor a component
    /// of the polarization, a component given by its own key and its field's, and a
    /// component without a file (naming its field key when the whole field is missing).
    pub fn assignment(&self, pol: Polarization) -> Result<FileAssignment> {
        let components = pol.components();
        let map = match self {
            ParticleFiles::One(p) => {
                return Ok(FileAssignment {
                    files: vec![("domain.particles".into(), p.clone())],
                    component_set: components.iter().map(|&c| (c, 0)).collect(),
                })
            }
            ParticleFiles::PerSet(m) => m,
        };
        for key in map.keys() {
            let known = key == "E"
                || key == "H"
                || Component::parse(key).is_some_and(|c| components.contains(&c));
            if !known {
                let reason = match Component::parse(key) {
                    Some(_) => format!(
                        "polarization `{}` carries no {key} (its components: {})",
                        pol.name(),
                        names(&components)
                    ),
                    None => format!(
                        "unknown key: expected E, H or a component of `{}` ({})",
                        pol.name(),
                        names(&components)
                    ),
                };
                return Err(Error::scene(format!("domain.particles.{key}"), reason));
            }
        }
        let mut files: Vec<(String, PathBuf)> = Vec::new();
        let mut component_set = Vec::new();
        for &c in &components {
            let field = field_key(c);
            let file = match (map.get(c.name()), map.get(field)) {
                (Some(_), Some(_)) => {
                    return Err(Error::scene(
                        format!("domain.particles.{}", c.name()),
                        format!(
                            "{} is also on the file of domain.particles.{field}: give one of them",
                            c.name()
                        ),
                    ))
                }
                (Some(f), None) => (format!("domain.particles.{}", c.name()), f),
                (None, Some(f)) => (format!("domain.particles.{field}"), f),
                (None, None) => {
                    let of_field: Vec<Component> = components
                        .iter()
                        .copied()
                        .filter(|k| field_key(*k) == field)
                        .collect();
                    let none_given = of_field.iter().all(|k| !map.contains_key(k.name()));
                    let (key, what) = if none_given {
                        (field, names(&of_field))
                    } else {
                        (c.name(), c.name().to_string())
                    };
                    let per_component = of_field
                        .iter()
                        .map(|k| format!("{} = \"…\"", k.name()))
                        .collect::<Vec<_>>()
                        .join(", ");
                    return Err(Error::scene(
                        format!("domain.particles.{key}"),
                        format!(
                            "missing: no particle file for {what} (give {field} = \"…\" for \
                             every {field} component, or one file per component: \
                             {per_component})"
                        ),
                    ));
                }
            };
            let index = match files.iter().position(|(_, p)| p == file.1) {
                Some(k) => k,
                None => {
                    files.push((file.0, file.1.clone()));
                    files.len() - 1
                }
            };
            component_set.push((c, index));
        }
        Ok(FileAssignment {
            files,
            component_set,
        })
    }
}

/// Whether two component → set maps group the components alike (the set indices may
/// differ).
fn same_grouping(a: &[(Component, usize)], b: &[(Component, usize)]) -> bool {
    let set = |m: &[(Component, usize)], c: Component| m.iter().find(|(k, _)| *k == c).map(|x| x.1);
    a.len() == b.len()
        && a.iter().all(|&(c, _)| {
            a.iter()
                .all(|&(d, _)| (set(a, c) == set(a, d)) == (set(b, c) == set(b, d)))
        })
}

/// The lattice layout of `pol` that groups the components on sets as `component_set`
/// does (1-D E | H: `staggered`; TMz Ez | Hx, Hy: `collocated`; TMz Ez | Hx | Hy:
/// `yee`; one set: `same`), `None` if there is none (e.g. 3-D E | H). `kernel.b =
/// "auto"` takes its b from this layout.
pub fn matching_layout(pol: Polarization, component_set: &[(Component, usize)]) -> Option<Layout> {
    let dim = pol.dim();
    Layout::ALL.into_iter().find(|&l| {
        Arrangement::lattice(l, pol, &vec![1; dim], 1.0, &vec![0.0; dim])
            .is_ok_and(|a| same_grouping(&a.component_set, component_set))
    })
}

/// The particle sets of `scene`'s `domain.particles` (without a generated dual; see
/// [`crate::particles::DualRule`]), with the scene's periodic axes; every file is read
/// with default volume Δx^d and checked against the period cells.
///
/// # Errors
/// As [`ParticleFiles::assignment`]; a file that cannot be read or lies outside a
/// period cell, naming its key and the file.
///
/// # Panics
/// If the scene has no `domain.particles`.
pub fn read_particle_sets(scene: &Scene) -> Result<Arrangement> {
    let files = scene
        .domain
        .particles
        .as_ref()
        .expect("read_particle_sets: a scene with domain.particles");
    let dim = scene.dim();
    let dx = scene.domain.dx;
    let assignment = files.assignment(scene.domain.polarization)?;
    let mut sets = Vec::with_capacity(assignment.files.len());
    for (key, path) in &assignment.files {
        let set = crate::io::read_particles(path, dim, Some(dx.powi(dim as i32)))
            .map_err(|e| Error::scene(key.as_str(), e.to_string()))?;
        super::periodic_checks::check_periodic_particles(scene, &set, path, key)?;
        sets.push(set);
    }
    Ok(Arrangement::from_sets(
        scene.domain.polarization,
        sets,
        assignment.component_set,
        dx,
    )
    .with_periodicity(scene.periodicity()))
}
