//! Seeded random displacement of particles.

use super::ParticleSet;
use rand::distr::{Distribution, Uniform};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Moves every coordinate of `set` by an independent uniform offset in
/// `[−fraction·dx, +fraction·dx]`, reproducibly from `seed` (ChaCha8).
///
/// Each offset is one draw of rand's `Uniform::new_inclusive(−a, a)`, `a = fraction·dx`,
/// on the ChaCha8 stream seeded by `seed_from_u64(seed)`:
/// ```text
/// u      = f64::from_bits((next_u64 >> 12) | 1.0f64.to_bits()) − 1      ∈ [0, 1)
/// scale  = 2a / (1 − 2⁻⁵²), lowered by one ulp while scale·(1 − 2⁻⁵²) − a > a
/// offset = u·scale − a
/// ```
/// This is the draw rand 0.8's `gen_range(−a..=a)` made, so jittered sets (and the
/// figures and numbers computed on them) are bit for bit those of earlier releases.
/// `random_range(−a..=a)` of rand ≥ 0.9 scales by `2a` instead and differs in the
/// last bits.
///
/// Volumes are left at their nominal values, so the operator pair keeps its
/// volume-weighted skew structure; only the consistency of the gradient degrades.
///
/// # Panics
/// If `fraction·dx` is negative or not finite (scenes and the stress matrix validate
/// `fraction` ∈ [0, 0.5) and `dx` > 0 first).
pub fn jitter(set: &ParticleSet, fraction: f64, dx: f64, seed: u64) -> ParticleSet {
    let mut out = set.clone();
    if fraction == 0.0 {
        return out;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let amp = fraction * dx;
    let offset = Uniform::new_inclusive(-amp, amp).expect("jitter amplitude finite and ≥ 0");
    for a in 0..out.dim() {
        for x in out.axis_mut(a) {
            *x += offset.sample(&mut rng);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The offsets of a 2-D set of three particles, fraction 0.2, dx 0.1, seed 42, as
    /// rand 0.8.8 + rand_chacha 0.3.1 drew them (`gen_range(-0.02..=0.02)`, x then y).
    const RAND_0_8_OFFSETS: [f64; 6] = [
        0.007275847692266857,
        0.01801101630689937,
        -0.00289934388573921,
        0.005094420847893619,
        -0.008456244834352694,
        -0.014001645188387004,
    ];

    #[test]
    fn offsets_are_those_of_rand_0_8() {
        let set = ParticleSet::new(vec![vec![0.0; 3], vec![0.0; 3]], vec![0.01; 3]);
        let moved = jitter(&set, 0.2, 0.1, 42);
        let got: Vec<f64> = moved.axis(0).iter().chain(moved.axis(1)).copied().collect();
        for (g, w) in got.iter().zip(RAND_0_8_OFFSETS) {
            assert_eq!(g.to_bits(), w.to_bits(), "{g:e} vs {w:e}");
        }
    }
}
