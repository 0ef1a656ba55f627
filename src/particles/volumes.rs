//! Particle volumes: the rule a scene chooses, and the 1-D Voronoi cells. The SPH
//! density estimate is a kernel sum over neighbour pairs and lives with the operators
//! ([`crate::operator::sph_volumes`]).

use super::ParticleSet;
use serde::{Deserialize, Serialize};

/// How the volume V_j of every particle is set (scene key `domain.volumes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VolumeRule {
    /// `V_j = Δx^d`, the lattice cell volume, whatever the positions (default).
    #[default]
    Nominal,
    /// The SPH number-density estimate `V_i = 1 / Σ_j W(x_i − x_j, b_V)` over the
    /// particle's own set, j = i included (see [`crate::operator::sph_volumes`]).
    Sph,
    /// The Voronoi (nearest-particle) cell of every particle within its own set, clipped
    /// to the set's extent (see [`voronoi_volumes`]); 1-D only.
    Voronoi,
    /// The weights of a sliding-window quadrature exact for polynomials of degree
    /// 2p − 1, p = `kernel.correction_degree` (see [`super::quadrature_volumes`]); 1-D
    /// only. For p = 1 they are the Voronoi cells.
    Quadrature,
    /// Moment-fitted volumes: the closest to Δx^d that integrate the hat functions of a
    /// coarse grid (spacing 4Δx) and their first moments exactly over the domain box
    /// (see [`super::moment_fitted_volumes`]); any dimension.
    Moments,
    /// As [`VolumeRule::Moments`] with the hat functions alone (no first moments): still
    /// exact for every linear function over the box, and on a lattice the box-clipped
    /// cells already meet every condition, so they stay unchanged; any dimension.
    Hats,
}

impl VolumeRule {
    /// Whether the rule is a moment fit ([`super::moment_fitted_volumes`]), and with the
    /// first moments of the hats (`Some(true)`) or the hats alone (`Some(false)`).
    pub fn moment_fit(self) -> Option<bool> {
        match self {
            VolumeRule::Moments => Some(true),
            VolumeRule::Hats => Some(false),
            _ => None,
        }
    }

    /// Name as written in scenes.
    pub fn name(self) -> &'static str {
        match self {
            VolumeRule::Nominal => "nominal",
            VolumeRule::Sph => "sph",
            VolumeRule::Voronoi => "voronoi",
            VolumeRule::Quadrature => "quadrature",
            VolumeRule::Moments => "moments",
            VolumeRule::Hats => "hats",
        }
    }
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
