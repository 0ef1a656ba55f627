//! A perfect conductor's surface resolved by body-fitted particles in TEz: on a ring
//! particle that lies on the PEC boundary, only the tangential part of the in-plane E
//! is held at zero, and the particle's energy weight counts the part of its cell
//! outside the conductor.
//!
//! On the surface E·t = 0, while the normal part E·n (carried by the surface charge)
//! is free. The staircase treatment (both components of every E particle in the
//! conductor held at zero) also holds E·n at zero on the surface and moves the wall by
//! up to a cell. Instead, for each such particle with the unit normal n:
//!
//! ```text
//! P = n nᵀ M / (nᵀ M n) on its (Ex, Ey) entries (M their energy weights),
//! C_EH ← P C_EH,   C_HE ← C_HE P,
//! V ← f V,   f = ((a + Δx/2)² − a²) / (2aΔx) = ½ + Δx/(8a)
//! ```
//! (f: the part of the ring cell `[a − Δx/2, a + Δx/2] × Δθ` outside a circle of radius
//! a; ½ on a straight boundary), applied as ε ← f ε, which scales the same weight
//! `ε V`. H ring particles inside the conductor are held at zero (the fields vanish in
//! a perfect conductor; the tangential H jumps to zero across the surface), so the
//! surface E rows see the outside H only. The pair stays skew-adjoint:
//! [`MaterialMap::apply`](super::MaterialMap::apply).

use super::region::Region;
use crate::geometry::Shape;
use crate::operator::SparseMatrix;
use std::collections::HashMap;

/// The part of a body-fitted ring cell centred on the boundary of `region` that lies
/// outside it (module doc).
pub fn outside_fraction(region: &Region, dx: f64) -> f64 {
    match region.shape {
        Shape::Circle { radius, .. } => 0.5 + dx / (8.0 * radius),
        _ => 0.5,
    }
}

/// One surface position being gathered: the entries of its x and y components (as
/// they are found), the boundary normal there and the outside fraction of its cell.
type PendingParticle = ([Option<usize>; 2], [f64; 2], f64);

/// The in-plane E entries of particles on a PEC surface, gathered per position.
#[derive(Debug, Default)]
pub struct SurfaceEntries {
    /// Per position (coordinate bits).
    by_position: HashMap<[u64; 2], PendingParticle>,
}

/// A particle of the surface: its Ex entry, its Ey entry and the unit normal.
pub type SurfacePair = (usize, usize, [f64; 2]);

impl SurfaceEntries {
    /// Records E entry `entry`, the component along `axis` (0 or 1) of the particle at
    /// `p`, with the boundary's normal `normal` and the outside fraction `fraction`.
    pub fn add(&mut self, p: [f64; 3], axis: usize, entry: usize, normal: [f64; 3], fraction: f64) {
        let slot = self
            .by_position
            .entry([p[0].to_bits(), p[1].to_bits()])
            .or_insert(([None; 2], [normal[0], normal[1]], fraction));
        slot.0[axis] = Some(entry);
    }

    /// The particles with both components, sorted by their Ex entry, with ε of both
    /// entries multiplied by the outside fraction; a lone component (no partner at
    /// the same position) is marked in `pec` instead, held at zero as the staircase
    /// holds it.
    pub fn into_pairs(self, eps_r: &mut [f64], pec: &mut [bool]) -> Vec<SurfacePair> {
        let mut pairs = Vec::new();
        for ([x, y], normal, fraction) in self.by_position.into_values() {
            match (x, y) {
                (Some(ix), Some(iy)) => {
                    let len = normal[0].hypot(normal[1]);
                    pairs.push((ix, iy, [normal[0] / len, normal[1] / len]));
                    eps_r[ix] *= fraction;
                    eps_r[iy] *= fraction;
                }
                (Some(i), None) | (None, Some(i)) => pec[i] = true,
                (None, None) => {}
            }
        }
        pairs.sort_unstable_by_key(|&(ix, _, _)| ix);
        pairs
    }
}

/// The E × E matrix `P` of the module doc for `pairs`, with the energy weights
/// `weights` of the E entries: on each pair's (Ex, Ey) entries the projection onto n
/// that is orthogonal in the weighted inner product,
///
/// ```text
/// P_ab = n_a n_b w_b / (n_x² w_x + n_y² w_y),     a, b ∈ {x, y},
/// ```
/// (range span(n), so E·t = 0 stays; `diag(w) P` symmetric), the identity elsewhere.
pub fn surface_projection(pairs: &[SurfacePair], weights: &[f64]) -> SparseMatrix {
    let e_len = weights.len();
    let mut of_entry = vec![None; e_len];
    for &(ix, iy, n) in pairs {
        of_entry[ix] = Some((ix, iy, n));
        of_entry[iy] = Some((ix, iy, n));
    }
    let mut p = sprs::TriMatI::<f64, u32>::with_capacity((e_len, e_len), e_len + 2 * pairs.len());
    for (i, s) in of_entry.iter().enumerate() {
        match *s {
            None => p.add_triplet(i, i, 1.0),
            Some((ix, iy, n)) => {
                let (wx, wy) = (weights[ix], weights[iy]);
                let norm = n[0] * n[0] * wx + n[1] * n[1] * wy;
                let own = if i == ix { n[0] } else { n[1] };
                p.add_triplet(i, ix, own * n[0] * wx / norm);
                p.add_triplet(i, iy, own * n[1] * wy / norm);
            }
        }
    }
    p.to_csr()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_projection_keeps_the_normal_part_and_is_self_adjoint_in_the_weights() {
        let n = [0.6, 0.8];
        let w = [1.0, 2.0, 1.0, 3.0];
        let p = surface_projection(&[(1, 3, n)], &w);
        let d = crate::operator::sparse_to_dense(&p);
        // Entries 0 and 2 untouched.
        assert_eq!(d[(0, 0)], 1.0);
        assert_eq!(d[(2, 2)], 1.0);
        let apply = |v: [f64; 2]| {
            [
                d[(1, 1)] * v[0] + d[(1, 3)] * v[1],
                d[(3, 1)] * v[0] + d[(3, 3)] * v[1],
            ]
        };
        // The range is span(n): any image has E·t = 0, and n maps to itself.
        for v in [[1.0, 0.0], [0.0, 1.0], [-0.8, 0.6], [0.3, -2.0]] {
            let image = apply(v);
            assert!(
                (-0.8 * image[0] + 0.6 * image[1]).abs() < 1e-15,
                "{image:?}"
            );
        }
        let m = apply(n);
        assert!((m[0] - n[0]).abs() < 1e-15 && (m[1] - n[1]).abs() < 1e-15);
        // diag(w) P is symmetric.
        assert!((w[1] * d[(1, 3)] - w[3] * d[(3, 1)]).abs() < 1e-15);
    }

    #[test]
    fn a_lone_component_is_held_at_zero() {
        let mut s = SurfaceEntries::default();
        s.add([1.0, 0.0, 0.0], 0, 0, [1.0, 0.0, 0.0], 0.5);
        s.add([0.0, 1.0, 0.0], 0, 1, [0.0, 1.0, 0.0], 0.5);
        s.add([0.0, 1.0, 0.0], 1, 2, [0.0, 1.0, 0.0], 0.5);
        let (mut eps, mut pec) = (vec![1.0; 3], vec![false; 3]);
        let pairs = s.into_pairs(&mut eps, &mut pec);
        assert_eq!(pairs, vec![(1, 2, [0.0, 1.0])]);
        assert_eq!(pec, vec![true, false, false]);
        assert_eq!(eps, vec![1.0, 0.5, 0.5]);
    }
}
