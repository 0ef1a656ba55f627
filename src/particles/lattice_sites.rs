//! Lattice particle sets described by their indices: positions computed on demand,
//! never stored.
//!
//! A lattice of `n_0 × n_1 × n_2` sites of one kind (see [`Layout`]) has particle
//! `i = i_0 + n_0 (i_1 + n_1 i_2)` (x fastest, cell order) at
//! `x_a = origin_a + (i_a + s_a) Δx` with `s_a ∈ {0, ½}`, volume `Δx^dim`. A
//! [`LatticeArrangement`] is the [`Arrangement`] of a lattice without its coordinate
//! arrays (24 B per particle in 2-D with the volume); [`LatticeArrangement::into_arrangement`]
//! stores them, bitwise the positions [`LatticeSet::position`] computes.

use super::integer_parts::{ceil_inline, floor_inline};
use super::{Arrangement, Component, Layout, ParticleSet, Periodicity, Polarization};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// Offset of a lattice site in units of Δx: `half[a]` is true when the site sits at
/// `i + ½` along axis `a` (see [`Layout`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Site {
    half: [bool; 3],
}

impl Site {
    const NODE: Site = Site { half: [false; 3] };

    fn new(half: [bool; 3]) -> Self {
        Site { half }
    }

    /// The site of component `c` in `layout` and `dim` dimensions.
    ///
    /// 2-D positions are given for TMz (Ez, Hx, Hy); TEz puts its dual components on
    /// them (Hz where Ez is, Ex where Hx is, Ey where Hy is). 3-D `yee` is Yee's cell:
    /// E on the edges (Ex at (i+½, j, k), Ey at (i, j+½, k), Ez at (i, j, k+½)) and H
    /// on the faces (Hx at (i, j+½, k+½), Hy at (i+½, j, k+½), Hz at (i+½, j+½, k)),
    /// whose (x, y) projection of Ez, Hx, Hy is the 2-D TMz Yee layout.
    fn of(c: Component, layout: Layout, dim: usize) -> Site {
        match (layout, dim) {
            (Layout::Same, _) => Site::NODE,
            (Layout::Staggered, _) => Site::new([!c.is_electric(), false, false]),
            (Layout::Yee, 3) => Site::new(match c {
                Component::Ex => [true, false, false],
                Component::Ey => [false, true, false],
                Component::Ez => [false, false, true],
                Component::Hx => [false, true, true],
                Component::Hy => [true, false, true],
                Component::Hz => [true, true, false],
            }),
            (_, _) => {
                // TMz roles; the dual swaps E and H.
                let tmz = match c {
                    Component::Ez | Component::Hz => 0,
                    Component::Hx | Component::Ex => 1,
                    Component::Hy | Component::Ey => 2,
                };
                match (layout, tmz) {
                    (_, 0) => Site::NODE,
                    (Layout::Collocated, _) => Site::new([true, true, false]),
                    (_, 1) => Site::new([false, true, false]),
                    _ => Site::new([true, false, false]),
                }
            }
        }
    }
}

/// Entries per interior row of the curl term `∂_axis source → target` on a lattice of
/// `layout` in `dim` dimensions with support radius `radius` (in units of Δx): the
/// `source` sites at offsets `d = k + δ` (k integer, δ the half-offsets between the two
/// sites) with `|d| ≤ radius` and `d_axis ≠ 0` (the assembly drops the exact zeros of
/// the other offsets). Rows near a non-periodic face have fewer.
pub fn interior_term_entries(
    layout: Layout,
    dim: usize,
    target: Component,
    source: Component,
    axis: usize,
    radius: f64,
) -> usize {
    let (t, s) = (Site::of(target, layout, dim), Site::of(source, layout, dim));
    let shift: Vec<f64> = (0..dim)
        .map(|a| 0.5 * (f64::from(u8::from(s.half[a])) - f64::from(u8::from(t.half[a]))))
        .collect();
    let reach = radius.ceil() as i64 + 1;
    let r2 = radius * radius * (1.0 + 1e-9);
    let span = (2 * reach + 1) as usize;
    (0..span.pow(dim as u32))
        .filter(|&code| {
            let mut rest = code;
            let mut d2 = 0.0;
            let mut along = 0.0;
            for (a, &delta) in shift.iter().enumerate() {
                let d = (rest % span) as f64 - reach as f64 + delta;
                rest /= span;
                d2 += d * d;
                if a == axis {
                    along = d;
                }
            }
            along != 0.0 && d2 <= r2
        })
        .count()
}

