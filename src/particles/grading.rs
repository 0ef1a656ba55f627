//! Graded particle sets: a lattice whose spacing changes smoothly (geometrically) along
//! one axis, by a factor `ratio` from the lower face of the domain to the upper one.
//!
//! The lattice coordinate ξ ∈ [lo, lo + L] along the graded axis is mapped to
//!
//! ```text
//! x(ξ) = lo + L (r^s − 1) / (r − 1),     s = (ξ − lo) / L,   r = ratio,
//! x'(ξ) = ln r · r^s / (r − 1),
//! ```
//! so the faces stay in place, the map is smooth and monotone, and the local spacing
//! x'(ξ)·Δx grows from Δx·ln r/(r − 1) at the lower face to r times that at the upper
//! one (for r = 2: 0.69 Δx to 1.39 Δx, the mean spacing Δx). Staggered sets (Yee)
//! are mapped by the same x(ξ), so E and H particles stay interleaved.
//!
//! Volumes: a lattice particle at ξ owns the cell `[a, c] = [ξ − Δx/2, ξ + Δx/2] ∩
//! [lo, lo + L]` along the axis; its volume is multiplied by the mapped cell's length
//! over the cell's own,
//!
//! ```text
//! V ← V · (x(c) − x(a)) / (c − a),
//! ```
//!
//! so every set's volumes still tile the domain exactly, and on a staggered lattice an
//! E particle's volume along the axis is the distance between its two mapped H
//! neighbours (and the other way round). That is what makes the nonuniform Yee pair
//! `(H_{i+½} − H_{i−½}) / (x_{i+½} − x_{i−½})`, `C_HE = −M_H⁻¹ C_EHᵀ M_E`, exact for
//! linear fields in both directions, so that the global correction's compact objective
//! can return it (README, *Graded sets*). The Jacobian x'(ξ) alone (the midpoint rule
//! for the same length) misses it by O(Δx²) and the correction then has to widen the
//! stencil to meet its conditions.

use super::ParticleSet;

/// The geometric grading map of one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grading {
    /// The graded axis.
    pub axis: usize,
    /// Lower face of the domain along the axis (m).
    pub lo: f64,
    /// Length of the domain along the axis (m).
    pub length: f64,
    /// Spacing at the upper face over the spacing at the lower face (> 0; 1: no grading).
    pub ratio: f64,
}

impl Grading {
    /// x(ξ) and x'(ξ) of the lattice coordinate `xi`.
    pub fn map(&self, xi: f64) -> (f64, f64) {
        let r = self.ratio;
        if (r - 1.0).abs() < 1e-12 {
            return (xi, 1.0);
        }
        let s = (xi - self.lo) / self.length;
        let rs = r.powf(s);
        (
            self.lo + self.length * (rs - 1.0) / (r - 1.0),
            r.ln() * rs / (r - 1.0),
        )
    }

