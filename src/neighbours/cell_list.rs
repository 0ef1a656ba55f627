//! Uniform cell list built by counting sort.

use crate::particles::ParticleSet;

/// Source particles binned into cubic cells of side > the search radius, so that all
/// neighbours of a point within the radius lie in the 3^d cells around it.
///
/// # Invariants
/// - `order[start[c]..start[c+1]]` are the source indices in cell `c`, ascending;
/// - `cell > radius` passed to [`CellList::new`] (see `CELL_MARGIN`).
#[derive(Debug, Clone)]
pub struct CellList {
    dim: usize,
    origin: [f64; 3],
    cell: f64,
    counts: [usize; 3],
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
        assert!(
            radius.is_finite() && radius > 0.0,
            "cell list: radius {radius}"
        );
        assert!(
            source.len() <= u32::MAX as usize,
            "cell list: too many particles"
        );
        let dim = source.dim();
        let (lo, hi) = source.bounds().unwrap_or(([0.0; 3], [0.0; 3]));
        let mut cell = radius * (1.0 + CELL_MARGIN);
        let mut counts = [1usize; 3];
        loop {
            let mut total = 1usize;
            for a in 0..dim {
                // `as` saturates; the saturating add keeps a huge extent/radius
                // ratio from wrapping to zero cells.
                counts[a] = (((hi[a] - lo[a]) / cell).floor() as usize).saturating_add(1);
                total = total.saturating_mul(counts[a]);
            }
            if total <= MAX_CELLS_PER_PARTICLE * source.len().max(1) {
                break;
            }
            cell *= 2.0;
        }
        let ncells: usize = counts[..dim].iter().product();
        let cell_of: Vec<usize> = (0..source.len())
            .map(|j| {
                let p = source.position(j);
                let mut c = 0usize;
                for a in (0..dim).rev() {
                    let k = (((p[a] - lo[a]) / cell).floor() as usize).min(counts[a] - 1);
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
            start,
            order,
        }
    }

    /// Calls `f(j)` for every source particle `j` in the cells that can hold a
    /// neighbour of `p` within the radius (a superset of the true neighbours).
    pub fn for_each_candidate(&self, p: [f64; 3], mut f: impl FnMut(u32)) {
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for a in 0..self.dim {
            let k = ((p[a] - self.origin[a]) / self.cell).floor();
            let n = self.counts[a] as f64;
            if k < -1.0 || k > n || k.is_nan() {
                return;
            }
            lo[a] = (k - 1.0).max(0.0) as usize;
            hi[a] = ((k + 1.0).min(n - 1.0)) as usize;
        }
        match self.dim {
            1 => self.visit(lo[0], hi[0], &mut f),
            2 => {
                for cy in lo[1]..=hi[1] {
                    let row = cy * self.counts[0];
                    self.visit(row + lo[0], row + hi[0], &mut f);
                }
            }
            _ => {
                for cz in lo[2]..=hi[2] {
                    for cy in lo[1]..=hi[1] {
                        let row = (cz * self.counts[1] + cy) * self.counts[0];
                        self.visit(row + lo[0], row + hi[0], &mut f);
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
