//! Checks of a particle set read from `domain.particles`: enough particles, all inside
//! the domain box, no two at the same place.

use crate::error::{Error, Result};
use crate::particles::ParticleSet;
use std::path::Path;

/// Two particles closer than this fraction of Δx are coincident.
pub const COINCIDENT_FRACTION: f64 = 1e-6;

/// Refuses a set with fewer than two particles, a particle more than `dx/2` outside
/// `[lo, hi]` (a perturbed lattice may stick out a little), or two particles within
/// [`COINCIDENT_FRACTION`] · `dx` of each other (naming their rows).
pub fn check_file_particles(
    set: &ParticleSet,
    lo: &[f64],
    hi: &[f64],
    dx: f64,
    path: &Path,
) -> Result<()> {
    let key = "domain.particles";
    let file = path.display();
    let n = set.len();
    if n < 2 {
        return Err(Error::scene(
            key,
            format!(
                "{file}: {n} particle(s); SPH derivatives need at least two particles \
                 (with one, the operators are zero and dt_max is infinite)"
            ),
        ));
    }
    let dim = set.dim();
    let slack = 0.5 * dx;
    for i in 0..n {
        let p = set.position(i);
        for a in 0..dim {
            if p[a] < lo[a] - slack || p[a] > hi[a] + slack {
                return Err(Error::scene(
                    key,
                    format!(
                        "{file}: particle {i} at {:?} is outside the domain box [{lo:?}, \
                         {hi:?}] by more than dx/2 (domain.origin, domain.size)",
                        &p[..dim]
                    ),
                ));
            }
        }
    }
    // Coordinates quantized to COINCIDENT_FRACTION · dx, sorted: equal neighbours in
    // the order are coincident particles.
    let q = COINCIDENT_FRACTION * dx;
    let key_of = |i: usize| -> [i64; 3] {
        let p = set.position(i);
        let mut k = [0i64; 3];
        for a in 0..dim {
            k[a] = ((p[a] - lo[a]) / q).round() as i64;
        }
        k
    };
    let mut order: Vec<usize> = Vec::new();
    order
        .try_reserve_exact(n)
        .map_err(|_| Error::scene(key, format!("{file}: out of memory for {n} particles")))?;
    order.extend(0..n);
    order.sort_unstable_by_key(|&i| (key_of(i), i));
    for w in order.windows(2) {
        if key_of(w[0]) == key_of(w[1]) {
            let (i, j) = (w[0].min(w[1]), w[0].max(w[1]));
            return Err(Error::scene(
                key,
                format!(
                    "{file}: particles {i} and {j} coincide (at {:?}; closer than \
                     {COINCIDENT_FRACTION:e} dx): duplicate particles double-count the \
                     volume and make the operators singular",
                    &set.position(i)[..dim]
                ),
            ));
        }
    }
    Ok(())
}