    /// `set`, a lattice of spacing `dx`, with its coordinates along the axis mapped and
    /// its volumes multiplied by the mapped length of each particle's cell over the
    /// cell's own (module doc).
    pub fn apply(&self, set: &ParticleSet, dx: f64) -> ParticleSet {
        let mut coords: Vec<Vec<f64>> = (0..set.dim()).map(|a| set.axis(a).to_vec()).collect();
        let mut volumes = set.volumes().to_vec();
        let hi = self.lo + self.length;
        for (x, v) in coords[self.axis].iter_mut().zip(volumes.iter_mut()) {
            let a = (*x - 0.5 * dx).max(self.lo);
            let c = (*x + 0.5 * dx).min(hi);
            if c > a {
                *v *= (self.map(c).0 - self.map(a).0) / (c - a);
            }
            *x = self.map(*x).0;
        }
        ParticleSet::new(coords, volumes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_stay_and_the_spacing_grows_by_the_ratio() {
        let g = Grading {
            axis: 0,
            lo: -0.5,
            length: 2.0,
            ratio: 2.0,
        };
        assert!((g.map(-0.5).0 + 0.5).abs() < 1e-15);
        assert!((g.map(1.5).0 - 1.5).abs() < 1e-14);
        let (d0, d1) = (g.map(-0.5).1, g.map(1.5).1);
        assert!((d1 / d0 - 2.0).abs() < 1e-14);
        assert!((d0 - 2f64.ln()).abs() < 1e-15);
        // x' is the derivative of x.
        for xi in [-0.3, 0.4, 1.2] {
            let h = 1e-6;
            let fd = (g.map(xi + h).0 - g.map(xi - h).0) / (2.0 * h);
            assert!((fd - g.map(xi).1).abs() < 1e-8, "{xi}");
        }
    }

    /// The map of [0, 1] whose spacing doubles from x = 0 to x = 1.
    fn doubling_on_the_unit_interval() -> Grading {
        Grading {
            axis: 0,
            lo: 0.0,
            length: 1.0,
            ratio: 2.0,
        }
    }

    #[test]
    fn volumes_of_a_graded_lattice_sum_to_the_length() {
        // 1-D lattice of 100 cells on [0, 1], particles at cell centres.
        let n = 100;
        let dx = 1.0 / n as f64;
        let set = ParticleSet::new(
            vec![(0..n).map(|i| (i as f64 + 0.5) * dx).collect()],
            vec![dx; n],
        );
        let g = doubling_on_the_unit_interval();
        let graded = g.apply(&set, dx);
        let total: f64 = graded.volumes().iter().sum();
        // The mapped cells tile [0, 1].
        assert!((total - 1.0).abs() < 1e-13, "{total}");
        let x = graded.axis(0);
        assert!(x.windows(2).all(|w| w[1] > w[0]), "monotone");
        // Neighbour gaps scale as r^s: the last gap over the first is r^((n − 2)/n).
        let first = x[1] - x[0];
        let last = x[n - 1] - x[n - 2];
        let expected = 2f64.powf((n - 2) as f64 / n as f64);
        assert!((last / first - expected).abs() < 1e-12, "{}", last / first);
    }

    #[test]
    fn a_volume_is_the_gap_between_the_mapped_neighbours_of_the_other_set() {
        // Staggered 1-D lattice on [0, 1]: nodes at i·Δx (half cells at the faces) and
        // midpoints at (i + ½)·Δx.
        let n = 40;
        let dx = 1.0 / n as f64;
        let nodes = ParticleSet::new(
            vec![(0..=n).map(|i| i as f64 * dx).collect()],
            (0..=n)
                .map(|i| if i == 0 || i == n { 0.5 * dx } else { dx })
                .collect(),
        );
        let mids = ParticleSet::new(
            vec![(0..n).map(|i| (i as f64 + 0.5) * dx).collect()],
            vec![dx; n],
        );
        let g = doubling_on_the_unit_interval();
        let (e, h) = (g.apply(&nodes, dx), g.apply(&mids, dx));
        for i in 1..n {
            let gap = h.axis(0)[i] - h.axis(0)[i - 1];
            assert!((e.volumes()[i] - gap).abs() < 1e-15, "E {i}");
        }
        assert!((e.volumes()[0] - h.axis(0)[0]).abs() < 1e-15, "E face cell");
        for k in 0..n {
            let gap = e.axis(0)[k + 1] - e.axis(0)[k];
            assert!((h.volumes()[k] - gap).abs() < 1e-15, "H {k}");
        }
    }

    #[test]
    fn ratio_one_is_the_identity() {
        let set = ParticleSet::new(vec![vec![0.1, 0.7], vec![0.2, 0.3]], vec![0.5, 0.5]);
        let g = Grading {
            axis: 1,
            lo: 0.0,
            length: 1.0,
            ratio: 1.0,
        };
        assert_eq!(g.apply(&set, 0.5), set);
    }
}
