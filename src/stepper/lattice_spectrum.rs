//! λ_max of the leapfrog matrix in closed form, for the nearest-neighbour curl pair of
//! an unmoved lattice (Yee's scheme).
//!
//! Let every entry of both operators couple particles half a spacing apart along one
//! axis a, with the value `+c` at the neighbour at `+Δx/2` and `−c` at `−Δx/2`, one
//! coefficient c per pair of component blocks, and every row hold all the neighbours
//! its lattice has. Then each block is `c·D`, D the unit difference along a between
//! two grids of the same cells (`n_a` node sites, `n_a − 1` half sites along a, equal
//! along the other axes), i.e. the 1-D difference `F_a` ((n_a − 1) × n_a, −1 and +1
//! on consecutive nodes) in Kronecker product with identities. Both `F_a F_aᵀ` and
//! `F_aᵀ F_a` have the largest eigenvalue `τ(n_a) = 4 cos²(π / (2 n_a))` (the second
//! difference of the path graph on n_a nodes, whose eigenvalues are
//! `4 sin²(π k / (2 n_a))`, k = 0..n_a − 1). On a periodic axis both grids are rings
//! of n_a sites, F_a is circulant and the second difference has the eigenvalues
//! `4 sin²(π k / n_a)`: `τ = 4` for even n_a, `4 cos²(π / (2 n_a))` for odd n_a
//! (offsets are taken across the period, see [`SiteGrid::offset`]). With p the coefficient of an E ← H block
//! and q that of its mirror H ← E, the mirror block is `−q Dᵀ`, so
//! `K_E = −C_EH C_HE = Σ p q D Dᵀ` block by block.
//!
//! - **One component on a side** (1-D, TMz's Ez, TEz's Hz): K on that side is the
//!   Kronecker sum of `p_a q_a F_aᵀ F_a` over the axes of its terms (distinct), whose
//!   eigenvalues are the sums of the 1-D ones: `λ_max = Σ_a p_a q_a τ(n_a)`.
//! - **3-D Yee** (three E and three H components, the curl's six blocks each way, with
//!   `p = P ε_{c a d}`, `q = Q ε_{c a d}` for E component c, H component d, one P and
//!   one Q): `K_E = P Q Γ Γᵀ` with Γ the unit discrete curl. With G the unit gradient
//!   from the node grid to the edge side (`Γᵀ G = 0`: the differences along two axes
//!   commute), `L = Γ Γᵀ + G Gᵀ` is block diagonal, each block the Kronecker sum
//!   `Σ_a` of 1-D second differences with largest eigenvalue `λ_L = Σ_a τ(n_a)` on
//!   every one of the three components. So `Γ Γᵀ ≤ L` gives `λ_max(Γ Γᵀ) ≤ λ_L`, and
//!   since `A = Γ Γᵀ` and `B = G Gᵀ` commute with `AB = 0`, on the three-dimensional
//!   λ_L-eigenspace of L the two are complementary: B is λ_L only on eigenvectors of
//!   `Gᵀ G` (the node Laplacian, whose top eigenvalue λ_L has the multiplicity m of
//!   each component's block, 1 without odd rings), so on the 3m-dimensional
//!   eigenspace A is λ_L on at least 2m dimensions and `λ_max(K_E) = P Q Σ_a τ(n_a)`
//!   exactly. (The edge
//!   side is E on Yee's cell; the dual cell, H on the edges, is the same argument on
//!   the H side.)
//!
//! The eigenvalues of K do not depend on the energy weights, so neither does the
//! result, nor on the order of the particles: a lattice read from a file gets the
//! generated lattice's value. The check reads both operators once in parallel and, on a
//! generated lattice without periodic axes, decodes only the rows that end a run of
//! rows repeating their predecessor one site along x (see `repeats_previous`); an operator that breaks
//! any condition (a wider kernel, jitter, a correction, walls, materials) gives `None`
//! and the caller estimates λ_max by Lanczos. The value is raised by 1e-12 relative,
//! far above the rounding of the formula, so that dt_max from it is never above the
//! exact value; the tests compare it with dense eigen-solves.

use crate::maxwell::{ComponentBlock, CurlOperators, CurlRows};
use crate::operator::{RowBuffer, RowEntries};
use crate::particles::{Arrangement, SiteGrid};
use rayon::prelude::*;

/// Most difference blocks one row can hold (a curl row has two).
const MAX_ROW_BLOCKS: usize = 6;

/// Relative margin added to the closed-form λ_max (see the module docs).
const MARGIN: f64 = 1e-12;

