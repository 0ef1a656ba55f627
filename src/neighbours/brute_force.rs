//! O(N·M) reference neighbour search, for tests and tiny sets.

use super::NeighbourPairs;
use crate::particles::{ParticleSet, Periodicity};

/// All pairs with `|x_i − x_j| < radius`, by checking every pair.
pub fn brute_force_pairs(
    target: &ParticleSet,
    source: &ParticleSet,
    radius: f64,
) -> NeighbourPairs {
    brute_force_pairs_periodic(target, source, radius, Periodicity::none())
}

/// [`brute_force_pairs`] with minimum-image distances along the periodic axes.
pub fn brute_force_pairs_periodic(
    target: &ParticleSet,
    source: &ParticleSet,
    radius: f64,
    periodicity: Periodicity,
) -> NeighbourPairs {
    let dim = target.dim();
    let mut offsets = vec![0];
    let mut sources = Vec::new();
    for i in 0..target.len() {
        let p = target.position(i);
        for j in 0..source.len() {
            let q = source.position(j);
            let d = periodicity.displacement(p, q, dim);
            let r2: f64 = d[..dim].iter().map(|v| v * v).sum();
            if r2 < radius * radius {
                sources.push(j as u32);
            }
        }
        offsets.push(sources.len());
    }
    NeighbourPairs { offsets, sources }
}
