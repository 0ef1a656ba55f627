//! Uniform cell list built by counting sort, with optional periodic axes.

use crate::particles::{ParticleSet, Periodicity};

/// Source particles binned into cells of side > the search radius, so that all
/// neighbours of a point within the radius lie in the 3^d cells around it.
///
/// Along a periodic axis of period L the cells tile the period cell
/// `[origin, origin + L)` exactly (`n = floor(L / side)` cells of width L/n) and the
/// cell index wraps, so the cells around a point near one face include those at the
/// other face; with fewer than three cells along the axis all of them are visited
/// (each once).
///
/// # Invariants
/// - `order[start[c]..start[c+1]]` are the source indices in cell `c`, ascending;
/// - `cell[a] > radius` passed to [`CellList::new`] (see `CELL_MARGIN`).
#[derive(Debug, Clone)]
pub struct CellList {
    dim: usize,
    origin: [f64; 3],
    cell: [f64; 3],
    counts: [usize; 3],
    periodicity: Periodicity,
    start: Vec<usize>,
    order: Vec<u32>,
}

/// Upper bound on cells per source particle before the cell size is enlarged; keeps
/// memory bounded when the radius is tiny compared with the extent of the set.
const MAX_CELLS_PER_PARTICLE: usize = 4;

/// Relative margin of the cell side over the radius. Cell indices are computed in
/// rounded arithmetic, with an absolute error of a few ulps of the index; with cells
/// exactly one radius wide, a pair at a distance just below the radius can land two
/// cells apart and be missed. A margin δ is safe for indices below δ / (2 ε) ≈ 2·10¹⁰,
/// more than `MAX_CELLS_PER_PARTICLE · u32::MAX`.
const CELL_MARGIN: f64 = 1e-5;

impl CellList {
    /// Bins `source` into cells of side `radius · (1 + CELL_MARGIN)` (or larger, see
    /// `MAX_CELLS_PER_PARTICLE`).
    ///
    /// # Panics
    /// If `radius` is not positive and finite, or the set has more than `u32::MAX`
    /// particles.
    pub fn new(source: &ParticleSet, radius: f64) -> Self {
        Self::periodic(source, radius, Periodicity::none())
    }

    /// [`CellList::new`] with the periodic axes of `periodicity` (source coordinates
    /// along them are wrapped into the period cell before binning).
    ///
    /// # Panics
    /// As [`CellList::new`].
    pub fn periodic(source: &ParticleSet, radius: f64, periodicity: Periodicity) -> Self {
        assert!(
            radius.is_finite() && radius > 0.0,
            "cell list: radius {radius}"
        );
        assert!(
            source.len() <= u32::MAX as usize,
            "cell list: too many particles"
        );
        let dim = source.dim();
        let (mut lo, hi) = source.bounds().unwrap_or(([0.0; 3], [0.0; 3]));
        for (a, l) in lo.iter_mut().enumerate().take(dim) {
            if periodicity.is_periodic(a) {
                *l = periodicity.origin(a);
            }
        }
        let mut side = radius * (1.0 + CELL_MARGIN);
        let mut cell = [side; 3];
        let mut counts = [1usize; 3];
        loop {
            let mut total = 1usize;
            for a in 0..dim {
                counts[a] = match periodicity.period(a) {
                    Some(l) => ((l / side).floor() as usize).max(1),
                    // `as` saturates; the saturating add keeps a huge extent/radius
                    // ratio from wrapping to zero cells.
                    None => (((hi[a] - lo[a]) / side).floor() as usize).saturating_add(1),
                };
                cell[a] = match periodicity.period(a) {
                    Some(l) => l / counts[a] as f64,
                    None => side,
                };
                total = total.saturating_mul(counts[a]);
            }
            if total <= MAX_CELLS_PER_PARTICLE * source.len().max(1) {
                break;
            }
            side *= 2.0;
        }
        let ncells: usize = counts[..dim].iter().product();
        let cell_of: Vec<usize> = (0..source.len())
            .map(|j| {
                let p = source.position(j);
                let mut c = 0usize;
                for a in (0..dim).rev() {
                    let x = periodicity.wrap(a, p[a]);
                    let k = (((x - lo[a]) / cell[a]).floor() as usize).min(counts[a] - 1);
                    c = c * counts[a] + k;
                }
                c
            })
            .collect();
        let mut start = vec![0usize; ncells + 1];
        for &c in &cell_of {
            start[c + 1] += 1;
        }
        for c in 0..ncells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; source.len()];
        for (j, &c) in cell_of.iter().enumerate() {
            order[fill[c]] = j as u32;
            fill[c] += 1;
        }
        CellList {
            dim,
            origin: lo,
            cell,
            counts,
            periodicity,
            start,
            order,
        }
    }

    /// Calls `f(j)` for every source particle `j` in the cells that can hold a
    /// neighbour of `p` within the radius (a superset of the true neighbours; along a
    /// periodic axis, of the minimum-image neighbours), each at most once.
    pub fn for_each_candidate(&self, p: [f64; 3], mut f: impl FnMut(u32)) {
        // Per axis up to two contiguous cell ranges (two when the range wraps).
        let mut ranges = [[(0usize, 0usize); 2]; 3];
        let mut nranges = [1usize; 3];
        for a in 0..self.dim {
            let n = self.counts[a];
            if self.periodicity.is_periodic(a) {
                let x = self.periodicity.wrap(a, p[a]);
                let k = ((x - self.origin[a]) / self.cell[a]).floor();
                if k.is_nan() {
                    return;
                }
                let k = (k.max(0.0) as usize).min(n - 1);
                if n < 3 {
                    ranges[a][0] = (0, n - 1);
                } else if k == 0 {
                    ranges[a] = [(0, 1), (n - 1, n - 1)];
                    nranges[a] = 2;
                } else if k == n - 1 {
                    ranges[a] = [(n - 2, n - 1), (0, 0)];
                    nranges[a] = 2;
                } else {
                    ranges[a][0] = (k - 1, k + 1);
                }
            } else {
                let k = ((p[a] - self.origin[a]) / self.cell[a]).floor();
                let nf = n as f64;
                if k < -1.0 || k > nf || k.is_nan() {
                    return;
                }
                ranges[a][0] = (
                    (k - 1.0).max(0.0) as usize,
                    (k + 1.0).min(nf - 1.0) as usize,
                );
            }
        }
        let (ry, nry) = if self.dim >= 2 {
            (ranges[1], nranges[1])
        } else {
            ([(0, 0); 2], 1)
        };
        let (rz, nrz) = if self.dim >= 3 {
            (ranges[2], nranges[2])
        } else {
            ([(0, 0); 2], 1)
        };
        for &(z0, z1) in &rz[..nrz] {
            for cz in z0..=z1 {
                for &(y0, y1) in &ry[..nry] {
                    for cy in y0..=y1 {
                        let row = (cz * self.counts[1] + cy) * self.counts[0];
                        for &(x0, x1) in &ranges[0][..nranges[0]] {
                            self.visit(row + x0, row + x1, &mut f);
                        }
                    }
                }
            }
        }
    }

    /// Visits the particles of the contiguous cell range `first..=last`.
    #[inline]
    fn visit(&self, first: usize, last: usize, f: &mut impl FnMut(u32)) {
        for &j in &self.order[self.start[first]..self.start[last + 1]] {
            f(j);
        }
    }
}
