//! A set of particles: positions per axis and volumes.

use rayon::prelude::*;

/// Particles in `dim` dimensions stored as a structure of arrays.
///
/// # Invariants
/// - `1 ≤ dim ≤ 3`;
/// - every coordinate array and the volume array have the same length;
/// - coordinates and volumes are finite, volumes are positive.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleSet {
    coords: Vec<Vec<f64>>,
    volumes: Vec<f64>,
}

impl ParticleSet {
    /// Builds a set from per-axis coordinate arrays and volumes.
    ///
    /// # Panics
    /// If the invariants above do not hold (callers validate user data first; see
    /// [`crate::io::read_particles`]).
    pub fn new(coords: Vec<Vec<f64>>, volumes: Vec<f64>) -> Self {
        assert!(
            (1..=3).contains(&coords.len()),
            "particle set: dimension {} not in 1..=3",
            coords.len()
        );
        for (a, c) in coords.iter().enumerate() {
            assert_eq!(
                c.len(),
                volumes.len(),
                "particle set: axis {a} has {} coordinates for {} volumes",
                c.len(),
                volumes.len()
            );
        }
        ParticleSet { coords, volumes }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.volumes.len()
    }

    /// True when the set holds no particle.
    pub fn is_empty(&self) -> bool {
        self.volumes.is_empty()
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.coords.len()
    }

    /// Coordinates along axis `a`.
    pub fn axis(&self, a: usize) -> &[f64] {
        &self.coords[a]
    }

    /// Mutable coordinates along axis `a`.
    pub fn axis_mut(&mut self, a: usize) -> &mut [f64] {
        &mut self.coords[a]
    }

    /// Particle volumes V_j.
    pub fn volumes(&self) -> &[f64] {
        &self.volumes
    }

    /// Position of particle `i`, padded with zeros to three entries.
    #[inline]
    pub fn position(&self, i: usize) -> [f64; 3] {
        let mut p = [0.0; 3];
        for (a, c) in self.coords.iter().enumerate() {
            p[a] = c[i];
        }
        p
    }

    /// Axis-aligned bounding box `(min, max)`, padded with zeros. `None` if empty.
    /// The coordinates are scanned in parallel (a minimum does not depend on the
    /// order).
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        if self.is_empty() {
            return None;
        }
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for (a, c) in self.coords.iter().enumerate() {
            (lo[a], hi[a]) = c
                .par_iter()
                .with_min_len(1 << 14)
                .fold(
                    || (f64::INFINITY, f64::NEG_INFINITY),
                    |(l, h), &x| (l.min(x), h.max(x)),
                )
                .reduce(
                    || (f64::INFINITY, f64::NEG_INFINITY),
                    |(l, h), (m, n)| (l.min(m), h.max(n)),
                );
        }
        Some((lo, hi))
    }

    /// Index of the particle nearest to `p` (first `dim` entries used). `None` if empty.
    pub fn nearest(&self, p: [f64; 3]) -> Option<usize> {
        let d = self.dim();
        (0..self.len())
            .map(|i| {
                let q = self.position(i);
                let r2: f64 = (0..d).map(|a| (q[a] - p[a]) * (q[a] - p[a])).sum();
                (r2, i)
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, i)| i)
    }

    /// Reorders the particles by `order` (new index k holds old particle `order[k]`).
    pub fn permuted(&self, order: &[usize]) -> ParticleSet {
        let coords = self
            .coords
            .iter()
            .map(|c| order.iter().map(|&i| c[i]).collect())
            .collect();
        let volumes = order.iter().map(|&i| self.volumes[i]).collect();
        ParticleSet::new(coords, volumes)
    }
}
