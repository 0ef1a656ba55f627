//! Periodic axes of the domain box and the minimum-image convention.

use super::ParticleSet;
use crate::error::{Error, Result};

/// Which axes of the domain are periodic, with the period cell `[origin, origin + L)`.
///
/// Along a periodic axis a particle at x interacts with the nearest image of every
/// other particle: the displacement is reduced to
///
/// ```text
/// d = (x_i − x_j) − L · floor((x_i − x_j)/L + ½)  ∈ [−L/2, L/2)
/// ```
/// (the minimum-image convention; Allen & Tildesley, *Computer Simulation of Liquids*,
/// 2nd ed. (2017), §1.6.3). It is unambiguous for a kernel of support radius R when
/// `L ≥ 2R`: two images of one particle are L apart, so at most one lies within R.
///
/// # Invariants
/// Every period is positive and finite.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Periodicity {
    origin: [f64; 3],
    period: [Option<f64>; 3],
}

impl Periodicity {
    /// No periodic axis (the cut box).
    pub fn none() -> Self {
        Periodicity::default()
    }

    /// Axis `a` periodic with period cell `[origin[a], origin[a] + period[a])` where
    /// `period[a]` is `Some`; entries beyond the slices' length are not periodic.
    ///
    /// # Panics
    /// If a period is not positive and finite, or a periodic origin is not finite.
    pub fn new(origin: &[f64], period: &[Option<f64>]) -> Self {
        let mut p = Periodicity::none();
        for (a, l) in period.iter().enumerate().take(3) {
            if let Some(l) = *l {
                assert!(
                    l.is_finite() && l > 0.0,
                    "periodicity: period {l} on axis {a}"
                );
                let o = origin.get(a).copied().unwrap_or(0.0);
                assert!(o.is_finite(), "periodicity: origin {o} on axis {a}");
                p.origin[a] = o;
                p.period[a] = Some(l);
            }
        }
        p
    }

    /// The period L of axis `a`, `None` if it is not periodic.
    pub fn period(&self, a: usize) -> Option<f64> {
        self.period.get(a).copied().flatten()
    }

    /// The low end of the period cell of axis `a` (0 for a non-periodic axis).
    pub fn origin(&self, a: usize) -> f64 {
        self.origin[a]
    }

    /// Whether axis `a` is periodic.
    pub fn is_periodic(&self, a: usize) -> bool {
        self.period(a).is_some()
    }

    /// Whether any axis is periodic.
    pub fn any(&self) -> bool {
        self.period.iter().any(Option::is_some)
    }

    /// The shortest period, `None` if no axis is periodic, with its axis.
    pub fn shortest(&self) -> Option<(usize, f64)> {
        (0..3)
            .filter_map(|a| self.period(a).map(|l| (a, l)))
            .min_by(|x, y| x.1.total_cmp(&y.1))
    }

    /// Refuses a period shorter than twice the support radius `radius`, where the
    /// minimum image is ambiguous (a particle would see two images of a neighbour,
    /// or itself). The error names `domain.size[a]` and the remedies.
    pub fn check_support(&self, radius: f64) -> Result<()> {
        for a in 0..3 {
            if let Some(l) = self.period(a) {
                if l < 2.0 * radius {
                    return Err(Error::scene(
                        format!("domain.size[{a}]"),
                        format!(
                            "periodic axis {a} of length {l} m is shorter than twice the \
                             kernel support radius {radius} m: the minimum image is \
                             ambiguous (enlarge domain.size[{a}] or reduce kernel.b)"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The component `d` of a displacement along axis `a`, reduced to the minimum
    /// image `[−L/2, L/2)` when the axis is periodic (unchanged otherwise).
    #[inline]
    pub fn reduce(&self, a: usize, d: f64) -> f64 {
        match self.period[a] {
            Some(l) => d - l * (d / l + 0.5).floor(),
            None => d,
        }
    }

    /// The minimum-image displacement `p − q` (first `dim` entries; the rest 0).
    #[inline]
    pub fn displacement(&self, p: [f64; 3], q: [f64; 3], dim: usize) -> [f64; 3] {
        let mut d = [0.0; 3];
        for a in 0..dim {
            d[a] = p[a] - q[a];
        }
        // Tested once: without it the compiler evaluates the reduction's quotient and
        // floor on every axis and pair and then discards them.
        if self.any() {
            for (a, da) in d.iter_mut().enumerate().take(dim) {
                *da = self.reduce(a, *da);
            }
        }
        d
    }

    /// Coordinate `x` of axis `a` mapped into the period cell `[origin, origin + L)`
    /// (unchanged on a non-periodic axis).
    #[inline]
    pub fn wrap(&self, a: usize, x: f64) -> f64 {
        match self.period[a] {
            Some(l) => {
                let o = self.origin[a];
                let w = x - l * ((x - o) / l).floor();
                // Rounding can land exactly on the upper end.
                if w >= o + l {
                    o
                } else {
                    w
                }
            }
            None => x,
        }
    }

    /// Every coordinate of `set` wrapped into the period cell (see [`Self::wrap`]).
    pub fn wrap_set(&self, set: &mut ParticleSet) {
        for a in 0..set.dim() {
            if self.is_periodic(a) {
                for x in set.axis_mut(a) {
                    *x = self.wrap(a, *x);
                }
            }
        }
    }

    /// Whether the ball of `radius` around `p` lies inside the box `[lo, hi]` along
    /// every non-periodic axis ([`super::ball_inside`], with its slack); a
    /// periodic axis has no edge, so along it every row is interior.
    pub fn ball_inside(
        &self,
        p: [f64; 3],
        radius: f64,
        mut lo: [f64; 3],
        mut hi: [f64; 3],
        dim: usize,
    ) -> bool {
        for a in 0..dim {
            if self.is_periodic(a) {
                lo[a] = f64::NEG_INFINITY;
                hi[a] = f64::INFINITY;
            }
        }
        super::ball_inside(p, radius, lo, hi, dim)
    }
}
