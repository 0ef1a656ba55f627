//! `[[object]]`: regions of other material in the `[medium]` background.
//!
//! ```toml
//! [[object]]
//! shape = "circle"
//! center = [0.5, 0.5]
//! radius = 0.1
//! eps_r = 4.0
//!
//! [[object]]
//! shape = "halfspace"   # material where (x − point)·normal ≤ 0:
//! point = [1.2, 0.0]    # the normal points OUT of the material
//! normal = [-1.0, 0.0]
//! pec = true
//! ```
//! Shapes and their keys: `circle` {center, radius}, `rectangle` {center, size}
//! (axis-aligned; in 1-D an interval, i.e. a slab), `polygon` {vertices = [[x, y], …],
//! at least 3, simple}, `halfspace` {point, normal}; in 3-D `sphere` {center = [x, y,
//! z], radius}, `box` {center, size = [a, b, c]} (axis-aligned) and `halfspace`
//! {point, normal} with three coordinates each. Circles and polygons need a 2-D scene;
//! circles, rectangles and polygons are refused on 3-D scenes, spheres and boxes on
//! 1-D and 2-D ones.
//!
//! Material keys: `eps_r` (default 1), `mu_r` (1), `sigma` (electric conductivity,
//! S/m, 0), `sigma_m` (magnetic conductivity, Ω/m, 0), or `pec = true` alone.
//!
//! **Later objects override earlier ones**: a point takes the material of the last
//! object that contains it, and the `[medium]` where none does.

use super::Scene;
use crate::error::{Error, Result};
use crate::geometry::{polygon_problem, Point, Shape};
use serde::{Deserialize, Serialize};

/// One `[[object]]` table. Which of the shape keys are required depends on `shape`;
/// a key of another shape is an error (see the module docs).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// `"circle"`, `"rectangle"`, `"polygon"`, `"halfspace"`, or in 3-D `"sphere"`,
    /// `"box"`, `"halfspace"`.
    pub shape: String,
    /// Circle, rectangle, sphere, box: centre (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<Vec<f64>>,
    /// Circle, sphere: radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Rectangle, box: side lengths (m) per axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<Vec<f64>>,
    /// Polygon: vertices `[[x, y], …]` (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<Vec<f64>>>,
    /// Half-space: a point of its boundary (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec<f64>>,
    /// Half-space: the normal pointing out of the material (any non-zero length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<Vec<f64>>,
    /// Relative permittivity (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eps_r: Option<f64>,
    /// Relative permeability (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_r: Option<f64>,
    /// Electric conductivity σ (S/m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// Magnetic conductivity σ_m (Ω/m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_m: Option<f64>,
    /// Perfect electric conductor (E held at 0 inside; no other material key).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pec: Option<bool>,
}

/// The shape keys each shape takes.
const SHAPE_KEYS: [(&str, &[&str]); 6] = [
    ("circle", &["center", "radius"]),
    ("rectangle", &["center", "size"]),
    ("polygon", &["vertices"]),
    ("halfspace", &["point", "normal"]),
    ("sphere", &["center", "radius"]),
    ("box", &["center", "size"]),
];

/// The plane shapes (1-D and 2-D scenes) and the 3-D shape that replaces each on a
/// 3-D scene.
const PLANE_SHAPES: [(&str, &str); 3] = [
    ("circle", "sphere"),
    ("rectangle", "box"),
    ("polygon", "box"),
];

/// The 3-D shapes and the plane shape that replaces each on a 1-D or 2-D scene.
const SOLID_SHAPES: [(&str, &str); 2] = [("sphere", "circle"), ("box", "rectangle")];

impl ObjectSpec {
    /// ε_r (default 1).
    pub fn eps_r(&self) -> f64 {
        self.eps_r.unwrap_or(1.0)
    }

    /// μ_r (default 1).
    pub fn mu_r(&self) -> f64 {
        self.mu_r.unwrap_or(1.0)
    }

    /// σ in S/m (default 0).
    pub fn sigma(&self) -> f64 {
        self.sigma.unwrap_or(0.0)
    }

    /// σ_m in Ω/m (default 0).
    pub fn sigma_m(&self) -> f64 {
        self.sigma_m.unwrap_or(0.0)
    }

    /// Whether the object is a perfect electric conductor.
    pub fn is_pec(&self) -> bool {
        self.pec == Some(true)
    }

