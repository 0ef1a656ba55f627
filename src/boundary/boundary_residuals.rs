//! Consistency conditions (8) and (9) on the rows at the faces of the domain box,
//! before and after the walls are applied.
//!
//! For each curl term `sign · ∂_a S` of a target T, read from its block of the curl
//! operators as in [`crate::maxwell::term_residual_stats`] (G = block · m/(sign dt),
//! m = ε or μ), row i has the residuals
//!
//! ```text
//! (8)  Σ_j G_a[i,j]                    (exact: 0)
//! (9)  Σ_j (x_j − x_i)_r G_a[i,j] − δ_ar  (exact: 0, r = 1..d)
//! ```
//! with `x_j − x_i` the minimum-image displacement along periodic axes. A row whose
//! support ball (radius = kernel support · b) leaves the bounding box of the source
//! particles is a *face row*. A face row that leaves the box only across periodic
//! faces is *wrapped*: its neighbours were found across the face, so it is an
//! interior row and its residuals are at round-off. The others are *boundary rows*;
//! their truncated sums are reported as assembled (`open`) and after the PEC/PMC
//! faces held their tangential entries at zero (`with_walls`). A held row is left
//! out of `with_walls` and counted in `held_excluded`: its update is overwritten
//! (its row of C_EH or C_HE is zero), so its residual does not act on the fields.

use crate::maxwell::{e_terms, h_terms, row_moments, CurlOperators, CurlRows, CurlTerm};
use crate::operator::RowBuffer;
use crate::particles::{ball_inside, inside_along, Arrangement, LatticeSet};
use rayon::prelude::*;
use serde::Serialize;

/// Max and RMS of (8) and (9) over a set of rows (summed over the curl terms: a row
/// of a component with two terms counts twice).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct RowResiduals {
    /// Rows (per curl term).
    pub rows: usize,
    /// max |(8)|.
    pub grad0_max: f64,
    /// RMS of (8).
    pub grad0_rms: f64,
    /// max |(9)| over the rows and the d components.
    pub grad1_max: f64,
    /// RMS of (9).
    pub grad1_rms: f64,
}

/// Running sums behind a [`RowResiduals`].
#[derive(Debug, Clone, Copy, Default)]
struct RowAccumulator {
    rows: usize,
    values1: usize,
    max0: f64,
    sum0: f64,
    max1: f64,
    sum1: f64,
}

impl RowAccumulator {
    fn push(&mut self, r0: f64, r1: &[f64]) {
        self.rows += 1;
        self.max0 = self.max0.max(r0.abs());
        self.sum0 += r0 * r0;
        for v in r1 {
            self.max1 = self.max1.max(v.abs());
            self.sum1 += v * v;
        }
        self.values1 += r1.len();
    }

    /// The sums over the rows of `self` and then those of `other`.
    fn merge(mut self, other: &RowAccumulator) -> Self {
        self.rows += other.rows;
        self.values1 += other.values1;
        self.max0 = self.max0.max(other.max0);
        self.sum0 += other.sum0;
        self.max1 = self.max1.max(other.max1);
        self.sum1 += other.sum1;
        self
    }

    fn finish(&self) -> RowResiduals {
        let rms = |s: f64, n: usize| if n == 0 { 0.0 } else { (s / n as f64).sqrt() };
        RowResiduals {
            rows: self.rows,
            grad0_max: self.max0,
            grad0_rms: rms(self.sum0, self.rows),
            grad1_max: self.max1,
            grad1_rms: rms(self.sum1, self.values1),
        }
    }
}

/// Rows held at zero by PEC (E) and PMC (H) faces, left out of
/// [`BoundaryResiduals::with_walls`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct HeldRows {
    /// E entries held at zero (PEC faces).
    pub e: usize,
    /// H entries held at zero (PMC faces).
    pub h: usize,
    /// Their rows per curl term (what `open.rows − with_walls.rows` counts).
    pub term_rows: usize,
}

/// (8)/(9) on the face rows of the domain box (see the module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct BoundaryResiduals {
    /// Support radius of the classification (m).
    pub support_radius: f64,
    /// Face rows whose support crosses periodic faces only: interior after the
    /// minimum-image wrap.
    pub wrapped: RowResiduals,
    /// Boundary rows (support crossing a non-periodic face) as assembled, before the
    /// walls.
    pub open: RowResiduals,
    /// The same rows after the walls, held rows excluded.
    pub with_walls: RowResiduals,
    /// Rows held by the walls (their update is overwritten).
    pub held_excluded: HeldRows,
}