/// One block of an operator that is a nearest-neighbour difference: rows of block
/// `target`, columns of block `source`, along `axis`, with `coefficient` the value at
/// the neighbour at `+Δx/2` (the one at `−Δx/2` holds its negative).
#[derive(Debug, Clone, Copy, PartialEq)]
struct DifferenceBlock {
    target: usize,
    source: usize,
    axis: usize,
    coefficient: f64,
}

/// The blocks found so far and, per target block, the union and intersection of the
/// sets of (source block, axis) its rows hold (equal when every row holds the same).
#[derive(Debug, Clone)]
struct Survey {
    blocks: Vec<DifferenceBlock>,
    masks: Vec<(u64, u64)>,
    /// The last row added (target block, its mask, its coefficients' bits in entry
    /// order): a row equal to it adds nothing new.
    last: Option<(usize, u64, [u64; MAX_ROW_BLOCKS])>,
}

impl Survey {
    fn new(targets: usize) -> Self {
        Survey {
            blocks: Vec::new(),
            masks: vec![(0, u64::MAX); targets],
            last: None,
        }
    }

    /// Adds `b`; `None` when a block of the same target and source differs.
    fn add(&mut self, b: DifferenceBlock) -> Option<()> {
        match self
            .blocks
            .iter()
            .find(|o| o.target == b.target && o.source == b.source)
        {
            Some(o) if *o != b => return None,
            Some(_) => {}
            None => self.blocks.push(b),
        }
        Some(())
    }

    fn merge(mut self, other: Survey) -> Option<Survey> {
        for (a, b) in self.masks.iter_mut().zip(&other.masks) {
            *a = (a.0 | b.0, a.1 & b.1);
        }
        for b in other.blocks {
            self.add(b)?;
        }
        Some(self)
    }
}

/// The difference blocks of `m` (rows in `rows`, columns in `cols`) when every entry
/// couples half-spacing neighbours along one axis as described in the module docs and
/// every row holds all of its neighbours in each of its blocks, and every row of a
/// block the same blocks; `None` otherwise.
fn difference_blocks(
    m: &dyn RowEntries,
    rows: &[ComponentBlock],
    cols: &[ComponentBlock],
    lattice: &Lattice<'_>,
) -> Option<Vec<DifferenceBlock>> {
    if cols.len() * 3 > 64 || m.rows() == 0 {
        return None;
    }
    // Rows that repeat their predecessor moved one site along x can be skipped when
    // every grid is indexed and none is periodic (see [`repeats_previous`]).
    let shifts = [rows, cols].iter().all(|blocks| {
        blocks.iter().all(|b| {
            let g = &lattice.grids[b.set];
            g.is_indexed() && (0..3).all(|a| g.ring(a).is_none())
        })
    });
    // Chunks of rows in parallel, the rows of a chunk in a plain loop on one survey.
    const CHUNK: usize = 1 << 12;
    let survey = (0..m.rows().div_ceil(CHUNK))
        .into_par_iter()
        .try_fold(
            || Survey::new(rows.len()),
            |mut survey, c| {
                let (first, end) = (c * CHUNK, ((c + 1) * CHUNK).min(m.rows()));
                let mut reader = RowReader::default();
                let mut repeated = false;
                for r in first..end {
                    // A row inside a run of repeats is implied by the run's ends.
                    let next = r + 1 < end
                        && shifts
                        && repeats_previous(m, r + 1, rows, cols, lattice, &mut reader);
                    if !(r > first && repeated && next) {
                        row_survey(m, r, rows, cols, lattice, &mut survey, &mut reader)?;
                    }
                    repeated = next;
                }
                Some(survey)
            },
        )
        .try_reduce(|| Survey::new(rows.len()), Survey::merge)?;
    survey
        .masks
        .iter()
        .all(|&(or, and)| or == and && or != 0)
        .then_some(survey.blocks)
}

