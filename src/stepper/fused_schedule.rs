//! Which rows the fused leapfrog step updates when, so that one pass over memory does
//! both half-steps.
//!
//! A plain step is two passes: `E ← E + C_EH H` over all E rows, then
//! `H ← H + C_HE E` over all H rows, each streaming both vectors. The fused step cuts
//! the E rows into tiles `T_0 … T_{K−1}` (a proportional slice of every E component
//! block, so on a lattice a tile is a band of lines) and updates, at stage `k`, the E
//! rows of `T_k` and then every H row whose stage is `k`, while the band is still in
//! cache. For H row `j` let
//!
//! ```text
//! D(j) = { tiles of the E rows that H row j reads (C_HE) or that read H row j (C_EH) },
//! stage(j) = max D(j),   low(j) = min D(j).
//! ```
//! The order is then the plain step's: an E row of `T_k` reads H rows with
//! `stage ≥ k`, still at their old values (the E update reads H^n), and an H row at
//! stage `k` reads E rows of tiles `≤ k`, all updated (the H update reads E^{n+½}).
//! Each row is summed exactly as in the plain step, so the fields are bitwise equal.
//!
//! Threads take contiguous stage ranges `[s_t, s_{t+1})`. An H row whose stage is in
//! thread t's range but whose `low(j) < s_t` depends on another thread's tiles; it is
//! deferred and updated after the threads join. With that, no thread reads or writes
//! a row another thread writes: thread t writes the E rows of its tiles and its
//! non-deferred H rows, reads only E rows of its own tiles (`low ≥ s_t`) and H rows
//! that are its own or deferred (an E row of tile k reads H rows with `low ≤ k`,
//! `stage ≥ k`).
//!
//! This is the space half of wavefront temporal blocking (Malas, Hager, Ltaief,
//! Stengel, Wellein, Keyes, SIAM J. Sci. Comput. 37 (2015) C439): one time step per
//! pass, derived from the sparsity pattern, so it holds for any particle set and
//! kernel width.

use crate::maxwell::ComponentBlock;

/// Target nonzeros of C_EH per tile: a band of a few lattice lines, whose E and H
/// rows fit the per-core L2 cache with their halo.
pub const TILE_NNZ: usize = 1 << 15;

/// Fewest tiles per stage range: small operators are fused too (one parallel region per
/// step instead of two), in tiles small enough that the deferred rows stay few.
const MIN_TILES_PER_RANGE: usize = 4;

/// A row range `start .. end` of one vector.
pub(super) type RowRange = (u32, u32);

/// The stage plan of the fused step for one pair of patterns.
///
/// # Invariants
/// Every E row is in exactly one tile and every H row in exactly one stage range or
/// the deferred list; `thread_stages` is non-decreasing from 0 to the tile count.
#[derive(Debug, Clone)]
pub struct FusedSchedule {
    tiles: usize,
    /// E row ranges of tile k: `e_ranges[e_ptr[k] .. e_ptr[k + 1]]`.
    e_ptr: Vec<usize>,
    e_ranges: Vec<RowRange>,
    /// H row ranges updated at stage k: `h_ranges[h_ptr[k] .. h_ptr[k + 1]]`.
    h_ptr: Vec<usize>,
    h_ranges: Vec<RowRange>,
    /// H row ranges updated after the threads join.
    deferred: Vec<RowRange>,
    /// Stage ranges of the threads: `thread_stages[t] .. thread_stages[t + 1]`.
    thread_stages: Vec<usize>,
    /// E block `(start, len)` of the tiling.
    blocks: Vec<(usize, usize)>,
}

