//! Seeded random displacement of particles.

use super::ParticleSet;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Moves every coordinate of `set` by an independent uniform offset in
/// `[−fraction·dx, +fraction·dx]`, reproducibly from `seed` (ChaCha8).
///
/// Volumes are left at their nominal values, so the operator pair keeps its
/// volume-weighted skew structure; only the consistency of the gradient degrades.
pub fn jitter(set: &ParticleSet, fraction: f64, dx: f64, seed: u64) -> ParticleSet {
    let mut out = set.clone();
    if fraction == 0.0 {
        return out;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let amp = fraction * dx;
    for a in 0..out.dim() {
        for x in out.axis_mut(a) {
            *x += rng.gen_range(-amp..=amp);
        }
    }
    out
}
