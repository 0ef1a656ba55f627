//! O(N·M) reference neighbour search, for tests and tiny sets.

use super::NeighbourPairs;
use crate::particles::ParticleSet;

/// All pairs with `|x_i − x_j| < radius`, by checking every pair.
pub fn brute_force_pairs(
    target: &ParticleSet,
    source: &ParticleSet,
    radius: f64,
) -> NeighbourPairs {
    let dim = target.dim();
    let mut offsets = vec![0];
    let mut sources = Vec::new();
    for i in 0..target.len() {
        let p = target.position(i);
        for j in 0..source.len() {
            let q = source.position(j);
            let r2: f64 = (0..dim).map(|a| (p[a] - q[a]) * (p[a] - q[a])).sum();
            if r2 < radius * radius {
                sources.push(j as u32);
            }
        }
        offsets.push(sources.len());
    }
    NeighbourPairs { offsets, sources }
}
