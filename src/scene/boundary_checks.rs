//! Validation of `[boundary]`, plane-wave sources and `[[dft]]` tables.

use super::{FaceKind, Scene, SourceKind};
use crate::error::{show_number, Error, Result};

/// Checks the faces and PML parameters against the scene's axes and size.
pub fn check_boundary(scene: &Scene) -> Result<()> {
    let dim = scene.dim();
    let b = &scene.boundary;
    let present = [
        ("x", b.x.is_some()),
        ("y", b.y.is_some()),
        ("z", b.z.is_some()),
    ];
    for (name, set) in present {
        let ok = match dim {
            1 => name == "z",
            2 => name != "z",
            _ => true,
        };
        if set && !ok {
            return Err(Error::scene(
                format!("boundary.{name}"),
                format!(
                    "a {dim}-D scene has no {name} axis (its axes: {})",
                    if dim == 1 { "z" } else { "x, y" }
                ),
            ));
        }
    }
    let p = &b.pml;
    let finite_in = |key: &str, v: f64, lo: f64, hi: f64, what: &str| -> Result<()> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(Error::scene(
                format!("boundary.pml.{key}"),
                format!("{} is outside {what}", show_number(v)),
            ))
        }
    };
    finite_in("layers", p.layers, 1.0, 1e6, "[1, 1e6] cells")?;
    finite_in("order", p.order, 0.0, 10.0, "[0, 10]")?;
    finite_in("kappa_max", p.kappa_max, 1.0, 1e3, "[1, 1000]")?;
    finite_in("alpha_max", p.alpha_max, 0.0, 1e6, "[0, 1e6] S/m")?;
    if !(p.reflection > 0.0 && p.reflection < 1.0) {
        return Err(Error::scene(
            "boundary.pml.reflection",
            format!("{} is outside (0, 1)", show_number(p.reflection)),
        ));
    }
    for a in 0..dim {
        let faces = b.faces(dim, a);
        let name = crate::maxwell::axis_name(dim, a);
        let periodic = faces.contains(&FaceKind::Periodic);
        if periodic && faces.contains(&FaceKind::Pml) {
            return Err(Error::scene(
                format!("boundary.{name}"),
                "a periodic axis cannot also carry a pml face",
            ));
        }
        let pml_faces = faces.iter().filter(|k| **k == FaceKind::Pml).count() as f64;
        let thick = p.layers * scene.domain.dx;
        if pml_faces > 0.0 && pml_faces * thick > 0.5 * scene.domain.size[a] {
            return Err(Error::scene(
                "boundary.pml.layers",
                format!(
                    "{} layers of dx = {} m on {} face(s) of the {name} axis cover more than \
                     half of its {} m",
                    show_number(p.layers),
                    show_number(scene.domain.dx),
                    pml_faces,
                    show_number(scene.domain.size[a])
                ),
            ));
        }
    }
    Ok(())
}

/// The interior of the box left free by the PML layers: `(lo, hi)`.
pub fn pml_free_box(scene: &Scene) -> (Vec<f64>, Vec<f64>) {
    let dim = scene.dim();
    let (mut lo, mut hi) = scene.bounds();
    let thick = scene.boundary.pml.layers * scene.domain.dx;
    for a in 0..dim {
        let f = scene.boundary.faces(dim, a);
        if f[0] == FaceKind::Pml {
            lo[a] += thick;
        }
        if f[1] == FaceKind::Pml {
            hi[a] -= thick;
        }
    }
    (lo, hi)
}

/// Whether the total-field box `[lo, hi]` spans the whole of axis `a` (both faces
/// at or inside it) and that axis has no PML face. No operator entry then crosses the
/// box along `a`, and the total field reaches the faces: the wave must be one the
/// faces leave alone (a TEM wave between walls, a wave along a periodic axis).
fn spans_axis(scene: &Scene, a: usize, lo: f64, hi: f64) -> bool {
    let dim = scene.dim();
    let (dom_lo, dom_hi) = scene.bounds();
    let faces = scene.boundary.faces(dim, a);
    !faces.contains(&FaceKind::Pml) && lo <= dom_lo[a] && hi >= dom_hi[a]
}

/// Checks plane-wave sources: reference component, finite angle, a total-field box
/// that on each axis lies inside the domain and clear of the PML layers, or spans the
/// whole axis if it has no PML face.
pub fn check_plane_waves(scene: &Scene) -> Result<()> {
    let dim = scene.dim();
    let pol = scene.domain.polarization;
    let want: &[&str] = match pol {
        crate::particles::Polarization::OneD => &["Ex"],
        crate::particles::Polarization::TMz => &["Ez"],
        crate::particles::Polarization::TEz => &["Hz"],
        crate::particles::Polarization::ThreeD => &["Ez", "Hz"],
    };
    let (free_lo, free_hi) = pml_free_box(scene);
    for (n, s) in scene.sources.iter().enumerate() {
        if s.kind != SourceKind::PlaneWave {
            continue;
        }
        let key = |k: &str| format!("source[{n}].{k}");
        if !want.contains(&s.component.as_str()) {
            return Err(Error::scene(
                key("component"),
                format!(
                    "a {} plane wave is given by its {} amplitude, got `{}`",
                    pol.name(),
                    want.join(" or "),
                    s.component
                ),
            ));
        }
        if !s.angle.is_finite() {
            return Err(Error::scene(key("angle"), "must be finite (degrees)"));
        }
        let Some(bx) = &s.total_field_box else {
            return Err(Error::scene(
                key("total_field_box"),
                "a plane wave needs the total-field box [[min...], [max...]]",
            ));
        };
        if bx.len() != 2
            || bx
                .iter()
                .any(|c| c.len() != dim || c.iter().any(|v| !v.is_finite()))
        {
            return Err(Error::scene(
                key("total_field_box"),
                format!("expected two corners of {dim} finite coordinates"),
            ));
        }
        for a in 0..dim {
            if bx[0][a] >= bx[1][a] {
                return Err(Error::scene(
                    key("total_field_box"),
                    "the first corner must be below the second on every axis",
                ));
            }
            let spans = spans_axis(scene, a, bx[0][a], bx[1][a]);
            if !spans && (bx[0][a] <= free_lo[a] || bx[1][a] >= free_hi[a]) {
                return Err(Error::scene(
                    key("total_field_box"),
                    format!(
                        "the box must lie strictly inside the domain and clear of the PML \
                         layers, or span the whole of an axis without PML: axis {} allows \
                         ({}, {}) m",
                        crate::maxwell::axis_name(dim, a),
                        show_number(free_lo[a]),
                        show_number(free_hi[a])
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Checks `[[dft]]` tables.
pub fn check_dfts(scene: &Scene) -> Result<()> {
    let pol = scene.domain.polarization;
    for (k, d) in scene.dfts.iter().enumerate() {
        if d.frequencies.is_empty() {
            return Err(Error::scene(
                format!("dft[{k}].frequencies"),
                "needs at least one frequency",
            ));
        }
        for (j, f) in d.frequencies.iter().enumerate() {
            if !(f.is_finite() && *f > 0.0) {
                return Err(Error::scene(
                    format!("dft[{k}].frequencies[{j}]"),
                    format!("{} Hz is not a positive frequency", show_number(*f)),
                ));
            }
        }
        for (j, c) in d.components.iter().enumerate() {
            super::component_of(c, pol, &format!("dft[{k}].components[{j}]"))?;
        }
    }
    Ok(())
}