    fn present_shape_keys(&self) -> Vec<&'static str> {
        let mut keys = Vec::new();
        for (name, present) in [
            ("center", self.center.is_some()),
            ("radius", self.radius.is_some()),
            ("size", self.size.is_some()),
            ("vertices", self.vertices.is_some()),
            ("point", self.point.is_some()),
            ("normal", self.normal.is_some()),
        ] {
            if present {
                keys.push(name);
            }
        }
        keys
    }

    /// Checks the object's keys and builds its shape for a `dim`-D scene; errors name
    /// `<key>.<field>` (`key` is `object[i]`).
    pub fn shape(&self, dim: usize, key: &str) -> Result<Shape> {
        let err = |field: &str, reason: String| Error::scene(format!("{key}.{field}"), reason);
        let allowed = match SHAPE_KEYS.iter().find(|(n, _)| *n == self.shape) {
            Some((_, k)) => *k,
            None => {
                return Err(err(
                    "shape",
                    format!(
                        "unknown shape `{}` (expected circle, rectangle, polygon or halfspace; \
                         in 3-D sphere, box or halfspace)",
                        self.shape.escape_debug()
                    ),
                ))
            }
        };
        let name = self.shape.as_str();
        if let Some((_, solid)) = PLANE_SHAPES.iter().find(|(n, _)| *n == name) {
            if dim == 3 {
                return Err(err(
                    "shape",
                    format!(
                        "`{name}` is a 2-D shape and this is a 3-D scene (use {solid}; 3-D \
                         scenes take sphere, box and halfspace)"
                    ),
                ));
            }
        }
        if let Some((_, plane)) = SOLID_SHAPES.iter().find(|(n, _)| *n == name) {
            if dim != 3 {
                return Err(err(
                    "shape",
                    format!(
                        "`{name}` is a 3-D shape and this is a {dim}-D scene (use {})",
                        if dim == 1 {
                            "rectangle (an interval) or halfspace"
                        } else {
                            plane
                        }
                    ),
                ));
            }
        }
        for k in self.present_shape_keys() {
            if !allowed.contains(&k) {
                return Err(err(
                    k,
                    format!(
                        "does not belong to shape `{}` (which takes {})",
                        self.shape,
                        allowed.join(", ")
                    ),
                ));
            }
        }
        if dim == 1 && (self.shape == "circle" || self.shape == "polygon") {
            return Err(err(
                "shape",
                format!(
                    "a {} needs a 2-D scene; in 1-D use rectangle (an interval) or halfspace",
                    self.shape
                ),
            ));
        }
        let missing = |field: &str| {
            err(
                field,
                format!(
                    "missing: shape `{}` needs {}",
                    self.shape,
                    allowed.join(", ")
                ),
            )
        };
        let coords = |field: &str, v: &Option<Vec<f64>>| -> Result<Point> {
            let v = v.as_ref().ok_or_else(|| missing(field))?;
            if v.len() != dim {
                return Err(err(
                    field,
                    format!("expected {dim} coordinates, got {}", v.len()),
                ));
            }
            if v.iter().any(|c| !c.is_finite()) {
                return Err(err(field, "every coordinate must be finite".into()));
            }
            Ok([0, 1, 2].map(|a| v.get(a).copied().unwrap_or(0.0)))
        };
        let positive = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(err(
                    field,
                    format!("must be a positive number, got {}", crate::show_number(v)),
                ))
            }
        };
        let shape = match self.shape.as_str() {
            "circle" | "sphere" => {
                let center = coords("center", &self.center)?;
                let radius = self.radius.ok_or_else(|| missing("radius"))?;
                positive("radius", radius)?;
                if dim == 3 {
                    Shape::Sphere { center, radius }
                } else {
                    Shape::Circle {
                        center: [center[0], center[1]],
                        radius,
                    }
                }
            }
            "box" => {
                let center = coords("center", &self.center)?;
                let size = coords("size", &self.size)?;
                for (a, v) in size.iter().enumerate() {
                    positive(&format!("size[{a}]"), *v)?;
                }
                Shape::Cuboid {
                    lo: [0, 1, 2].map(|a| center[a] - size[a] / 2.0),
                    hi: [0, 1, 2].map(|a| center[a] + size[a] / 2.0),
                }
            }
            "rectangle" => {
                let center = coords("center", &self.center)?;
                let size = coords("size", &self.size)?;
                for (a, v) in size.iter().enumerate().take(dim) {
                    positive(&format!("size[{a}]"), *v)?;
                }
                if dim == 1 {
                    Shape::Rectangle {
                        lo: [center[0] - size[0] / 2.0, f64::NEG_INFINITY],
                        hi: [center[0] + size[0] / 2.0, f64::INFINITY],
                    }
                } else {
                    Shape::Rectangle {
                        lo: [0, 1].map(|a| center[a] - size[a] / 2.0),
                        hi: [0, 1].map(|a| center[a] + size[a] / 2.0),
                    }
                }
            }
            "polygon" => {
                let raw = self.vertices.as_ref().ok_or_else(|| missing("vertices"))?;
                let mut vertices = Vec::with_capacity(raw.len());
                for (k, v) in raw.iter().enumerate() {
                    let q = coords(&format!("vertices[{k}]"), &Some(v.clone()))?;
                    vertices.push([q[0], q[1]]);
                }
                if let Some(problem) = polygon_problem(&vertices) {
                    return Err(err("vertices", problem));
                }
                Shape::Polygon { vertices }
            }
            _ => {
                let point = coords("point", &self.point)?;
                let normal = coords("normal", &self.normal)?;
                if normal == [0.0; 3] {
                    return Err(err(
                        "normal",
                        "is the zero vector: give the direction pointing out of the material"
                            .into(),
                    ));
                }
                Shape::half_space(point, normal)
            }
        };
        Ok(shape)
    }

    /// Checks the material keys; errors name `<key>.<field>`.
    pub fn check_material(&self, key: &str) -> Result<()> {
        if self.is_pec() {
            for (field, given) in [
                ("eps_r", self.eps_r.is_some()),
                ("mu_r", self.mu_r.is_some()),
                ("sigma", self.sigma.is_some()),
                ("sigma_m", self.sigma_m.is_some()),
            ] {
                if given {
                    return Err(Error::scene(
                        format!("{key}.{field}"),
                        "is not allowed with pec = true (a perfect conductor has no other \
                         material)",
                    ));
                }
            }
        }
        for (field, v) in [("eps_r", self.eps_r), ("mu_r", self.mu_r)] {
            if let Some(v) = v {
                let k = format!("{key}.{field}");
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::scene(
                        k,
                        format!("must be a positive number, got {}", crate::show_number(v)),
                    ));
                }
                super::limits::check_material(&k, v)?;
            }
        }
        for (field, v) in [("sigma", self.sigma), ("sigma_m", self.sigma_m)] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(Error::scene(
                        format!("{key}.{field}"),
                        format!("must be a finite number ≥ 0, got {}", crate::show_number(v)),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The shapes of the scene's objects, in order (the scene must be validated).
///
/// # Errors
/// The first bad object, naming its key.
pub fn object_shapes(scene: &Scene) -> Result<Vec<Shape>> {
    scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| o.shape(scene.dim(), &format!("object[{i}]")))
        .collect()
}

/// `p` (scene coordinates, 1 to 3 of them) as a point of space (0 for the missing
/// axes).
fn spatial(p: &[f64]) -> Point {
    [0, 1, 2].map(|a| p.get(a).copied().unwrap_or(0.0))
}

/// The index of the last object containing `p`, which owns the point.
pub fn owner_of(shapes: &[Shape], p: Point) -> Option<usize> {
    shapes.iter().rposition(|s| s.contains(p))
}

/// Checks every `[[object]]` and that no source or probe sits in a PEC object (one
/// whose material owns the point; a later non-PEC object over it frees the point).
pub(super) fn validate_objects(scene: &Scene) -> Result<()> {
    for (i, o) in scene.objects.iter().enumerate() {
        o.check_material(&format!("object[{i}]"))?;
    }
    let shapes = object_shapes(scene)?;
    let in_pec = |p: &[f64]| owner_of(&shapes, spatial(p)).filter(|&k| scene.objects[k].is_pec());
    for (kind, positions) in [
        (
            "source",
            // A plane wave's position is only its phase origin.
            scene
                .sources
                .iter()
                .map(|s| (s.kind != super::SourceKind::PlaneWave).then_some(&s.position))
                .collect::<Vec<_>>(),
        ),
        (
            "probe",
            scene.probes.iter().map(|p| Some(&p.position)).collect(),
        ),
    ] {
        for (i, p) in positions.iter().enumerate() {
            let Some(p) = p else { continue };
            if let Some(k) = in_pec(p) {
                return Err(Error::scene(
                    format!("{kind}[{i}].position"),
                    format!(
                        "{p:?} lies inside the PEC object object[{k}], where the field is \
                         held at 0"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Warnings about a valid scene that runs but probably not as meant: an object that
/// lies entirely outside the domain box (`object[2]: lies outside the domain box`).
pub fn scene_warnings(scene: &Scene) -> Vec<String> {
    let Ok(shapes) = object_shapes(scene) else {
        return Vec::new();
    };
    let (lo, hi) = scene.bounds();
    let (lo, hi) = (spatial(&lo), spatial(&hi));
    shapes
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.intersects_box(lo, hi))
        .map(|(i, _)| format!("object[{i}]: lies outside the domain box"))
        .collect()
}
