//! Semantic checks of a parsed scene; every error names the key path.

use super::limits;
use super::spec::{ReferenceKind, Scene, SmoothingSpec, SourceKind};
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::particles::{Component, Layout, Polarization};
use std::path::Path;

/// Largest number of lattice particles a scene may ask for (about 5 GB of operators
/// with a nearest-neighbour kernel); larger scenes are refused before any allocation.
pub const MAX_PARTICLES: f64 = 5.0e7;

fn positive(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::scene(
            key,
            format!("must be a positive number, got {}", crate::show_number(v)),
        ))
    }
}

impl Scene {
    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.domain.polarization.dim()
    }

    /// The layout, with the per-dimension default. With particles from files: the
    /// lattice layout that groups the components on sets as the files do (E | H for a
    /// generated dual; see [`super::matching_layout`]), else `same`.
    pub fn layout(&self) -> Layout {
        if let Some(files) = &self.domain.particles {
            let pol = self.domain.polarization;
            let grouping = if self.domain.dual.is_some() {
                pol.components()
                    .into_iter()
                    .map(|c| (c, usize::from(!c.is_electric())))
                    .collect()
            } else {
                match files.assignment(pol) {
                    Ok(a) => a.component_set,
                    Err(_) => return Layout::Same,
                }
            };
            return super::matching_layout(pol, &grouping).unwrap_or(Layout::Same);
        }
        self.domain.layout.unwrap_or(if self.dim() == 1 {
            Layout::Staggered
        } else {
            Layout::Yee
        })
    }

    /// Cells per axis, `round(size / dx)`.
    pub fn cells(&self) -> Vec<usize> {
        self.domain
            .size
            .iter()
            .map(|s| (s / self.domain.dx).round() as usize)
            .collect()
    }

    /// Lower corner.
    pub fn origin(&self) -> Vec<f64> {
        self.domain
            .origin
            .clone()
            .unwrap_or_else(|| vec![0.0; self.dim()])
    }

    /// The kernel. An unknown name is an error of `kernel.name`, a bad σ of
    /// `kernel.sigma`.
    pub fn kernel_kind(&self) -> Result<KernelKind> {
        KernelKind::parse(&self.kernel.name, crate::kernel::MAX_SIGMA, "kernel.name")
            .map_err(|e| Error::scene("kernel.name", strip(e)))?;
        KernelKind::parse(&self.kernel.name, self.kernel.sigma, "kernel.sigma")
            .map_err(|e| Error::scene("kernel.sigma", strip(e)))
    }

    /// Lattice bounds `(lo, hi)` per axis.
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let lo = self.origin();
        let hi = lo
            .iter()
            .zip(self.cells())
            .map(|(o, n)| o + n as f64 * self.domain.dx)
            .collect();
        (lo, hi)
    }
}

/// Parses a component name that must belong to `pol`.
pub fn component_of(name: &str, pol: Polarization, key: &str) -> Result<Component> {
    let c = Component::parse(name).ok_or_else(|| {
        Error::scene(
            key,
            format!("unknown component `{name}` (expected Ex, Ey, Ez, Hx, Hy or Hz)"),
        )
    })?;
    let all: Vec<Component> = pol.components();
    if !all.contains(&c) {
        let names: Vec<&str> = all.iter().map(|c| c.name()).collect();
        return Err(Error::scene(
            key,
            format!(
                "component {name} is not part of polarization `{}` (which has {})",
                pol.name(),
                names.join(", ")
            ),
        ));
    }
    Ok(c)
}

fn strip(e: Error) -> String {
    match e {
        Error::InvalidArgument { reason, .. } => reason,
        other => other.to_string(),
    }
}

fn inside(scene: &Scene, p: &[f64], key: &str) -> Result<()> {
    let dim = scene.dim();
    if p.len() != dim {
        return Err(Error::scene(
            key,
            format!("expected {dim} coordinates, got {}", p.len()),
        ));
    }
    let (lo, hi) = scene.bounds();
    for a in 0..dim {
        if !p[a].is_finite() || p[a] < lo[a] || p[a] > hi[a] {
            return Err(Error::scene(
                key,
                format!(
                    "position {:?} is outside the domain [{:?}, {:?}]",
                    p, lo, hi
                ),
            ));
        }
    }
    Ok(())
}

/// The index of the axis named `name` (`x`, `y`, `z`; `z` in 1-D) of the scene; the
/// error names `key` and lists the scene's axes.
fn axis_index(scene: &Scene, name: &str, key: &str) -> Result<usize> {
    let dim = scene.dim();
    let names: Vec<&str> = (0..dim)
        .map(|a| crate::maxwell::axis_name(dim, a))
        .collect();
    names.iter().position(|n| *n == name).ok_or_else(|| {
        Error::scene(
            key,
            format!(
                "`{}` is not an axis of this {dim}-D scene (its axes: {})",
                name.escape_debug(),
                names.join(", ")
            ),
        )
    })
}

