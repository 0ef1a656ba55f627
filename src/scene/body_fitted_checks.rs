//! Checks of `domain.body_fitted`: the rings exist only on a generated 2-D Yee
//! lattice, fit in the domain and around the circle's centre.

use super::spec::Scene;
use crate::error::{Error, Result};
use crate::particles::{BodyFitted, Layout, VolumeRule};

/// The rings of `domain.body_fitted` (none without the key), checked: a 2-D scene
/// (`tmz` or `tez`) with `layout = "yee"`, generated (no `domain.particles`), neither
/// jittered nor graded, `"nominal"` volumes, a finite centre of two coordinates, a
/// radius of at least (rings + 2)·dx, and the disc of the rings' cells
/// (radius + (rings + 1)·dx) inside the domain box.
pub fn body_fitted(scene: &Scene) -> Result<Option<BodyFitted>> {
    let Some(spec) = &scene.domain.body_fitted else {
        return Ok(None);
    };
    let key = "domain.body_fitted";
    let d = &scene.domain;
    if scene.dim() != 2 {
        return Err(Error::scene(
            key,
            format!(
                "body-fitted rings are 2-D (polarization \"tmz\" or \"tez\"), not `{}`",
                d.polarization.name()
            ),
        ));
    }
    if d.particles.is_some() {
        return Err(Error::scene(
            key,
            "fits the rings into a generated lattice; particles from a file (domain.particles) are used as given",
        ));
    }
    if scene.layout() != Layout::Yee {
        return Err(Error::scene(
            key,
            format!(
                "the rings replace the Yee sets; layout `{}` is not supported (use layout = \"yee\")",
                scene.layout().name()
            ),
        ));
    }
    if d.jitter > 0.0 {
        return Err(Error::scene(
            key,
            "the rings would be moved off their circles by domain.jitter; use jitter = 0",
        ));
    }
    if d.grading.is_some() {
        return Err(Error::scene(
            key,
            "the rings are set into a uniform lattice; remove domain.grading",
        ));
    }
    if !matches!(
        d.volumes,
        VolumeRule::Nominal | VolumeRule::Moments | VolumeRule::Hats
    ) {
        return Err(Error::scene(
            key,
            format!(
                "ring particles carry their ring-cell volumes; domain.volumes = \"{}\" would replace them (use \"nominal\", or \"moments\" or \"hats\", which refit them to integrate linear functions exactly)",
                d.volumes.name()
            ),
        ));
    }
    if spec.center.len() != 2 || spec.center.iter().any(|c| !c.is_finite()) {
        return Err(Error::scene(
            "domain.body_fitted.center",
            format!("expected 2 finite coordinates, got {:?}", spec.center),
        ));
    }
    let minimum = (spec.rings as f64 + 2.0) * d.dx;
    if !(spec.radius.is_finite() && spec.radius >= minimum) {
        return Err(Error::scene(
            "domain.body_fitted.radius",
            format!(
                "must be at least (rings + 2)·dx = {} m so the innermost ring keeps 1.5 dx \
                 from the centre, got {}",
                crate::show_number(minimum),
                crate::show_number(spec.radius)
            ),
        ));
    }
    let fitted = BodyFitted {
        center: [spec.center[0], spec.center[1]],
        radius: spec.radius,
        rings: spec.rings,
        dx: d.dx,
        e_on_circle: spec.on_circle.map(|f| f == super::spec::FieldOnCircle::E),
    };
    let reach = fitted.outer_radius();
    let (lo, hi) = scene.bounds();
    for a in 0..2 {
        let c = fitted.center[a];
        if c - reach < lo[a] || c + reach > hi[a] {
            return Err(Error::scene(
                key,
                format!(
                    "the rings reach radius + (rings + 1)·dx = {} m from the centre {:?}, \
                     outside the domain [{:?}, {:?}] along axis {a}",
                    crate::show_number(reach),
                    spec.center,
                    lo,
                    hi
                ),
            ));
        }
    }
    Ok(Some(fitted))
}
