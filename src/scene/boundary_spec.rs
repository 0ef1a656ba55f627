//! `[boundary]`: what happens at each face of the domain box.
//!
//! ```toml
//! [boundary]
//! x = "pml"            # both faces of the x axis
//! y = ["pec", "pml"]   # low face, high face
//! [boundary.pml]
//! layers = 10
//! ```
//! Axes are named as in the rest of the scene: `z` in 1-D, `x` and `y` in 2-D.

use serde::{Deserialize, Serialize};

/// The condition on one face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaceKind {
    /// The box is simply cut: rows near the face miss neighbours (the behaviour
    /// without a `[boundary]` table).
    #[default]
    None,
    /// Perfect electric conductor: tangential E = 0 on the face.
    Pec,
    /// Perfect magnetic conductor: tangential H = 0 on the face.
    Pmc,
    /// Periodic: neighbours across the face by minimum image (both faces of the axis).
    Periodic,
    /// Convolutional perfectly matched layer inside the face ([`PmlSpec`]).
    Pml,
}

impl FaceKind {
    /// The scene spelling.
    pub fn name(self) -> &'static str {
        match self {
            FaceKind::None => "none",
            FaceKind::Pec => "pec",
            FaceKind::Pmc => "pmc",
            FaceKind::Periodic => "periodic",
            FaceKind::Pml => "pml",
        }
    }
}

/// The faces of one axis: one kind for both, or `[low, high]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AxisFaces {
    /// The same kind on both faces.
    Both(FaceKind),
    /// `[low, high]`.
    Each([FaceKind; 2]),
}

impl Default for AxisFaces {
    fn default() -> Self {
        AxisFaces::Both(FaceKind::None)
    }
}

impl AxisFaces {
    /// `[low, high]`.
    pub fn faces(self) -> [FaceKind; 2] {
        match self {
            AxisFaces::Both(k) => [k, k],
            AxisFaces::Each(k) => k,
        }
    }
}

/// `[boundary]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// Faces normal to x (2-D).
    #[serde(default)]
    pub x: Option<AxisFaces>,
    /// Faces normal to y (2-D).
    #[serde(default)]
    pub y: Option<AxisFaces>,
    /// Faces normal to z (the 1-D axis).
    #[serde(default)]
    pub z: Option<AxisFaces>,
    /// Parameters of every `pml` face.
    #[serde(default)]
    pub pml: PmlSpec,
}

impl BoundarySpec {
    /// `[low, high]` of axis `axis` of a `dim`-D scene (axis 0 is z in 1-D).
    pub fn faces(&self, dim: usize, axis: usize) -> [FaceKind; 2] {
        let spec = match (dim, axis) {
            (1, 0) => self.z,
            (_, 0) => self.x,
            (_, 1) => self.y,
            _ => self.z,
        };
        spec.map(AxisFaces::faces).unwrap_or_default()
    }

    /// Whether axis `axis` is periodic.
    pub fn periodic(&self, dim: usize, axis: usize) -> bool {
        self.faces(dim, axis)[0] == FaceKind::Periodic
    }

    /// Whether any face is a PML.
    pub fn has_pml(&self, dim: usize) -> bool {
        (0..dim).any(|a| self.faces(dim, a).contains(&FaceKind::Pml))
    }
}

/// `[boundary.pml]`: the graded profiles of the convolutional PML (Roden & Gedney,
/// Microw. Opt. Technol. Lett. 27 (2000) 334), at depth ρ ∈ [0, 1] into a layer of
/// thickness d = `layers`·Δx:
///
/// ```text
/// σ(ρ) = σ_max ρ^m,  σ_max = −(m + 1) ln(R₀) / (2 η₀ d)
/// κ(ρ) = 1 + (κ_max − 1) ρ^m
/// α(ρ) = α_max (1 − ρ)
/// ```
/// with m = `order`, R₀ = `reflection` (the normal-incidence reflection of the
/// continuous layer backed by the box edge) and η₀ the vacuum impedance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PmlSpec {
    /// Thickness in cells of Δx (default 10).
    #[serde(default = "default_layers")]
    pub layers: f64,
    /// Grading exponent m (default 3).
    #[serde(default = "default_order")]
    pub order: f64,
    /// Target reflection R₀ of the continuous layer (default 1e-8).
    #[serde(default = "default_reflection")]
    pub reflection: f64,
    /// κ_max (default 1: no real stretching).
    #[serde(default = "one")]
    pub kappa_max: f64,
    /// α_max (S/m, default 0).
    #[serde(default)]
    pub alpha_max: f64,
}

fn default_layers() -> f64 {
    10.0
}

fn default_order() -> f64 {
    3.0
}

fn default_reflection() -> f64 {
    1e-8
}

fn one() -> f64 {
    1.0
}

impl Default for PmlSpec {
    fn default() -> Self {
        PmlSpec {
            layers: default_layers(),
            order: default_order(),
            reflection: default_reflection(),
            kappa_max: 1.0,
            alpha_max: 0.0,
        }
    }
}