/// True when row `r` of `m` is row `r − 1` moved one site along x: both rows in the
/// same block and on the same x-line of its (indexed) grid, with as many entries, each
/// column one more than the previous row's and not the first of a column block, and
/// the values bitwise equal.
///
/// Then in a run `r0..=r1` of such rows (each repeating the one before), with r0 and
/// r1 passing [`row_survey`], every row between them passes it too and adds nothing
/// new, provided every grid is indexed and none is periodic. Row r sits at
/// `x(r0) + 2(r − r0) e_x` and its k-th column at index `c_k + (r − r0)` of the block
/// of `c_k`, the k-th column of r0. The ends give `y(c_k + L − 1) − y(c_k) =
/// 2(L − 1) e_x + (d_k − d'_k)` (L = r1 − r0 + 1, d and d' the unit offsets of r1 and
/// r0); on an indexed grid, index steps that leave the x-line change y or z by 2
/// while moving x by `2(L − 1 − n_x)`, which a difference of two single-axis unit
/// offsets cannot match, so `d_k = d'_k` and the columns in between are consecutive
/// sites of one x-line: every row of the run has r0's offsets and coefficients.
/// Neighbour counts: along y and z the missing neighbours are missing for their y or
/// z coordinate, the same on the whole run; along x the column grid's x-range is an
/// interval, so the two neighbours both ends have, every row between has, and one
/// neighbour at both ends with the same offset is impossible.
fn repeats_previous(
    m: &dyn RowEntries,
    r: usize,
    rows: &[ComponentBlock],
    cols: &[ComponentBlock],
    lattice: &Lattice<'_>,
    reader: &mut RowReader,
) -> bool {
    let t = ComponentBlock::index_of(rows, r);
    let local = r - rows[t].offset;
    if local == 0 || local.is_multiple_of(lattice.grids[rows[t].set].counts()[0]) {
        return false;
    }
    let RowReader {
        hint,
        previous,
        current,
    } = reader;
    let (pi, pv) = m.row(r - 1, hint, previous);
    let (ci, cv) = m.row(r, hint, current);
    pi.len() == ci.len()
        && pi
            .iter()
            .zip(ci)
            .all(|(&p, &c)| p + 1 == c && cols.iter().all(|blk| blk.offset != c as usize))
        && pv.iter().zip(cv).all(|(p, c)| p.to_bits() == c.to_bits())
}

/// Buffers and the lookup hint for reading rows of an operator in order.
#[derive(Default)]
struct RowReader {
    hint: usize,
    previous: RowBuffer,
    current: RowBuffer,
}

/// Adds row `r` of `m` to `survey` (see [`difference_blocks`]).
fn row_survey(
    m: &dyn RowEntries,
    r: usize,
    rows: &[ComponentBlock],
    cols: &[ComponentBlock],
    lattice: &Lattice<'_>,
    survey: &mut Survey,
    reader: &mut RowReader,
) -> Option<()> {
    let t = ComponentBlock::index_of(rows, r);
    let x = lattice.site(rows[t].set, r - rows[t].offset);
    let (indices, data) = m.row(r, &mut reader.hint, &mut reader.current);
    // (source block, axis, coefficient, entries) of this row.
    let mut seen = [(0usize, 0usize, 0.0f64, 0usize); MAX_ROW_BLOCKS];
    let mut n_seen = 0;
    let mut previous: Option<u32> = None;
    for (&c, &v) in indices.iter().zip(data) {
        if previous.is_some_and(|p| p >= c) {
            return None;
        }
        previous = Some(c);
        let c = c as usize;
        let s = ComponentBlock::index_of(cols, c);
        let y = lattice.site(cols[s].set, c - cols[s].offset);
        let d = lattice.grids[cols[s].set].offset(x, y);
        let axis = (0..3).find(|&a| d[a] != 0)?;
        if d[axis].abs() != 1 || (axis + 1..3).any(|a| d[a] != 0) {
            return None;
        }
        let coefficient = if d[axis] > 0 { v } else { -v };
        match seen[..n_seen].iter_mut().find(|e| e.0 == s && e.1 == axis) {
            Some(e) if e.2.to_bits() != coefficient.to_bits() => return None,
            Some(e) => e.3 += 1,
            None if n_seen == MAX_ROW_BLOCKS => return None,
            None => {
                seen[n_seen] = (s, axis, coefficient, 1);
                n_seen += 1;
            }
        }
    }
    let mut mask = 0u64;
    let mut bits = [0u64; MAX_ROW_BLOCKS];
    for (k, &(s, axis, coefficient, entries)) in seen[..n_seen].iter().enumerate() {
        let source = &lattice.grids[cols[s].set];
        let neighbours = [-1i64, 1]
            .iter()
            .filter(|&&step| {
                let mut y = x;
                y[axis] += step;
                source.contains(y)
            })
            .count();
        if entries != neighbours || coefficient == 0.0 || !coefficient.is_finite() {
            return None;
        }
        mask |= 1 << (3 * s + axis);
        bits[k] = coefficient.to_bits();
    }
    let signature = (t, mask, bits);
    if survey.last == Some(signature) {
        return Some(());
    }
    for &(s, axis, coefficient, _) in &seen[..n_seen] {
        survey.add(DifferenceBlock {
            target: t,
            source: s,
            axis,
            coefficient,
        })?;
    }
    let (or, and) = &mut survey.masks[t];
    *or |= mask;
    *and &= mask;
    survey.last = Some(signature);
    Some(())
}

