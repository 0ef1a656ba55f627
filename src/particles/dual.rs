//! A staggered dual generated from one given particle set: the H particles built from
//! the E particles (scene key `domain.dual`).

use super::{ParticleSet, Periodicity};
use serde::{Deserialize, Serialize};

/// How the H set is generated from the E set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DualRule {
    /// 1-D: the midpoints of consecutive E particles, sorted by position,
    ///
    /// ```text
    /// y_k = (x_(k) + x_(k+1)) / 2,   k = 0 … N − 2      (x_(0) ≤ … ≤ x_(N−1)),
    /// ```
    /// so N E particles give N − 1 H particles and none lies beyond the outermost E
    /// particles: on the lattice nodes `x_i = iΔx`, i = 0 … N − 1, this is the
    /// staggered layout's H set `(i + ½)Δx` (Yee 1966; the 1-D row of
    /// [`super::Layout`]). On a periodic axis of period L the pair that wraps round,
    /// `(x_(N−1), x_(0) + L)`, adds its midpoint (wrapped into the period cell), so N
    /// E particles give N H particles, again as on the periodic lattice.
    Midpoints,
}

impl DualRule {
    /// Name as written in scenes.
    pub fn name(self) -> &'static str {
        match self {
            DualRule::Midpoints => "midpoints",
        }
    }

    /// The dimensions the rule is implemented in.
    pub fn supports_dim(self, dim: usize) -> bool {
        match self {
            DualRule::Midpoints => dim == 1,
        }
    }

    /// Number of dual particles generated from `n` particles (`periodic`: along a
    /// periodic axis).
    pub fn count(self, n: usize, periodic: bool) -> usize {
        match self {
            DualRule::Midpoints if periodic => n,
            DualRule::Midpoints => n.saturating_sub(1),
        }
    }

    /// The dual of `set`, in ascending order of position, every particle with volume
    /// `volume` (the scene's volume rule replaces it afterwards, as on any set).
    ///
    /// # Panics
    /// If the rule does not support the set's dimension ([`Self::supports_dim`]) or the
    /// set has fewer than two particles (callers check both first).
    pub fn generate(self, set: &ParticleSet, periodicity: Periodicity, volume: f64) -> ParticleSet {
        assert!(
            self.supports_dim(set.dim()),
            "dual `{}`: {}-D is not supported",
            self.name(),
            set.dim()
        );
        let mut x = set.axis(0).to_vec();
        assert!(x.len() >= 2, "dual: at least two particles");
        x.sort_by(f64::total_cmp);
        let mut y: Vec<f64> = x.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        if let Some(l) = periodicity.period(0) {
            let last = x[x.len() - 1];
            y.push(periodicity.wrap(0, 0.5 * (last + x[0] + l)));
        }
        let n = y.len();
        ParticleSet::new(vec![y], vec![volume; n])
    }
}
