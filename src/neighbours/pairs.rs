//! Target–source neighbour pairs in compressed-row form.

use super::CellList;
use crate::particles::{ParticleSet, Periodicity};
use rayon::prelude::*;

/// For each target particle `i`, the source particles `j` with `|x_i − x_j| < radius`,
/// in ascending `j`.
///
/// # Invariants
/// `offsets.len() == targets + 1`, `offsets[0] == 0`, non-decreasing, and
/// `sources[offsets[i]..offsets[i+1]]` strictly ascending.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NeighbourPairs {
    /// Row pointers.
    pub offsets: Vec<usize>,
    /// Source indices.
    pub sources: Vec<u32>,
}

impl NeighbourPairs {
    /// Number of target rows.
    pub fn rows(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.sources.len()
    }

    /// True when there is no pair.
    pub fn is_empty(&self) -> bool {
        self.sources.is_empty()
    }

    /// Sources of target `i`.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.sources[self.offsets[i]..self.offsets[i + 1]]
    }
}

/// Rows per parallel task; large enough to amortise task overhead.
const CHUNK_ROWS: usize = 2048;

/// All pairs with `|x_i − x_j| < radius` (strict), found with a [`CellList`] and run in
/// parallel over chunks of target rows.
pub fn neighbour_pairs(target: &ParticleSet, source: &ParticleSet, radius: f64) -> NeighbourPairs {
    neighbour_pairs_periodic(target, source, radius, Periodicity::none())
}

/// [`neighbour_pairs`] with minimum-image distances along the periodic axes of
/// `periodicity` ([`Periodicity::displacement`]).
pub fn neighbour_pairs_periodic(
    target: &ParticleSet,
    source: &ParticleSet,
    radius: f64,
    periodicity: Periodicity,
) -> NeighbourPairs {
    assert_eq!(
        target.dim(),
        source.dim(),
        "neighbour search: dimensions differ"
    );
    let dim = target.dim();
    let cells = CellList::periodic(source, radius, periodicity);
    let r2max = radius * radius;
    let chunks: Vec<(Vec<usize>, Vec<u32>)> = (0..target.len().div_ceil(CHUNK_ROWS))
        .into_par_iter()
        .map(|c| {
            let rows = c * CHUNK_ROWS..((c + 1) * CHUNK_ROWS).min(target.len());
            let mut counts = Vec::with_capacity(rows.len());
            let mut list = Vec::new();
            for i in rows {
                let p = target.position(i);
                let before = list.len();
                cells.for_each_candidate(p, |j| {
                    let q = source.position(j as usize);
                    let mut r2 = 0.0;
                    for a in 0..dim {
                        let d = periodicity.reduce(a, p[a] - q[a]);
                        r2 += d * d;
                    }
                    if r2 < r2max {
                        list.push(j);
                    }
                });
                list[before..].sort_unstable();
                counts.push(list.len() - before);
            }
            (counts, list)
        })
        .collect();
    let total: usize = chunks.iter().map(|c| c.1.len()).sum();
    let mut offsets = Vec::with_capacity(target.len() + 1);
    offsets.push(0);
    let mut sources = Vec::with_capacity(total);
    for (counts, list) in chunks {
        for n in counts {
            offsets.push(offsets.last().unwrap() + n);
        }
        sources.extend_from_slice(&list);
    }
    NeighbourPairs { offsets, sources }
}
