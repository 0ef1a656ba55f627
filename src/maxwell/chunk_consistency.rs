//! Conditions (8) and (9) of the paper checked on a chunk of assembled rows while the
//! chunk is at hand, so that the consistency report costs no second pass over the
//! operators.
//!
//! For row i of a curl term with gradient weights `g_ij = (material / sign) · a_ij`
//! (the stored value `a_ij` scaled back by the term's material and sign), (8) is
//! `Σ_j g_ij = 0` and (9) is `Σ_j (x_j − x_i) g_ij = e_axis`
//! ([`super::entry_moments`]); rows whose support ball lies inside the source set's
//! bounding box are interior rows, the others boundary rows.

use super::assembly::ChunkEntries;
use super::{entry_moments, ComponentBlock, CurlTerm};
use crate::operator::ResidualAccumulator;
use crate::particles::Periodicity;

/// The (8) and (9) accumulators of each term of an operator, in the order of its
/// terms.
pub(super) type TermAccumulators = Vec<(ResidualAccumulator, ResidualAccumulator)>;

/// One operator's terms and what their check needs.
pub(super) struct TermCheck<'c> {
    /// Row blocks of the operator.
    pub(super) rows: &'c [ComponentBlock],
    /// Column blocks of the operator.
    pub(super) cols: &'c [ComponentBlock],
    /// The curl terms the rows sum.
    pub(super) terms: &'c [CurlTerm],
    /// ε for C_EH, μ for C_HE (the rows are `(1/material) · sign · g`).
    pub(super) material: f64,
    /// Support radius `κ b`.
    pub(super) radius: f64,
    /// The periodic axes (minimum-image offsets, no boundary along them).
    pub(super) periodicity: Periodicity,
    /// The bounding box of every set, indexed as the sets.
    pub(super) bounds: Vec<([f64; 3], [f64; 3])>,
}

impl TermCheck<'_> {
    /// Accumulators with no row yet, one pair per term.
    pub(super) fn empty(&self) -> TermAccumulators {
        vec![Default::default(); self.terms.len()]
    }

    /// Conditions (8) and (9) of the chunk `entries`, whose first row is `first`, in
    /// `dim` dimensions with particle `i` of set `s` at `position(s, i)`: per term,
    /// the residuals of its rows (as [`super::term_residual_stats_periodic`] computes
    /// them row by row).
    pub(super) fn chunk(
        &self,
        position: &impl Fn(usize, usize) -> [f64; 3],
        dim: usize,
        entries: &ChunkEntries,
        first: usize,
    ) -> TermAccumulators {
        let mut acc = self.empty();
        // Per term, its source block and the factor back to gradient weights.
        let sources: Vec<(ComponentBlock, f64)> = self
            .terms
            .iter()
            .map(|t| {
                let cb = *self
                    .cols
                    .iter()
                    .find(|c| c.component == t.source)
                    .expect("source block");
                (cb, self.material / f64::from(t.sign))
            })
            .collect();
        let mut at = 0;
        for (k, &n) in entries.counts.iter().enumerate() {
            let i = first + k;
            let rb = self
                .rows
                .iter()
                .find(|b| b.holds(i))
                .expect("row in a block");
            let p = position(rb.set, i - rb.offset);
            let row = at..at + n;
            at += n;
            for ((t, &(cb, scale)), a) in self.terms.iter().zip(&sources).zip(acc.iter_mut()) {
                if t.target != rb.component {
                    continue;
                }
                let (s0, s1) = entry_moments(
                    row.clone()
                        .map(|e| (entries.indices[e] as usize, entries.data[e])),
                    p,
                    cb,
                    scale,
                    |j| position(cb.set, j),
                    dim,
                    &self.periodicity,
                    t.axis,
                );
                let (lo, hi) = self.bounds[cb.set];
                let inside = self.periodicity.ball_inside(p, self.radius, lo, hi, dim);
                a.0.push_row(&[s0], inside);
                a.1.push_row(&s1[..dim], inside);
            }
        }
        acc
    }
}

/// Adds the accumulators `part` of a later chunk to `total`.
pub(super) fn merge_accumulators(total: &mut TermAccumulators, part: &TermAccumulators) {
    for (a, c) in total.iter_mut().zip(part) {
        a.0.merge(&c.0);
        a.1.merge(&c.1);
    }
}

#[cfg(test)]
mod tests {
    use crate::kernel::{CubicSpline, SmoothingKernel};
    use crate::maxwell::{assemble_curl, e_terms, h_terms, term_residual_stats_periodic, Medium};
    use crate::operator::ResidualStats;
    use crate::particles::{jitter, Arrangement, Layout, Polarization};

    /// Maxima and row counts equal; RMS values equal up to the order of the sums.
    fn same(a: &ResidualStats, b: &ResidualStats) {
        assert_eq!(a.interior_max.to_bits(), b.interior_max.to_bits());
        assert_eq!(a.boundary_max.to_bits(), b.boundary_max.to_bits());
        assert_eq!(a.interior_rows, b.interior_rows);
        assert_eq!(a.boundary_rows, b.boundary_rows);
        for (x, y) in [
            (a.interior_rms, b.interior_rms),
            (a.boundary_rms, b.boundary_rms),
        ] {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(y.abs()), "{x} vs {y}");
        }
    }

    /// The report the assembly checks chunk by chunk is the row-by-row check of the
    /// assembled operators, on the lattice search and on the cell-list search.
    fn report_is_the_row_by_row_check(arr: &Arrangement) {
        let kernel = CubicSpline;
        let b = 1.3 * arr.dx;
        let medium = Medium::vacuum();
        let (ops, report) = assemble_curl(arr, &kernel, b, medium, 0.0);
        let pol = arr.polarization;
        let terms: Vec<_> = e_terms(pol).iter().chain(h_terms(pol)).collect();
        assert_eq!(terms.len(), report.terms.len());
        let radius = kernel.support() * b;
        for (t, r) in terms.into_iter().zip(&report.terms) {
            let (g0, g1) = term_residual_stats_periodic(
                &ops,
                t,
                medium.eps,
                medium.mu,
                arr.set(t.target),
                arr.set(t.source),
                radius,
                arr.periodicity,
            );
            assert!(g1.interior_rows > 0 && g1.boundary_rows > 0, "{}", r.term);
            same(&r.grad0, &g0);
            same(&r.grad1, &g1);
        }
    }

    #[test]
    fn chunked_report_equals_the_row_by_row_check_on_a_lattice() {
        // 3-D Yee, 24³ cells: more rows than one chunk in every block.
        let arr = Arrangement::lattice(
            Layout::Yee,
            Polarization::ThreeD,
            &[24, 24, 24],
            0.1,
            &[0.0; 3],
        )
        .expect("lattice");
        assert!(arr.lattice_sources().is_some());
        report_is_the_row_by_row_check(&arr);
    }

    #[test]
    fn chunked_report_equals_the_row_by_row_check_on_jittered_particles() {
        let mut arr =
            Arrangement::lattice(Layout::Yee, Polarization::TMz, &[70, 60], 0.1, &[0.0, 0.0])
                .expect("lattice");
        for (k, set) in arr.sets.iter_mut().enumerate() {
            *set = jitter(set, 0.2, 0.1, 7 + k as u64);
        }
        assert!(arr.lattice_sources().is_none());
        report_is_the_row_by_row_check(&arr);
    }
}