/// Which rows a residual pass visits.
struct RowFilter<'a> {
    e_held: &'a [bool],
    h_held: &'a [bool],
}

/// Accumulates (8)/(9) of every curl term over the wrapped and the boundary rows of
/// `ops`; rows marked in `filter` are skipped (and counted in the third value). The
/// terms are visited in parallel, their sums added in term order.
fn face_row_residuals(
    ops: CurlRows<'_>,
    arr: &Arrangement,
    radius: f64,
    eps: f64,
    mu: f64,
    filter: &RowFilter<'_>,
) -> (RowAccumulator, RowAccumulator, usize) {
    let terms: Vec<&CurlTerm> = e_terms(ops.polarization)
        .iter()
        .chain(h_terms(ops.polarization))
        .collect();
    // On an untouched lattice the face rows are found from the sites' coordinates
    // per axis, without a pass over every row of every term.
    let lattice = arr.lattice_sources();
    let per_term: Vec<(RowAccumulator, RowAccumulator, usize)> = terms
        .into_par_iter()
        .map(|term| term_face_rows(&ops, arr, lattice, radius, eps, mu, filter, term))
        .collect();
    per_term.iter().fold(
        (RowAccumulator::default(), RowAccumulator::default(), 0),
        |(w, b, s), (tw, tb, ts)| (w.merge(tw), b.merge(tb), s + ts),
    )
}

/// [`face_row_residuals`] of one curl term (`lattice`: the sites every set was
/// generated as, when it still holds them).
#[allow(clippy::too_many_arguments)]
fn term_face_rows(
    ops: &CurlRows<'_>,
    arr: &Arrangement,
    lattice: Option<&[LatticeSet]>,
    radius: f64,
    eps: f64,
    mu: f64,
    filter: &RowFilter<'_>,
    term: &CurlTerm,
) -> (RowAccumulator, RowAccumulator, usize) {
    let periodicity = arr.periodicity;
    let (mut wrapped, mut boundary, mut skipped) =
        (RowAccumulator::default(), RowAccumulator::default(), 0);
    let electric = term.target.is_electric();
    let (m, material, held) = if electric {
        (ops.c_eh, eps, filter.e_held)
    } else {
        (ops.c_he, mu, filter.h_held)
    };
    let rb = ops.block(term.target).expect("target block");
    let cb = ops.block(term.source).expect("source block");
    let (target, source) = (&arr.sets[rb.set], &arr.sets[cb.set]);
    let dim = target.dim();
    let Some((lo, hi)) = source.bounds() else {
        return (wrapped, boundary, skipped);
    };
    let scale = material / (f64::from(term.sign) * ops.dt);
    let rows = match lattice {
        Some(sites) => lattice_face_rows(&sites[rb.set], radius, lo, hi),
        None => (0..rb.len)
            .filter(|&i| !ball_inside(target.position(i), radius, lo, hi, dim))
            .collect(),
    };
    let mut buffer = RowBuffer::default();
    for i in rows {
        let p = target.position(i);
        if held.get(rb.offset + i).copied().unwrap_or(false) {
            skipped += 1;
            continue;
        }
        let (s0, s1) = row_moments(
            m,
            rb.offset + i,
            p,
            cb,
            scale,
            source,
            &periodicity,
            term.axis,
            &mut buffer,
        );
        if periodicity.ball_inside(p, radius, lo, hi, dim) {
            wrapped.push(s0, &s1[..dim]);
        } else {
            boundary.push(s0, &s1[..dim]);
        }
    }
    (wrapped, boundary, skipped)
}

/// The sites of `sites` whose support ball of `radius` leaves `[lo, hi]`, ascending:
/// exactly the rows [`ball_inside`] rejects, since it tests every axis on its own
/// ([`inside_along`]) and a site's coordinate along axis a depends on its index
/// along a only ([`LatticeSet::coordinate`]), the one the stored positions hold
/// bitwise.
fn lattice_face_rows(sites: &LatticeSet, radius: f64, lo: [f64; 3], hi: [f64; 3]) -> Vec<usize> {
    let counts = sites.counts();
    let inside: Vec<Vec<bool>> = (0..3)
        .map(|a| {
            (0..counts[a])
                .map(|k| {
                    a >= sites.dim() || inside_along(sites.coordinate(a, k), radius, lo[a], hi[a])
                })
                .collect()
        })
        .collect();
    let mut rows = Vec::new();
    let line = counts[0];
    for k2 in 0..counts[2] {
        for k1 in 0..counts[1] {
            let start = (k2 * counts[1] + k1) * line;
            if inside[1][k1] && inside[2][k2] {
                rows.extend((0..line).filter(|&k0| !inside[0][k0]).map(|k0| start + k0));
            } else {
                rows.extend(start..start + line);
            }
        }
    }
    rows
}