impl FusedSchedule {
    /// The schedule for E component blocks `e_blocks` (covering the E vector),
    /// `h_len` H rows, the entries of C_EH (`visit_eh(f)` calls `f(E row, H column)`)
    /// and of C_HE (`visit_he(f)` calls `f(H row, E column)`), with `eh_nnz`
    /// nonzeros in C_EH, cut into `ranges` contiguous stage ranges that run as parallel
    /// tasks (at least two; the stepper plans four per thread, so that work stealing
    /// evens them out). `None` when a component block has fewer rows than two tiles
    /// per range.
    pub fn build(
        e_blocks: &[ComponentBlock],
        h_len: usize,
        eh_nnz: usize,
        ranges: usize,
        visit_eh: impl FnOnce(&mut dyn FnMut(usize, usize)),
        visit_he: impl FnOnce(&mut dyn FnMut(usize, usize)),
    ) -> Option<Self> {
        let ranges = ranges.max(2);
        let mut blocks: Vec<(usize, usize)> = e_blocks.iter().map(|b| (b.offset, b.len)).collect();
        blocks.sort_unstable();
        let min_block = blocks.iter().map(|b| b.1).min()?;
        let tiles = eh_nnz
            .div_ceil(TILE_NNZ)
            .max(MIN_TILES_PER_RANGE * ranges)
            .min(min_block);
        if tiles < 2 * ranges || h_len >= u32::MAX as usize {
            return None;
        }
        let tile_of = |i: usize| -> usize {
            let b = blocks.partition_point(|&(s, _)| s <= i) - 1;
            let (start, len) = blocks[b];
            (i - start) * tiles / len
        };
        let mut high = vec![0u32; h_len];
        let mut low = vec![u32::MAX; h_len];
        let mut note = |j: usize, t: usize| {
            let t = t as u32;
            high[j] = high[j].max(t);
            low[j] = low[j].min(t);
        };
        visit_eh(&mut |i, j| note(j, tile_of(i)));
        visit_he(&mut |j, i| note(j, tile_of(i)));
        let thread_stages: Vec<usize> = (0..=ranges).map(|t| t * tiles / ranges).collect();
        let owner_start = |stage: usize| {
            let t = thread_stages.partition_point(|&s| s <= stage) - 1;
            thread_stages[t]
        };
        // Runs of consecutive H rows with the same stage (or deferred).
        const DEFERRED: usize = usize::MAX;
        let key = |j: usize| -> usize {
            if low[j] == u32::MAX {
                // Reads and feeds nothing: stage 0, no dependency.
                return 0;
            }
            let stage = high[j] as usize;
            if (low[j] as usize) < owner_start(stage) {
                DEFERRED
            } else {
                stage
            }
        };
        let mut runs: Vec<(usize, RowRange)> = Vec::new();
        for j in 0..h_len {
            let k = key(j);
            match runs.last_mut() {
                Some((last, r)) if *last == k && r.1 as usize == j => r.1 += 1,
                _ => runs.push((k, (j as u32, j as u32 + 1))),
            }
        }
        let mut deferred = Vec::new();
        let mut count = vec![0usize; tiles + 1];
        for &(k, r) in &runs {
            if k == DEFERRED {
                deferred.push(r);
            } else {
                count[k + 1] += 1;
            }
        }
        for k in 0..tiles {
            count[k + 1] += count[k];
        }
        let h_ptr = count.clone();
        let mut h_ranges = vec![(0, 0); h_ptr[tiles]];
        for &(k, r) in runs.iter().filter(|(k, _)| *k != DEFERRED) {
            h_ranges[count[k]] = r;
            count[k] += 1;
        }
        let mut e_ptr = vec![0usize];
        let mut e_ranges = Vec::with_capacity(tiles * blocks.len());
        for k in 0..tiles {
            for &(start, len) in &blocks {
                // Tile k holds the rows r of the block with ⌊r·K/len⌋ = k (`tile_of`).
                let (a, b) = (
                    start + (k * len).div_ceil(tiles),
                    start + ((k + 1) * len).div_ceil(tiles),
                );
                if b > a {
                    e_ranges.push((a as u32, b as u32));
                }
            }
            e_ptr.push(e_ranges.len());
        }
        Some(FusedSchedule {
            tiles,
            e_ptr,
            e_ranges,
            h_ptr,
            h_ranges,
            deferred,
            thread_stages,
            blocks,
        })
    }

    /// Number of tiles (stages).
    pub fn tiles(&self) -> usize {
        self.tiles
    }

    /// The tile of E row `i`.
    pub fn tile_of(&self, i: usize) -> usize {
        let b = self.blocks.partition_point(|&(s, _)| s <= i) - 1;
        let (start, len) = self.blocks[b];
        (i - start) * self.tiles / len
    }

    /// E row ranges of tile `k`.
    pub(super) fn e_rows(&self, k: usize) -> &[RowRange] {
        &self.e_ranges[self.e_ptr[k]..self.e_ptr[k + 1]]
    }

    /// H row ranges of stage `k`.
    pub(super) fn h_rows(&self, k: usize) -> &[RowRange] {
        &self.h_ranges[self.h_ptr[k]..self.h_ptr[k + 1]]
    }

    /// H row ranges updated after the threads join.
    pub(super) fn deferred(&self) -> &[RowRange] {
        &self.deferred
    }

    /// Number of H rows updated after the threads join.
    pub fn deferred_rows(&self) -> usize {
        self.deferred.iter().map(|r| (r.1 - r.0) as usize).sum()
    }