/// The grading map of `domain.grading` (none without the key), checked: an axis of the
/// scene, a ratio in [1/8, 8], a generated lattice (not a particle file), not a
/// periodic axis, and volumes that are not fitted to hats or moments.
pub fn grading(scene: &Scene) -> Result<Option<crate::particles::Grading>> {
    let Some(g) = &scene.domain.grading else {
        return Ok(None);
    };
    let axis = axis_index(scene, &g.axis, "domain.grading.axis")?;
    if !(g.ratio.is_finite() && (0.125..=8.0).contains(&g.ratio)) {
        return Err(Error::scene(
            "domain.grading.ratio",
            format!(
                "must be in [0.125, 8] (upper-face spacing over lower-face spacing), got {}",
                crate::show_number(g.ratio)
            ),
        ));
    }
    if scene.domain.particles.is_some() {
        return Err(Error::scene(
            "domain.grading",
            "grades a generated lattice; particles from a file (domain.particles) are used as given",
        ));
    }
    if scene.periodic_axes().get(axis) == Some(&true) {
        return Err(Error::scene(
            "domain.grading",
            format!(
                "axis {} is periodic (boundary): a graded spacing does not repeat across the faces",
                g.axis
            ),
        ));
    }
    if scene.domain.volumes.moment_fit().is_some() {
        return Err(Error::scene(
            "domain.volumes",
            "the hat and moment fits assume a uniform lattice and on a graded one break the \
             nonuniform Yee pair the correction needs; use \"nominal\" (the mapped cells) \
             with domain.grading",
        ));
    }
    let (lo, hi) = scene.bounds();
    Ok(Some(crate::particles::Grading {
        axis,
        lo: lo[axis],
        length: hi[axis] - lo[axis],
        ratio: g.ratio,
    }))
}

/// The axis index of `output.slice`, checked against the scene's axes and box.
pub fn slice_axis(scene: &Scene, slice: &super::spec::SliceSpec) -> Result<usize> {
    let axis = axis_index(scene, &slice.axis, "output.slice.axis")?;
    let (lo, hi) = scene.bounds();
    let x = slice.position;
    if !(x.is_finite() && x >= lo[axis] && x <= hi[axis]) {
        return Err(Error::scene(
            "output.slice.position",
            format!(
                "{} m is outside the domain along {} ([{}, {}] m): the slice would hold no \
                 particle",
                crate::show_number(x),
                slice.axis,
                lo[axis],
                hi[axis]
            ),
        ));
    }
    Ok(axis)
}

/// A scene name becomes the default output folder `out/<name>`: it must be a plain
/// file name (no separator, not `.` or `..`, not empty, no control characters).
fn check_name(name: &str) -> Result<()> {
    let bad = name.is_empty()
        || name == "."
        || name == ".."
        || name.len() > 200
        || name
            .chars()
            .any(|c| c == '/' || c == '\\' || c.is_control());
    if bad {
        return Err(Error::scene(
            "name",
            format!(
                "`{}` is not a plain file name (it names the output folder out/<name>: no \
                 `/` or `\\`, not `.` or `..`, not empty, at most 200 bytes)",
                name.escape_debug()
            ),
        ));
    }
    Ok(())
}

