//! An object of the scene as the sampler sees it: a shape and its material.

use crate::geometry::Shape;
use crate::scene::ObjectSpec;

/// Material constants of one object, relative to ε0 and μ0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// ε_r.
    pub eps_r: f64,
    /// μ_r.
    pub mu_r: f64,
    /// σ (S/m).
    pub sigma: f64,
    /// σ_m (Ω/m).
    pub sigma_m: f64,
    /// Perfect electric conductor.
    pub pec: bool,
}

/// A shape filled with a material.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Where.
    pub shape: Shape,
    /// What.
    pub material: Material,
}

impl Region {
    /// The region of a validated `[[object]]` table of a `dim`-D scene.
    ///
    /// # Panics
    /// If the object is invalid (a validated scene never has one).
    pub fn of(spec: &ObjectSpec, dim: usize, index: usize) -> Region {
        let shape = spec
            .shape(dim, &format!("object[{index}]"))
            .unwrap_or_else(|e| panic!("unvalidated object: {e}"));
        Region {
            shape,
            material: Material {
                eps_r: spec.eps_r(),
                mu_r: spec.mu_r(),
                sigma: spec.sigma(),
                sigma_m: spec.sigma_m(),
                pec: spec.is_pec(),
            },
        }
    }
}