/// A mirrored pair of difference blocks: E block `e`, H block `h`, along `axis`, with
/// the coefficients `p` of `C_EH` and `q` of `C_HE`, and `top` the largest eigenvalue
/// of the unit second difference along the axis.
#[derive(Debug, Clone, Copy)]
struct CurlTerm {
    e: usize,
    h: usize,
    axis: usize,
    p: f64,
    q: f64,
    top: f64,
}

/// The largest eigenvalue of `F Fᵀ` (and `Fᵀ F`) for the unit difference F along
/// `axis` between the grids `a` and `b`, when they are the two grids of one
/// difference: the same sites along the other axes, and along `axis`
/// - either one grid (the n nodes) reaching half a spacing beyond the other at both
///   ends, so with one site more: `τ(n) = 4 cos²(π / (2n))`;
/// - or, on a periodic axis, two rings of n sites half a spacing apart: F is circulant
///   with eigenvalues `4 sin²(π k / n)`, whose largest is 4 for even n and
///   `4 cos²(π / (2n))` for odd n;
///
/// `None` otherwise.
fn difference_top(a: &SiteGrid, b: &SiteGrid, axis: usize) -> Option<f64> {
    let (ca, cb, la, lb) = (a.counts(), b.counts(), a.low(), b.low());
    let others_equal = (0..3).all(|k| k == axis || (ca[k] == cb[k] && la[k] == lb[k]));
    if !others_equal {
        return None;
    }
    if let Some(ring) = a.ring(axis) {
        let n = ca[axis];
        let apart = (lb[axis] - la[axis]).rem_euclid(ring);
        let fits = b.ring(axis) == Some(ring) && cb[axis] == n && (apart == 1 || apart == ring - 1);
        return (fits && n >= 2).then(|| if n % 2 == 0 { 4.0 } else { path_top(n) });
    }
    let (node, half) = if lb[axis] == la[axis] + 1 {
        (ca[axis], cb[axis])
    } else if la[axis] == lb[axis] + 1 {
        (cb[axis], ca[axis])
    } else {
        return None;
    };
    (b.ring(axis).is_none() && node == half + 1 && node >= 2).then(|| path_top(node))
}

/// The particles' positions and their site grids.
struct Lattice<'a> {
    arrangement: &'a Arrangement,
    grids: Vec<SiteGrid>,
}

impl Lattice<'_> {
    /// The doubled site of particle `i` of set `set`.
    #[inline]
    fn site(&self, set: usize, i: usize) -> [i64; 3] {
        self.grids[set].site_of(&self.arrangement.sets[set], i)
    }
}

/// `ε_{abc}`: the sign of the permutation (a, b, c) of (0, 1, 2), 0 when two repeat.
fn levi_civita(a: usize, b: usize, c: usize) -> f64 {
    match (a, b, c) {
        (0, 1, 2) | (1, 2, 0) | (2, 0, 1) => 1.0,
        (0, 2, 1) | (2, 1, 0) | (1, 0, 2) => -1.0,
        _ => 0.0,
    }
}

/// The largest eigenvalue `4 cos²(π / (2n))` of the second difference of the path
/// graph on n nodes.
fn path_top(nodes: usize) -> f64 {
    4.0 * (std::f64::consts::PI / (2.0 * nodes as f64)).cos().powi(2)
}

/// λ_max of `K = −C_EH C_HE` (at the operators' dt) in closed form, when the pair is
/// the nearest-neighbour curl of the lattice the particles of `arr` lie on (in any
/// order, see [`SiteGrid`]); `None` when it is not (see the module docs).
pub fn lattice_lambda_max(ops: &CurlOperators, arr: &Arrangement) -> Option<f64> {
    lattice_lambda_max_of_rows(ops.as_rows(), arr)
}

