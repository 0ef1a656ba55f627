//! The half-spacing lattice an arrangement's particles lie on, when they do: wherever
//! they came from (generated, a particle file, reordered).
//!
//! With `o_a` the smallest coordinate of any particle along axis a and `h = Δx/2`, a
//! set lies on the lattice when every particle sits within 1e-9·h of a point
//! `o + m h` (m integer, its *doubled site*), the doubled sites of the set fill a box
//! `m_a = low_a + 2k`, `k = 0..counts_a − 1`, with each site held by exactly one
//! particle; on a periodic axis the sites form a whole ring of the period. Such sets
//! are the lattice's sites in some order, which is all the
//! closed-form spectrum of the curl pair needs (`crate::stepper::lattice_lambda_max`).
//!
//! A generated lattice ([`LatticeSet`]) numbers particle `i` as site `i` of its box;
//! its grids label particles by that index arithmetic, without reading a position.
//! The labelling only has to be a bijection onto the box: the spectrum's check then
//! proves the operators' structure under it, whatever the positions.

use super::{Arrangement, LatticeSet, ParticleSet};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Largest distance, in units of Δx/2, of a particle from its lattice point.
const SITE_TOLERANCE: f64 = 1e-9;

/// The integer nearest to `q ≥ −½` (`floor(q + ½)`), in inline instructions (`f64::round`
/// is a libm call on baseline x86-64, here once per operator entry).
#[inline]
fn nearest(q: f64) -> i64 {
    (q + 0.5) as i64
}

/// One set of an arrangement as a box of half-spacing lattice sites.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteGrid {
    dim: usize,
    origin: [f64; 3],
    /// `2 / Δx`: a product instead of a division per coordinate (the rounding to the
    /// nearest site does not see the ulp between the two).
    per_half: f64,
    low: [i64; 3],
    counts: [usize; 3],
    /// Particle `i` is site `i` of the box (x fastest), not the site of its position.
    indexed: bool,
    /// The period in doubled sites on a periodic axis (0 on the others): sites and
    /// offsets along it count modulo this.
    ring: [i64; 3],
}

impl SiteGrid {
    /// The grids of every set of `arr` when each set lies on the half-spacing lattice
    /// of `arr.dx` from the smallest coordinates (see the module docs) and every
    /// periodic axis is a whole number of half spacings (at least four) that each set
    /// fills as a ring; `None` otherwise.
    pub fn of_arrangement(arr: &Arrangement) -> Option<Vec<SiteGrid>> {
        let dim = arr.polarization.dim();
        let half = 0.5 * arr.dx;
        if !(half.is_finite() && half > 0.0) || arr.sets.is_empty() {
            return None;
        }
        let mut ring = [0i64; 3];
        for (a, r) in ring.iter_mut().enumerate().take(dim) {
            if let Some(period) = arr.periodicity.period(a) {
                let q = period / half;
                let m = nearest(q.max(0.0));
                if !(q < 1e15 && (q - m as f64).abs() <= SITE_TOLERANCE && m >= 4) {
                    return None;
                }
                *r = m;
            }
        }
        let grids = SiteGrid::unwrapped(arr, dim, half)?;
        // A periodic axis is a whole ring of sites in every set.
        grids
            .into_iter()
            .map(|mut g| {
                g.ring = ring;
                (0..dim)
                    .all(|a| ring[a] == 0 || 2 * g.counts[a] as i64 == ring[a])
                    .then_some(g)
            })
            .collect()
    }

    /// The grids of [`SiteGrid::of_arrangement`] before the periods are set.
    fn unwrapped(arr: &Arrangement, dim: usize, half: f64) -> Option<Vec<SiteGrid>> {
        let generated = arr.lattice_sites.len() == arr.sets.len()
            && arr
                .lattice_sites
                .iter()
                .zip(&arr.sets)
                .all(|(l, s)| l.len() == s.len() && l.dim() == dim);
        if generated {
            return Some(arr.lattice_sites.iter().map(SiteGrid::indexed).collect());
        }
        let mut origin = [0.0; 3];
        for (a, o) in origin.iter_mut().enumerate().take(dim) {
            *o = arr
                .sets
                .iter()
                .map(|s| {
                    (0..s.len())
                        .into_par_iter()
                        .map(|i| s.position(i)[a])
                        .reduce(|| f64::INFINITY, f64::min)
                })
                .fold(f64::INFINITY, f64::min);
            if !o.is_finite() {
                return None;
            }
        }
        arr.sets
            .iter()
            .map(|s| SiteGrid::of_set(s, dim, origin, half))
            .collect()
    }

