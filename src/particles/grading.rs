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
//! one (for r = 2: 0.69 Δx to 1.39 Δx, the mean spacing Δx). The volume of every
//! particle is multiplied by the Jacobian x'(ξ) at its own lattice coordinate (the
//! mapped cell's length to second order), so the volumes of a set still sum to the
//! domain's measure up to the map's O(Δx²) quadrature error. Staggered sets (Yee)
//! are mapped by the same x(ξ), so E and H particles stay interleaved.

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

    /// `set` with its coordinates along the axis mapped and its volumes multiplied by
    /// the Jacobian.
    pub fn apply(&self, set: &ParticleSet) -> ParticleSet {
        let mut coords: Vec<Vec<f64>> = (0..set.dim()).map(|a| set.axis(a).to_vec()).collect();
        let mut volumes = set.volumes().to_vec();
        for (x, v) in coords[self.axis].iter_mut().zip(volumes.iter_mut()) {
            let (mapped, jacobian) = self.map(*x);
            *x = mapped;
            *v *= jacobian;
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

    #[test]
    fn volumes_of_a_graded_lattice_sum_to_the_length() {
        // 1-D lattice of 100 cells on [0, 1], particles at cell centres.
        let n = 100;
        let dx = 1.0 / n as f64;
        let set = ParticleSet::new(
            vec![(0..n).map(|i| (i as f64 + 0.5) * dx).collect()],
            vec![dx; n],
        );
        let g = Grading {
            axis: 0,
            lo: 0.0,
            length: 1.0,
            ratio: 2.0,
        };
        let graded = g.apply(&set);
        let total: f64 = graded.volumes().iter().sum();
        // Midpoint rule for ∫ x'(ξ) dξ = 1: error ≤ L Δx² max|x'''| / 24.
        assert!((total - 1.0).abs() < 1e-5, "{total}");
        let x = graded.axis(0);
        assert!(x.windows(2).all(|w| w[1] > w[0]), "monotone");
        // Neighbour gaps scale as r^s: the last gap over the first is r^((n − 2)/n).
        let first = x[1] - x[0];
        let last = x[n - 1] - x[n - 2];
        let expected = 2f64.powf((n - 2) as f64 / n as f64);
        assert!((last / first - expected).abs() < 1e-12, "{}", last / first);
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
        assert_eq!(g.apply(&set), set);
    }
}