/// The face-row residuals of `ops` before the walls: call it before
/// [`hold_tangential_zero`](super::hold_tangential_zero), then pass the result to
/// [`BoundaryResiduals::with_walls`] after it.
pub fn open_boundary_residuals(
    ops: &CurlOperators,
    arr: &Arrangement,
    radius: f64,
    eps: f64,
    mu: f64,
) -> BoundaryResiduals {
    open_boundary_residuals_of_rows(ops.as_rows(), arr, radius, eps, mu)
}

/// [`open_boundary_residuals`] of a pair held in any storage ([`CurlRows`]).
pub fn open_boundary_residuals_of_rows(
    ops: CurlRows<'_>,
    arr: &Arrangement,
    radius: f64,
    eps: f64,
    mu: f64,
) -> BoundaryResiduals {
    let none = RowFilter {
        e_held: &[],
        h_held: &[],
    };
    let (wrapped, open, _) = face_row_residuals(ops, arr, radius, eps, mu, &none);
    BoundaryResiduals {
        support_radius: radius,
        wrapped: wrapped.finish(),
        open: open.finish(),
        with_walls: open.finish(),
        held_excluded: HeldRows::default(),
    }
}

impl BoundaryResiduals {
    /// Adds the residuals of `ops` after the walls held the E entries `e_zero` and the
    /// H entries `h_zero` at zero; those rows are excluded.
    pub fn with_walls(
        mut self,
        ops: &CurlOperators,
        arr: &Arrangement,
        eps: f64,
        mu: f64,
        e_zero: &[usize],
        h_zero: &[usize],
    ) -> Self {
        if e_zero.is_empty() && h_zero.is_empty() {
            // Nothing held: the rows and sums of `open`, which the constructor copied.
            return self;
        }
        let mut e_held = vec![false; ops.e_len()];
        e_zero.iter().for_each(|&i| e_held[i] = true);
        let mut h_held = vec![false; ops.h_len()];
        h_zero.iter().for_each(|&i| h_held[i] = true);
        let filter = RowFilter {
            e_held: &e_held,
            h_held: &h_held,
        };
        let (_, after, skipped) =
            face_row_residuals(ops.as_rows(), arr, self.support_radius, eps, mu, &filter);
        self.with_walls = after.finish();
        self.held_excluded = HeldRows {
            e: e_zero.len(),
            h: h_zero.len(),
            term_rows: skipped,
        };
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::{LatticeArrangement, Layout, Polarization};

    /// The face rows found per axis are the rows the full scan with [`ball_inside`]
    /// rejects, in the same order, on every set of 1-, 2- and 3-D lattices, for
    /// radii below, at and above a spacing, against the bounds of every set.
    #[test]
    fn lattice_face_rows_are_the_rows_the_full_scan_rejects() {
        for (pol, layout, cells) in [
            (Polarization::OneD, Layout::Staggered, vec![9]),
            (Polarization::TMz, Layout::Yee, vec![7, 5]),
            (Polarization::TEz, Layout::Yee, vec![4, 6]),
            (Polarization::ThreeD, Layout::Yee, vec![4, 5, 3]),
        ] {
            let dim = cells.len();
            let lat = LatticeArrangement::new(
                layout,
                pol,
                &cells,
                0.3,
                &vec![-0.2; dim],
                &vec![false; dim],
            )
            .unwrap();
            for target in &lat.sets {
                let set = target.to_particle_set();
                for source in &lat.sets {
                    let (lo, hi) = source.bounds();
                    for radius in [0.1, 0.15, 0.3, 0.45, 0.7] {
                        let scanned: Vec<usize> = (0..set.len())
                            .filter(|&i| !ball_inside(set.position(i), radius, lo, hi, dim))
                            .collect();
                        assert_eq!(
                            lattice_face_rows(target, radius, lo, hi),
                            scanned,
                            "{pol:?} radius {radius}"
                        );
                    }
                }
            }
        }
    }
}
