//! The SPH number-density estimate of particle volumes, a kernel sum over the
//! neighbour pairs of a set with itself (scene key `domain.volumes = "sph"`).

use crate::kernel::SmoothingKernel;
use crate::neighbours::neighbour_pairs_periodic;
use crate::particles::{ParticleSet, Periodicity};
use rayon::prelude::*;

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