/// One kind of lattice site over the cells: `counts[a]` sites along axis `a` at
/// `origin[a] + (i_a + shift[a]) Δx`, x fastest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeSet {
    dim: usize,
    origin: [f64; 3],
    dx: f64,
    counts: [usize; 3],
    shift: [f64; 3],
}

impl LatticeSet {
    /// The sites of kind `site` over `cells` of size `dx` from `origin`: half-offset
    /// sites `cells[a]` per axis, node sites `cells[a] + 1` (`cells[a]` along a
    /// `periodic` axis, whose end node is the image of the first).
    fn new(site: Site, cells: &[usize], dx: f64, origin: &[f64], periodic: &[bool]) -> Self {
        let dim = cells.len();
        let (mut o, mut counts, mut shift) = ([0.0; 3], [1; 3], [0.0; 3]);
        for a in 0..dim {
            o[a] = origin[a];
            (counts[a], shift[a]) = if site.half[a] {
                (cells[a], 0.5)
            } else if periodic[a] {
                (cells[a], 0.0)
            } else {
                (cells[a] + 1, 0.0)
            };
        }
        LatticeSet {
            dim,
            origin: o,
            dx,
            counts,
            shift,
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.counts[..self.dim].iter().product()
    }

    /// True when the set holds no particle (never, for a validated lattice).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Lattice spacing Δx.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// Sites per axis (1 on the axes beyond `dim`).
    pub fn counts(&self) -> [usize; 3] {
        self.counts
    }

    /// True when the sites sit at `i + ½` along axis `a`.
    pub fn is_half(&self, a: usize) -> bool {
        self.shift[a] != 0.0
    }

    /// Particle volume `Δx^dim` (every particle's).
    pub fn volume(&self) -> f64 {
        self.dx.powi(self.dim as i32)
    }

    /// Coordinate of site index `k` along axis `a`.
    #[inline]
    pub fn coordinate(&self, a: usize, k: usize) -> f64 {
        self.origin[a] + (k as f64 + self.shift[a]) * self.dx
    }

    /// Position of particle `i`, padded with zeros to three entries.
    #[inline]
    pub fn position(&self, i: usize) -> [f64; 3] {
        let mut p = [0.0; 3];
        let mut rest = i;
        for (a, x) in p.iter_mut().enumerate().take(self.dim) {
            *x = self.coordinate(a, rest % self.counts[a]);
            rest /= self.counts[a];
        }
        p
    }

    /// Axis-aligned bounding box `(min, max)` of the sites, padded with zeros.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        (self.position(0), self.position(self.len() - 1))
    }

    /// Lattice origin (the sites sit at `origin + (i + s) Δx`).
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// Calls `f(j, x_j)` for every particle `j` in the box of half-width `radius`
    /// around `p`, widened by 1e-6 Δx per side against rounding (a superset of the
    /// particles within `radius`), in increasing `j`, each once; `x_j` is
    /// [`LatticeSet::position`]`(j)`. The sites are those of the index ranges
    /// [`LatticeSet::box_ranges`] gives.
    pub fn for_each_in_box(&self, p: [f64; 3], radius: f64, mut f: impl FnMut(u32, [f64; 3])) {
        let Some(range) = self.box_ranges(p, radius) else {
            return;
        };
        let [n0, n1, _] = self.counts;
        let mut q = [0.0; 3];
        for k2 in range[2].0..=range[2].1 {
            if self.dim > 2 {
                q[2] = self.coordinate(2, k2);
            }
            for k1 in range[1].0..=range[1].1 {
                if self.dim > 1 {
                    q[1] = self.coordinate(1, k1);
                }
                let row = (k2 * n1 + k1) * n0;
                for k0 in range[0].0..=range[0].1 {
                    q[0] = self.coordinate(0, k0);
                    f((row + k0) as u32, q);
                }
            }
        }
    }