    /// The sites of a generated lattice set, particle `i` at site `i`.
    fn indexed(set: &LatticeSet) -> SiteGrid {
        let counts = set.counts();
        let mut low = [0; 3];
        for (a, l) in low.iter_mut().enumerate().take(set.dim()) {
            *l = i64::from(set.is_half(a));
        }
        SiteGrid {
            dim: set.dim(),
            origin: [0.0; 3],
            per_half: 2.0 / set.dx(),
            low,
            counts,
            indexed: true,
            ring: [0; 3],
        }
    }

    /// `set` as a box of sites of the lattice `origin + m·half`, if it is one.
    fn of_set(set: &ParticleSet, dim: usize, origin: [f64; 3], half: f64) -> Option<SiteGrid> {
        if set.is_empty() || set.dim() != dim {
            return None;
        }
        let mut grid = SiteGrid {
            dim,
            origin,
            per_half: 1.0 / half,
            low: [0; 3],
            counts: [1; 3],
            indexed: false,
            ring: [0; 3],
        };
        // Per axis: the smallest and largest doubled site, and the parities present.
        type Extent = [(i64, i64, u8); 3];
        let empty: Extent = [(i64::MAX, i64::MIN, 0); 3];
        let extent = (0..set.len())
            .into_par_iter()
            .try_fold(
                || empty,
                |mut e, i| {
                    let m = grid.site_near(set.position(i))?;
                    for a in 0..dim {
                        e[a] = (e[a].0.min(m[a]), e[a].1.max(m[a]), e[a].2 | 1 << (m[a] & 1));
                    }
                    Some(e)
                },
            )
            .try_reduce(
                || empty,
                |mut x, y| {
                    for a in 0..3 {
                        x[a] = (x[a].0.min(y[a].0), x[a].1.max(y[a].1), x[a].2 | y[a].2);
                    }
                    Some(x)
                },
            )?;
        for (a, &(lo, hi, parities)) in extent.iter().enumerate().take(dim) {
            if parities.count_ones() != 1 {
                return None;
            }
            grid.low[a] = lo;
            grid.counts[a] = usize::try_from((hi - lo) / 2 + 1).ok()?;
        }
        let total = grid
            .counts
            .iter()
            .try_fold(1usize, |n, &c| n.checked_mul(c))?;
        if total != set.len() {
            return None;
        }
        // Each site once: a bit per site.
        let seen: Vec<AtomicU64> = (0..total.div_ceil(64)).map(|_| AtomicU64::new(0)).collect();
        let distinct = (0..set.len()).into_par_iter().all(|i| {
            let k = grid.box_index(grid.doubled_site(set.position(i)));
            let bit = 1u64 << (k % 64);
            seen[k / 64].fetch_or(bit, Ordering::Relaxed) & bit == 0
        });
        distinct.then_some(grid)
    }

    /// The doubled site of position `p` (see the module docs), if `p` is within the
    /// tolerance of one.
    #[inline]
    fn site_near(&self, p: [f64; 3]) -> Option<[i64; 3]> {
        let mut m = [0i64; 3];
        for a in 0..self.dim {
            let q = (p[a] - self.origin[a]) * self.per_half;
            if !(q > -0.5 && q < 1e15) {
                return None;
            }
            m[a] = nearest(q);
            if (q - m[a] as f64).abs() > SITE_TOLERANCE {
                return None;
            }
        }
        Some(m)
    }

    /// The doubled site of particle `i` of `set` (the set these grids were made for):
    /// by index arithmetic on a generated lattice, from its position otherwise.
    #[inline]
    pub fn site_of(&self, set: &ParticleSet, i: usize) -> [i64; 3] {
        if self.indexed {
            let mut m = self.low;
            let mut rest = i;
            for (a, x) in m.iter_mut().enumerate().take(self.dim) {
                *x += 2 * (rest % self.counts[a]) as i64;
                rest /= self.counts[a];
            }
            m
        } else {
            self.doubled_site(set.position(i))
        }
    }

    /// The doubled site of a particle of this set at `p` (the nearest one).
    #[inline]
    fn doubled_site(&self, p: [f64; 3]) -> [i64; 3] {
        let mut m = [0i64; 3];
        for a in 0..self.dim {
            m[a] = nearest(((p[a] - self.origin[a]) * self.per_half).max(0.0));
        }
        m
    }