/// [`lattice_lambda_max`] of a pair held in any storage ([`CurlRows`]).
pub fn lattice_lambda_max_of_rows(ops: CurlRows<'_>, arr: &Arrangement) -> Option<f64> {
    let blocks_fit = ops
        .e_blocks
        .iter()
        .chain(ops.h_blocks)
        .all(|b| arr.sets.get(b.set).is_some_and(|s| s.len() == b.len));
    if !blocks_fit || ops.e_blocks.is_empty() || ops.h_blocks.is_empty() {
        return None;
    }
    let lattice = Lattice {
        arrangement: arr,
        grids: SiteGrid::of_arrangement(arr)?,
    };
    let sites = &lattice.grids;
    let eh = difference_blocks(ops.c_eh, ops.e_blocks, ops.h_blocks, &lattice)?;
    let he = difference_blocks(ops.c_he, ops.h_blocks, ops.e_blocks, &lattice)?;
    if eh.len() != he.len() {
        return None;
    }
    let mut terms = Vec::with_capacity(eh.len());
    for b in &eh {
        let mirror = he
            .iter()
            .find(|m| m.target == b.source && m.source == b.target && m.axis == b.axis)?;
        let (e, h) = (&ops.e_blocks[b.target], &ops.h_blocks[b.source]);
        terms.push(CurlTerm {
            e: b.target,
            h: b.source,
            axis: b.axis,
            p: b.coefficient,
            q: mirror.coefficient,
            top: difference_top(&sites[e.set], &sites[h.set], b.axis)?,
        });
    }
    let lambda = if ops.e_blocks.len() == 1 || ops.h_blocks.len() == 1 {
        scalar_side_lambda(&terms)?
    } else {
        yee_3d_lambda(&ops, sites, &terms)?
    };
    Some(lambda * (1.0 + MARGIN))
}

/// `Σ_a p_a q_a τ(n_a)` for the terms of a side with one component (distinct axes,
/// every `p q > 0`).
fn scalar_side_lambda(terms: &[CurlTerm]) -> Option<f64> {
    let mut axes = [false; 3];
    let mut lambda = 0.0;
    for t in terms {
        if axes[t.axis] || t.p * t.q <= 0.0 {
            return None;
        }
        axes[t.axis] = true;
        lambda += t.p * t.q * t.top;
    }
    Some(lambda)
}

/// `P Q Σ_a τ(n_a)` for Yee's 3-D cell (see the module docs).
fn yee_3d_lambda(ops: &CurlRows<'_>, sites: &[SiteGrid], terms: &[CurlTerm]) -> Option<f64> {
    let components = |blocks: &[ComponentBlock]| {
        let mut axes: Vec<usize> = blocks.iter().map(|b| b.component.axis()).collect();
        axes.sort_unstable();
        axes == [0, 1, 2]
    };
    if ops.polarization.dim() != 3
        || !components(ops.e_blocks)
        || !components(ops.h_blocks)
        || terms.len() != 6
    {
        return None;
    }
    // One side on the edges: component c at half sites along c only.
    let on_edges = |blocks: &[ComponentBlock]| {
        blocks.iter().all(|b| {
            let c = b.component.axis();
            (0..3).all(|a| sites[b.set].is_half(a) == (a == c))
        })
    };
    if !on_edges(ops.e_blocks) && !on_edges(ops.h_blocks) {
        return None;
    }
    let (mut pq, mut tops) = (None, [None; 3]);
    for t in terms {
        let (c, d) = (
            ops.e_blocks[t.e].component.axis(),
            ops.h_blocks[t.h].component.axis(),
        );
        let sign = levi_civita(c, t.axis, d);
        if sign == 0.0 {
            return None;
        }
        let this = (t.p * sign, t.q * sign);
        if *pq.get_or_insert(this) != this {
            return None;
        }
        if tops[t.axis].get_or_insert(t.top).to_bits() != t.top.to_bits() {
            return None;
        }
    }
    let (p, q) = pq?;
    if p * q <= 0.0 {
        return None;
    }
    let mut sum = 0.0;
    for top in tops {
        sum += top?;
    }
    Some(p * q * sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levi_civita_signs() {
        assert_eq!(levi_civita(0, 1, 2), 1.0);
        assert_eq!(levi_civita(2, 0, 1), 1.0);
        assert_eq!(levi_civita(1, 0, 2), -1.0);
        assert_eq!(levi_civita(0, 0, 2), 0.0);
    }

    #[test]
    fn path_top_is_the_largest_second_difference_eigenvalue() {
        // The path on 2 nodes: [[1, −1], [−1, 1]], eigenvalues 0 and 2.
        assert!((path_top(2) - 2.0).abs() < 1e-15);
        // On 3 nodes: eigenvalues 0, 1, 3.
        assert!((path_top(3) - 3.0).abs() < 1e-14);
    }
}