    /// The site indices `(first, last)` per axis (`(0, 0)` beyond `dim`) of the box
    /// [`LatticeSet::for_each_in_box`] visits around `p`; `None` when it holds no site.
    #[inline]
    pub fn box_ranges(&self, p: [f64; 3], radius: f64) -> Option<[(usize, usize); 3]> {
        let mut range = [(0usize, 0usize); 3];
        for (a, r) in range.iter_mut().enumerate().take(self.dim) {
            *r = self.axis_range(a, p[a], radius)?;
        }
        Some(range)
    }

    /// The site indices `(first, last)` along axis `a` of the box of
    /// [`LatticeSet::box_ranges`] around a point with coordinate `x` on that axis;
    /// `None` when it holds no site.
    #[inline]
    pub fn axis_range(&self, a: usize, x: f64, radius: f64) -> Option<(usize, usize)> {
        const SLACK: f64 = 1e-6;
        // A product with 1/Δx instead of a quotient, and the integer parts inline: the
        // box moves by a few rounding units, far inside the slack, so it is still a
        // superset of the particles within `radius` (this runs once per row and term
        // of an assembly).
        let inverse_dx = 1.0 / self.dx;
        let at = |x: f64| (x - self.origin[a]) * inverse_dx - self.shift[a];
        let (lo, hi) = (
            ceil_inline(at(x - radius) - SLACK),
            floor_inline(at(x + radius) + SLACK),
        );
        let last = (self.counts[a] - 1) as f64;
        if hi.is_nan() || lo.is_nan() || hi < 0.0 || lo > last || lo > hi {
            return None;
        }
        Some((lo.max(0.0) as usize, hi.min(last) as usize))
    }

    /// True when `set` holds exactly these sites: the same count and dimension, every
    /// position bitwise [`LatticeSet::position`] and every volume [`LatticeSet::volume`].
    pub fn holds(&self, set: &ParticleSet) -> bool {
        let volume = self.volume();
        set.dim() == self.dim
            && set.len() == self.len()
            && set.volumes().par_iter().all(|&v| v == volume)
            && (0..set.len()).into_par_iter().all(|i| {
                let (p, q) = (set.position(i), self.position(i));
                (0..self.dim).all(|a| p[a].to_bits() == q[a].to_bits())
            })
    }

    /// The positions and volumes stored as a [`ParticleSet`], bitwise
    /// [`LatticeSet::position`].
    pub fn to_particle_set(&self) -> ParticleSet {
        let n = self.len();
        let coords = (0..self.dim)
            .map(|a| {
                let stride: usize = self.counts[..a].iter().product();
                (0..n)
                    .into_par_iter()
                    .with_min_len(1 << 14)
                    .map(|i| self.coordinate(a, (i / stride) % self.counts[a]))
                    .collect()
            })
            .collect();
        ParticleSet::new(coords, vec![self.volume(); n])
    }
}

/// The lattice [`Arrangement`] without coordinate arrays: the sets as [`LatticeSet`]s.
#[derive(Debug, Clone)]
pub struct LatticeArrangement {
    /// Components carried.
    pub polarization: Polarization,
    /// The layout.
    pub layout: Layout,
    /// Spacing Δx.
    pub dx: f64,
    /// Distinct site sets.
    pub sets: Vec<LatticeSet>,
    /// Component → index into `sets`.
    pub component_set: Vec<(Component, usize)>,
    /// Periodic axes.
    pub periodicity: Periodicity,
}