/// Checks the scene and resolves file references relative to `base_dir`.
pub fn validate(scene: &mut Scene, base_dir: &Path) -> Result<()> {
    let dim = scene.dim();
    let pol = scene.domain.polarization;
    check_name(&scene.name)?;
    super::boundary_checks::check_boundary(scene)?;
    super::periodic_checks::check_periodic_faces(scene)?;
    let d = &scene.domain;
    positive("domain.dx", d.dx)?;
    limits::check_dx(d.dx)?;
    if d.size.len() != dim {
        return Err(Error::scene(
            "domain.size",
            format!(
                "polarization `{}` is {dim}-D: expected {dim} lengths, got {}",
                pol.name(),
                d.size.len()
            ),
        ));
    }
    for (a, s) in d.size.iter().enumerate() {
        positive(&format!("domain.size[{a}]"), *s)?;
        if s / d.dx < 2.0 {
            return Err(Error::scene(
                format!("domain.size[{a}]"),
                format!("{s} m is less than two cells of dx = {} m", d.dx),
            ));
        }
    }
    let count: f64 = d.size.iter().map(|s| s / d.dx + 1.0).product();
    if count > MAX_PARTICLES {
        return Err(Error::scene(
            "domain.size",
            format!("{count:.3e} particles per component exceed the limit of {MAX_PARTICLES:.0e}"),
        ));
    }
    if let Some(o) = &d.origin {
        if o.len() != dim || o.iter().any(|v| !v.is_finite()) {
            return Err(Error::scene(
                "domain.origin",
                format!("expected {dim} finite coordinates"),
            ));
        }
        limits::check_origin(o, d.dx)?;
    }
    if !(0.0..0.5).contains(&d.jitter) {
        return Err(Error::scene(
            "domain.jitter",
            format!("must be in [0, 0.5) (fraction of dx), got {}", d.jitter),
        ));
    }
    if d.grading.is_some() {
        grading(scene)?;
    }
    if d.body_fitted.is_some() {
        super::body_fitted_checks::body_fitted(scene)?;
    }
    positive("domain.volume_b", d.volume_b)?;
    crate::kernel::check_b_over_dx(d.volume_b)
        .map_err(|reason| Error::scene("domain.volume_b", reason))?;
    super::particle_checks::check_particle_files(scene, base_dir)?;
    scene
        .layout()
        .check_dim(dim, "domain.layout")
        .map_err(|e| Error::scene("domain.layout", strip(e)))?;

    scene.kernel_kind()?;
    if let SmoothingSpec::Ratio(r) = scene.kernel.b {
        crate::kernel::check_b_over_dx(r)
            .map_err(|reason| Error::scene("kernel.b", format!("{reason}; or use \"auto\"")))?;
    }
    if !(0.0..1.0).contains(&scene.kernel.drop_tolerance) {
        return Err(Error::scene(
            "kernel.drop_tolerance",
            format!("must be in [0, 1), got {}", scene.kernel.drop_tolerance),
        ));
    }
    positive("medium.eps_r", scene.medium.eps_r)?;
    positive("medium.mu_r", scene.medium.mu_r)?;
    limits::check_material("medium.eps_r", scene.medium.eps_r)?;
    limits::check_material("medium.mu_r", scene.medium.mu_r)?;

    let t = &scene.time;
    match (t.steps, t.duration) {
        (Some(_), Some(_)) => {
            return Err(Error::scene(
                "time",
                "give either `steps` or `duration`, not both",
            ))
        }
        (None, None) => return Err(Error::scene("time", "missing `steps` or `duration`")),
        (None, Some(dur)) => positive("time.duration", dur)?,
        (Some(0), None) => {
            return Err(Error::scene(
                "time.steps",
                "must be at least 1 (a run of 0 steps computes nothing)",
            ))
        }
        // TOML integers are 64-bit signed (TOML 1.0); the toml crate also reads larger
        // u64 values, which no scene can mean.
        (Some(n), None) if n as u128 > i64::MAX as u128 => {
            return Err(Error::scene(
                "time.steps",
                format!("{n} is above the largest TOML integer, 2^63 − 1"),
            ))
        }
        (Some(_), None) => {}
    }
    positive("time.courant", t.courant)?;
    if t.courant >= 1.0 && !t.allow_unstable && t.dt.is_none() {
        return Err(Error::scene(
            "time.courant",
            format!(
                "{} is at or above the stability limit (must be < 1; set \
                 time.allow_unstable = true to run anyway)",
                t.courant
            ),
        ));
    }
    if let Some(dt) = t.dt {
        positive("time.dt", dt)?;
    }

    for k in 0..scene.sources.len() {
        let key = format!("source[{k}]");
        let c = component_of(
            &scene.sources[k].component,
            pol,
            &format!("{key}.component"),
        )?;
        let _ = c;
        let pos = scene.sources[k].position.clone();
        inside(scene, &pos, &format!("{key}.position"))?;
        let s = &mut scene.sources[k];
        s.profile.validate(&format!("{key}.profile"))?;
        // File errors of a tabulated profile name the file; in a scene they also name
        // the key that points at it.
        s.profile
            .resolve(base_dir, &format!("{key}.profile"))
            .map_err(|e| match e {
                Error::Io { .. } | Error::BadFile { .. } => {
                    Error::scene(format!("{key}.profile.file"), e.to_string())
                }
                other => other,
            })?;
        if s.kind == SourceKind::Region {
            if let Some(r) = s.radius_min {
                positive(&format!("{key}.radius_min"), r)?;
            }
            if let Some(r) = s.radius_max {
                positive(&format!("{key}.radius_max"), r)?;
            }
            if !s.amplitude.is_finite() {
                return Err(Error::scene(format!("{key}.amplitude"), "must be finite"));
            }
        }
    }
    for (k, p) in scene.probes.iter().enumerate() {
        component_of(&p.component, pol, &format!("probe[{k}].component"))?;
        inside(scene, &p.position, &format!("probe[{k}].position"))?;
    }
    for (k, c) in scene.output.components.iter().enumerate() {
        component_of(c, pol, &format!("output.components[{k}]"))?;
    }
    if scene.output.format.is_empty() {
        return Err(Error::scene(
            "output.format",
            format!(
                "lists no format; give at least one of {}",
                super::spec::SNAPSHOT_FORMATS.join(", ")
            ),
        ));
    }
    for (k, f) in scene.output.format.iter().enumerate() {
        if !super::spec::SNAPSHOT_FORMATS.contains(&f.as_str()) {
            return Err(Error::scene(
                format!("output.format[{k}]"),
                format!(
                    "unknown format `{}` (expected {})",
                    f.escape_debug(),
                    super::spec::SNAPSHOT_FORMATS.join(" or ")
                ),
            ));
        }
    }
    if scene.output.probe_every == Some(0) {
        return Err(Error::scene("output.probe_every", "must be at least 1"));
    }
    if let Some(slice) = &scene.output.slice {
        slice_axis(scene, slice)?;
    }
    super::boundary_checks::check_plane_waves(scene)?;
    super::boundary_checks::check_dfts(scene)?;
    if let Some(init) = &scene.initial {
        if dim != 1 {
            return Err(Error::scene(
                "initial",
                "a travelling pulse is only available in 1-D scenes",
            ));
        }
        positive("initial.width", init.width)?;
        if init.direction != 1.0 && init.direction != -1.0 {
            return Err(Error::scene("initial.direction", "must be 1 or -1"));
        }
        let (lo, hi) = scene.bounds();
        if !(init.center >= lo[0] && init.center <= hi[0]) {
            return Err(Error::scene(
                "initial.center",
                format!(
                    "{} is outside the domain [{}, {}]",
                    init.center, lo[0], hi[0]
                ),
            ));
        }
    }
    if let Some(r) = &scene.reference {
        if let Some(c) = &r.component {
            if c != "E" && c != "H" {
                component_of(c, pol, "reference.component")?;
            }
        }
        if !(r.min_radius.is_finite() && r.min_radius >= 0.0) {
            return Err(Error::scene("reference.min_radius", "must be ≥ 0"));
        }
        if let Some(m) = r.max_radius {
            if !(m.is_finite() && m > 0.0) {
                return Err(Error::scene(
                    "reference.max_radius",
                    format!("must be a positive number, got {m}"),
                ));
            }
            if m <= r.min_radius {
                return Err(Error::scene(
                    "reference.max_radius",
                    format!(
                        "{m} is not above reference.min_radius = {}: no particle would be \
                         compared",
                        r.min_radius
                    ),
                ));
            }
        }
        let first = scene.sources.first();
        let need = |ok: bool, what: &str| -> Result<()> {
            if ok {
                Ok(())
            } else {
                Err(Error::scene("reference.kind", what.to_string()))
            }
        };
        match r.kind {
            ReferenceKind::HardSource1d => need(
                dim == 1 && first.is_some_and(|s| s.kind == SourceKind::Hard),
                "hard_source_1d needs a 1-D scene whose first source is of type \"hard\"",
            )?,
            ReferenceKind::Pulse1d => {
                need(scene.initial.is_some(), "pulse_1d needs an [initial] pulse")?
            }
            ReferenceKind::LineCurrent => need(
                dim == 2 && first.is_some_and(|s| s.kind == SourceKind::Current),
                "line_current needs a 2-D scene whose first source is of type \"current\"",
            )?,
            ReferenceKind::RegionFormula => need(
                first.is_some_and(|s| s.kind == SourceKind::Region),
                "region_formula needs a first source of type \"region\"",
            )?,
            ReferenceKind::Dipole => need(
                dim == 3 && first.is_some_and(|s| s.kind == SourceKind::Current),
                "dipole needs a 3-D scene whose first source is of type \"current\"",
            )?,
            ReferenceKind::MieCylinder => need(
                dim == 2
                    && first.is_some_and(|s| s.kind == SourceKind::PlaneWave)
                    && scene.objects.first().is_some_and(|o| o.shape == "circle")
                    && !scene.dfts.is_empty(),
                "mie_cylinder needs a 2-D scene with a first source of type \"plane_wave\", a \
                 first [[object]] of shape \"circle\" and a [[dft]] table",
            )?,
        }
    }
    super::object_spec::validate_objects(scene)?;
    Ok(())
}