    /// Stage ranges per thread, as boundaries.
    pub(super) fn thread_stages(&self) -> &[usize] {
        &self.thread_stages
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::Component;

    /// A pseudo-random banded pattern: `rows × cols` entries `(i, j)` with `j` near
    /// `i · cols / rows` (within `band`), a few per row.
    fn banded(rows: usize, cols: usize, band: usize, seed: u64) -> Vec<(usize, usize)> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as usize
        };
        let mut out = Vec::new();
        for i in 0..rows {
            let centre = i * cols / rows;
            for _ in 0..1 + next() % 4 {
                let j = (centre + next() % (2 * band + 1))
                    .saturating_sub(band)
                    .min(cols - 1);
                out.push((i, j));
            }
        }
        out
    }

    /// Checks coverage, the plain step's order and race freedom of `s` for the
    /// patterns `eh` (E row, H column) and `he` (H row, E column).
    fn check(
        s: &FusedSchedule,
        e_len: usize,
        h_len: usize,
        eh: &[(usize, usize)],
        he: &[(usize, usize)],
    ) {
        const DEFERRED: usize = usize::MAX;
        let mut e_tile = vec![DEFERRED; e_len];
        for k in 0..s.tiles() {
            for &(a, b) in s.e_rows(k) {
                let a = a as usize;
                for (i, t) in e_tile[a..b as usize].iter_mut().enumerate() {
                    let i = a + i;
                    assert_eq!(*t, DEFERRED, "E row {i} in two tiles");
                    *t = k;
                    assert_eq!(s.tile_of(i), k, "tile_of({i})");
                }
            }
        }
        assert!(e_tile.iter().all(|&t| t != DEFERRED), "an E row in no tile");
        let mut h_stage = vec![None; h_len];
        for k in 0..s.tiles() {
            for &(a, b) in s.h_rows(k) {
                for (j, st) in h_stage[a as usize..b as usize].iter_mut().enumerate() {
                    assert!(st.is_none(), "H row {} twice", a as usize + j);
                    *st = Some(k);
                }
            }
        }
        for &(a, b) in s.deferred() {
            for (j, st) in h_stage[a as usize..b as usize].iter_mut().enumerate() {
                assert!(st.is_none(), "H row {} twice", a as usize + j);
                *st = Some(DEFERRED);
            }
        }
        assert!(h_stage.iter().all(Option::is_some), "an H row in no stage");
        let bounds = s.thread_stages();
        let thread = |stage: usize| bounds.partition_point(|&b| b <= stage) - 1;
        // E row i (tile k) reads H row j: j is updated later on the same thread, or
        // after the join.
        for &(i, j) in eh {
            let (k, st) = (e_tile[i], h_stage[j].unwrap());
            if st != DEFERRED {
                assert!(
                    st >= k && thread(st) == thread(k),
                    "E {i} (tile {k}) reads H {j} (stage {st})"
                );
            }
        }
        // H row j (stage st) reads E row i: i was updated before on the same thread.
        for &(j, i) in he {
            let (k, st) = (e_tile[i], h_stage[j].unwrap());
            if st != DEFERRED {
                assert!(
                    k <= st && thread(st) == thread(k),
                    "H {j} (stage {st}) reads E {i} (tile {k})"
                );
            }
        }
    }

    fn blocks(lens: &[usize]) -> Vec<ComponentBlock> {
        let mut offset = 0;
        lens.iter()
            .map(|&len| {
                let b = ComponentBlock {
                    component: Component::Ez,
                    set: 0,
                    offset,
                    len,
                };
                offset += len;
                b
            })
            .collect()
    }

    #[test]
    fn every_row_is_scheduled_once_in_the_plain_order_without_races() {
        for (e_lens, h_len, band, threads) in [
            (vec![5000], 9000, 40, 2),
            (vec![3000, 2900], 3100, 25, 2),
            (vec![2000, 2100, 1900], 6000, 60, 3),
            (vec![4000], 4000, 100, 4),
        ] {
            let e_len: usize = e_lens.iter().sum();
            let eh = banded(e_len, h_len, band, 7);
            let he = banded(h_len, e_len, band, 11);
            let s = FusedSchedule::build(
                &blocks(&e_lens),
                h_len,
                eh.len(),
                threads,
                |f| eh.iter().for_each(|&(i, j)| f(i, j)),
                |f| he.iter().for_each(|&(j, i)| f(j, i)),
            )
            .expect("large enough");
            assert!(s.tiles() >= 2 * threads);
            check(&s, e_len, h_len, &eh, &he);
            // The deferred rows are a thin layer at the thread boundaries.
            assert!(
                s.deferred_rows() * 5 < h_len,
                "{} deferred",
                s.deferred_rows()
            );
        }
    }

    #[test]
    fn a_block_smaller_than_two_tiles_per_thread_is_not_fused() {
        let s = FusedSchedule::build(&blocks(&[100, 3]), 50, 400, 2, |_| {}, |_| {});
        assert!(s.is_none());
    }
}