impl LatticeArrangement {
    /// The lattice of [`Arrangement::periodic_lattice`] (the same checks and errors).
    pub fn new(
        layout: Layout,
        polarization: Polarization,
        cells: &[usize],
        dx: f64,
        origin: &[f64],
        periodic: &[bool],
    ) -> Result<Self> {
        let dim = polarization.dim();
        if periodic.len() != cells.len() {
            return Err(Error::arg(
                "periodic",
                format!(
                    "expected {} periodic flags, got {}",
                    cells.len(),
                    periodic.len()
                ),
            ));
        }
        layout.check_dim(dim, "layout")?;
        if cells.len() != dim || origin.len() != dim {
            return Err(Error::arg(
                "cells",
                format!("expected {dim} cell counts and origin coordinates"),
            ));
        }
        if cells.contains(&0) {
            return Err(Error::arg("cells", "every axis needs at least one cell"));
        }
        if !(dx.is_finite() && dx > 0.0) {
            return Err(Error::arg(
                "dx",
                format!("spacing must be positive, got {dx}"),
            ));
        }
        let mut sites: Vec<Site> = Vec::new();
        let mut component_set = Vec::new();
        let components = polarization
            .e_components()
            .iter()
            .chain(polarization.h_components());
        for &c in components {
            let s = Site::of(c, layout, dim);
            let idx = match sites.iter().position(|&t| t == s) {
                Some(k) => k,
                None => {
                    sites.push(s);
                    sites.len() - 1
                }
            };
            component_set.push((c, idx));
        }
        let sets = sites
            .iter()
            .map(|&s| LatticeSet::new(s, cells, dx, origin, periodic))
            .collect();
        let periods: Vec<Option<f64>> = (0..dim)
            .map(|a| periodic[a].then(|| cells[a] as f64 * dx))
            .collect();
        Ok(LatticeArrangement {
            polarization,
            layout,
            dx,
            sets,
            component_set,
            periodicity: Periodicity::new(origin, &periods),
        })
    }

    /// The set index of component `c`.
    ///
    /// # Panics
    /// If the polarization does not carry `c`.
    pub fn set_of(&self, c: Component) -> usize {
        super::arrangement::set_index(&self.component_set, c)
    }

    /// Length of the E field vector (`electric`) or of the H one: the particles of
    /// every E (or H) component's set.
    pub fn field_len(&self, electric: bool) -> usize {
        self.component_set
            .iter()
            .filter(|(c, _)| c.is_electric() == electric)
            .map(|&(_, s)| self.sets[s].len())
            .sum()
    }

    /// Total number of particles over the distinct sets.
    pub fn particle_count(&self) -> usize {
        self.sets.iter().map(LatticeSet::len).sum()
    }

    /// The arrangement with the positions and volumes stored.
    pub fn into_arrangement(self) -> Arrangement {
        Arrangement {
            polarization: self.polarization,
            layout: Some(self.layout),
            dx: self.dx,
            sets: self.sets.iter().map(LatticeSet::to_particle_set).collect(),
            component_set: self.component_set,
            periodicity: self.periodicity,
            file_order: Vec::new(),
            lattice_sites: self.sets,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn computed_positions_are_the_stored_ones_and_the_box_holds_every_neighbour() {
        for (pol, layout, cells) in [
            (Polarization::TMz, Layout::Yee, vec![7, 5]),
            (Polarization::OneD, Layout::Staggered, vec![9]),
            (Polarization::ThreeD, Layout::Yee, vec![4, 3, 5]),
        ] {
            let origin = vec![-0.3; cells.len()];
            let lat = LatticeArrangement::new(
                layout,
                pol,
                &cells,
                0.1,
                &origin,
                &vec![false; cells.len()],
            )
            .unwrap();
            let arr = lat.clone().into_arrangement();
            for (ls, ps) in lat.sets.iter().zip(&arr.sets) {
                assert_eq!(ls.len(), ps.len());
                for i in 0..ls.len() {
                    assert_eq!(ls.position(i), ps.position(i));
                }
                let r = 0.17;
                let p = [0.01, -0.12, 0.05];
                let mut got = Vec::new();
                ls.for_each_in_box(p, r, |j, q| {
                    assert_eq!(q, ps.position(j as usize));
                    got.push(j)
                });
                assert!(got.windows(2).all(|w| w[0] < w[1]));
                for j in 0..ps.len() {
                    let q = ps.position(j);
                    let d2: f64 = (0..ls.dim()).map(|a| (q[a] - p[a]).powi(2)).sum();
                    if d2 < r * r {
                        assert!(got.contains(&(j as u32)), "missing neighbour {j}");
                    }
                }
            }
        }
    }
}
