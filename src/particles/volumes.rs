//! Particle volumes: nominal lattice volumes or the SPH density estimate.

use super::{ParticleSet, Periodicity};
use crate::kernel::SmoothingKernel;
use crate::neighbours::neighbour_pairs_periodic;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How the volume V_j of every particle is set (scene key `domain.volumes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VolumeRule {
    /// `V_j = Δx^d`, the lattice cell volume, whatever the positions (default).
    #[default]
    Nominal,
    /// The SPH number-density estimate `V_i = 1 / Σ_j W(x_i − x_j, b_V)` over the
    /// particle's own set, j = i included (see [`sph_volumes`]).
    Sph,
    /// The Voronoi (nearest-particle) cell of every particle within its own set, clipped
    /// to the set's extent (see [`voronoi_volumes`]); 1-D only.
    Voronoi,
}

impl VolumeRule {
    /// Name as written in scenes.
    pub fn name(self) -> &'static str {
        match self {
            VolumeRule::Nominal => "nominal",
            VolumeRule::Sph => "sph",
            VolumeRule::Voronoi => "voronoi",
        }
    }
}

/// The set with its volumes replaced by the SPH estimate
///
/// ```text
/// V_i = 1 / Σ_j W(x_i − x_j, b_V),   j over the same set, j = i included,
/// ```
/// the usual SPH choice for irregular particles (Monaghan, *Smoothed particle
/// hydrodynamics*, Rep. Prog. Phys. 68 (2005) 1703, §2.2, with unit mass density:
/// `ρ_i = Σ_j m_j W_ij`, `V_i = m_i/ρ_i`). It makes the zeroth-order condition (7),
/// `Σ_j V_j W(x_i − x_j) = 1`, hold approximately wherever the density is smooth on the
/// scale b_V; at the edge of a set the sum misses the outside part of the kernel and
/// the estimate is larger than the nominal volume (1.2 Δx at the end of a 1-D lattice
/// for the cubic spline at b_V = Δx, where the interior value is exactly Δx).
///
/// `b_v` must be large enough that every particle sees several neighbours (about Δx for
/// the cubic spline); with b_V ≪ Δx only the self term remains and `V_i = 1/W(0)`.
///
/// # Panics
/// If `b_v` is not positive and finite.
pub fn sph_volumes(set: &ParticleSet, kernel: &dyn SmoothingKernel, b_v: f64) -> ParticleSet {
    sph_volumes_periodic(set, kernel, b_v, Periodicity::none())
}

/// [`sph_volumes`] with minimum-image distances `x_i − x_j` along the periodic axes of
/// `periodicity`, so that a periodic set has no edge (every particle of a periodic
/// lattice gets the interior value).
///
/// # Panics
/// If `b_v` is not positive and finite, or a period is shorter than twice the support
/// radius of `b_v` (the minimum image would be ambiguous).
pub fn sph_volumes_periodic(
    set: &ParticleSet,
    kernel: &dyn SmoothingKernel,
    b_v: f64,
    periodicity: Periodicity,
) -> ParticleSet {
    assert!(b_v.is_finite() && b_v > 0.0, "sph volumes: b_V = {b_v}");
    let radius = kernel.support() * b_v;
    if let Some((a, l)) = periodicity.shortest() {
        assert!(
            l >= 2.0 * radius,
            "sph volumes: period {l} of axis {a} below twice the support radius {radius}"
        );
    }
    let dim = set.dim();
    let pairs = neighbour_pairs_periodic(set, set, radius, periodicity);
    let volumes: Vec<f64> = (0..set.len())
        .into_par_iter()
        .map(|i| {
            let p = set.position(i);
            let density: f64 = pairs
                .row(i)
                .iter()
                .map(|&j| {
                    let d = periodicity.displacement(p, set.position(j as usize), dim);
                    let r2: f64 = d[..dim].iter().map(|v| v * v).sum();
                    kernel.value(r2.sqrt(), b_v, dim)
                })
                .sum();
            1.0 / density
        })
        .collect();
    ParticleSet::new((0..dim).map(|a| set.axis(a).to_vec()).collect(), volumes)
}

/// The set with its volumes replaced by the lengths of the 1-D Voronoi cells,
///
/// ```text
/// V_i = (x_(i+1) − x_(i−1)) / 2      (positions sorted; the end cells reach the
///                                    outermost particles' mirror, V = x_1 − x_0),
/// ```
/// the quadrature weights that integrate linear functions exactly away from the ends.
/// They are the weights compatible with the global correction's first-order
/// conditions on both sides (see [`crate::maxwell::correct_curl_global`]).
///
/// # Panics
/// If the set is not one-dimensional or has fewer than two particles.
pub fn voronoi_volumes(set: &ParticleSet) -> ParticleSet {
    assert_eq!(set.dim(), 1, "voronoi volumes: 1-D only");
    let x = set.axis(0);
    let n = x.len();
    assert!(n >= 2, "voronoi volumes: at least two particles");
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut volumes = vec![0.0; n];
    for (r, &i) in order.iter().enumerate() {
        let left = if r == 0 {
            x[order[1]] - x[i]
        } else {
            x[i] - x[order[r - 1]]
        };
        let right = if r + 1 == n {
            x[i] - x[order[n - 2]]
        } else {
            x[order[r + 1]] - x[i]
        };
        volumes[i] = 0.5 * (left + right);
    }
    ParticleSet::new(vec![x.to_vec()], volumes)
}