    /// Index of site `m` in the box (x fastest); `m` must be a site of the box.
    #[inline]
    fn box_index(&self, m: [i64; 3]) -> usize {
        let mut k = 0usize;
        for a in (0..self.dim).rev() {
            k = k * self.counts[a] + ((m[a] - self.low[a]) / 2) as usize;
        }
        k
    }

    /// True when the set holds a particle at doubled site `m`.
    #[inline]
    pub fn contains(&self, m: [i64; 3]) -> bool {
        (0..3).all(|a| {
            if a >= self.dim {
                return m[a] == 0;
            }
            let mut k = m[a] - self.low[a];
            if self.ring[a] > 0 {
                k = k.rem_euclid(self.ring[a]);
            }
            k >= 0 && k % 2 == 0 && ((k / 2) as usize) < self.counts[a]
        })
    }

    /// The offset `y − x` between two doubled sites, taken on a periodic axis as the
    /// one of least magnitude (in `(−P/2, P/2]` for the period P).
    #[inline]
    pub fn offset(&self, x: [i64; 3], y: [i64; 3]) -> [i64; 3] {
        let mut d = [y[0] - x[0], y[1] - x[1], y[2] - x[2]];
        for (a, v) in d.iter_mut().enumerate() {
            let p = self.ring[a];
            if p > 0 {
                *v = v.rem_euclid(p);
                if 2 * *v > p {
                    *v -= p;
                }
            }
        }
        d
    }

    /// The period along axis `a` in doubled sites, `None` on a non-periodic axis.
    pub fn ring(&self, a: usize) -> Option<i64> {
        (self.ring[a] > 0).then_some(self.ring[a])
    }

    /// True when particle `i` of the set sits at site `i` of the box (x fastest): a
    /// generated lattice.
    pub fn is_indexed(&self) -> bool {
        self.indexed
    }

    /// Sites per axis (1 beyond the dimension).
    pub fn counts(&self) -> [usize; 3] {
        self.counts
    }

    /// Doubled site of the first site along each axis (0 beyond the dimension).
    pub fn low(&self) -> [i64; 3] {
        self.low
    }

    /// True when the sites along axis `a` sit half a spacing off the lattice's
    /// smallest coordinate (odd doubled sites).
    pub fn is_half(&self, a: usize) -> bool {
        self.low[a] % 2 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::{Layout, Polarization};

    #[test]
    fn a_lattice_is_found_in_any_order_and_a_moved_or_repeated_particle_is_not() {
        let arr = Arrangement::lattice(Layout::Yee, Polarization::TMz, &[4, 3], 0.1, &[1.0, -2.0])
            .unwrap();
        let grids = SiteGrid::of_arrangement(&arr).expect("lattice");
        let ez = &grids[arr.set_of(crate::particles::Component::Ez)];
        assert_eq!(ez.counts(), [5, 4, 1]);
        assert_eq!(ez.low(), [0, 0, 0]);
        let hx = &grids[arr.set_of(crate::particles::Component::Hx)];
        assert_eq!(
            (hx.counts(), hx.is_half(0), hx.is_half(1)),
            ([5, 3, 1], false, true)
        );

        let set = arr.set(crate::particles::Component::Ez);
        let n = set.len();
        let coords_of = |order: &[usize], shift: Option<(usize, f64)>| {
            let mut coords = vec![Vec::new(); 2];
            for &i in order {
                let p = set.position(i);
                for (a, c) in coords.iter_mut().enumerate() {
                    c.push(p[a]);
                }
            }
            if let Some((k, d)) = shift {
                coords[0][k] += d;
            }
            ParticleSet::new(coords, vec![0.01; n])
        };
        let origin = [1.0, -2.0, 0.0];
        let reversed: Vec<usize> = (0..n).rev().collect();
        let g = SiteGrid::of_set(&coords_of(&reversed, None), 2, origin, 0.05).expect("reversed");
        assert_eq!(g.counts(), [5, 4, 1]);
        assert!(
            SiteGrid::of_set(&coords_of(&reversed, Some((3, 1e-6))), 2, origin, 0.05).is_none()
        );
        let mut repeated = reversed.clone();
        repeated[0] = repeated[1];
        assert!(SiteGrid::of_set(&coords_of(&repeated, None), 2, origin, 0.05).is_none());
    }
}
