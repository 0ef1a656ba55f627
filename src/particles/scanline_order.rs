//! The order in which particles read from a file are stepped: scanlines, as a lattice
//! is generated.
//!
//! The stepper's products run over rows in index order and read the columns of each
//! row; when neighbours in space are far apart in index every row reads from all over
//! the field vectors, and when equal rows are not consecutive no run of rows shares a
//! stencil (`crate::stepper`). A file may list its particles in any order (a mesher's,
//! a random one), so the sets of a `domain.particles` scene are reordered before the
//! assembly and every per-particle output is written back in the file's order
//! ([`Arrangement::given_order`](super::Arrangement::given_order)).
//!
//! The key of a particle at x is, from the slowest axis to the fastest,
//! `(round((x_z − lo_z)/s), round((x_y − lo_y)/s), x_x)`: rows one spacing `s` thick
//! along the slow axes, sorted by the exact coordinate along the first axis inside a
//! row, `lo` the smallest coordinate of the set on each axis. On a set that is a
//! lattice of spacing s this is exactly the generator's order (x fastest), so the
//! stencil runs of a generated lattice come back; on jittered and graded sets it is
//! the lattice order of the nearest rows.
//!
//! A space-filling curve is what the distributed export uses ([`super::morton_order`]):
//! it keeps a process's block compact. For the shared-memory stepper it is the wrong
//! order on lattice-like sets (TMz 800² lattice read from a shuffled file, 188 steps of
//! `sph-op step`: 1.41 ms per step in the generator's order and 1.44 ms in this one,
//! against 5.69 ms in Morton order, whose rows share no relative column offsets, and
//! 30.8 ms shuffled); on a 20 % jittered set the two are within run-to-run noise of
//! each other and of the generator's order.

use super::ParticleSet;

/// The scanline order of `set` with row thickness `spacing` (see the module
/// documentation): `order[k]` is the index of the particle that comes `k`-th, for
/// [`ParticleSet::permuted`]. Ties (the same row and the same first coordinate) keep
/// their input order, so the order is deterministic.
///
/// # Panics
/// If `spacing` is not positive and finite.
pub fn scanline_order(set: &ParticleSet, spacing: f64) -> Vec<usize> {
    assert!(
        spacing.is_finite() && spacing > 0.0,
        "scanline order: spacing {spacing}"
    );
    let dim = set.dim();
    let row = |a: usize| -> Vec<i64> {
        let c = set.axis(a);
        let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
        c.iter()
            .map(|v| ((v - lo) / spacing).round() as i64)
            .collect()
    };
    let slow: Vec<Vec<i64>> = (1..dim).rev().map(row).collect();
    let x = set.axis(0);
    let mut order: Vec<usize> = (0..set.len()).collect();
    order.sort_by(|&i, &j| {
        slow.iter()
            .map(|r| r[i].cmp(&r[j]))
            .find(|o| o.is_ne())
            .unwrap_or_else(|| x[i].total_cmp(&x[j]))
    });
    order
}

/// Whether `order` is `0, 1, 2, …` (the set is already in scanline order).
pub fn is_identity(order: &[usize]) -> bool {
    order.iter().enumerate().all(|(k, &i)| k == i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(points: &[[f64; 2]]) -> ParticleSet {
        ParticleSet::new(
            vec![
                points.iter().map(|p| p[0]).collect(),
                points.iter().map(|p| p[1]).collect(),
            ],
            vec![1.0; points.len()],
        )
    }

    #[test]
    fn a_shuffled_lattice_comes_back_in_generator_order() {
        let mut points = Vec::new();
        for j in 0..7 {
            for i in 0..5 {
                points.push([0.5 + i as f64 * 0.1, -1.0 + j as f64 * 0.1]);
            }
        }
        // A fixed shuffle: index k goes to (k · 11) mod 35.
        let shuffled: Vec<[f64; 2]> = (0..35).map(|k| points[(k * 11) % 35]).collect();
        let s = set(&shuffled);
        let order = scanline_order(&s, 0.1);
        let sorted = s.permuted(&order);
        for (k, p) in points.iter().enumerate() {
            assert_eq!([sorted.axis(0)[k], sorted.axis(1)[k]], *p, "particle {k}");
        }
        assert!(!is_identity(&order));
        assert!(is_identity(&scanline_order(&sorted, 0.1)));
    }

    #[test]
    fn jittered_rows_stay_rows_and_sort_by_x_inside() {
        // Two rows 1 apart, y jittered by up to 0.3, x out of order.
        let s = set(&[[2.0, 1.2], [0.5, 0.1], [1.0, 0.9], [0.0, -0.2], [3.0, 0.0]]);
        let order = scanline_order(&s, 1.0);
        // Rows from lo_y = −0.2: (0.1, 0.0, −0.2) → row 0; (1.2, 0.9) → row 1.
        assert_eq!(order, vec![3, 1, 4, 2, 0]);
    }

    #[test]
    fn one_dimension_sorts_by_x() {
        let s = ParticleSet::new(vec![vec![0.3, -1.0, 0.2, 0.2]], vec![1.0; 4]);
        assert_eq!(scanline_order(&s, 0.1), vec![1, 2, 3, 0]);
    }
}
