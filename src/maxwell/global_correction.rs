//! The global, skew-compatible correction of the curl operators (scene key
//! `kernel.correction = "global"`).
//!
//! # The problem it solves
//! On irregular particles the plain SPH sums are skew-adjoint (stable, energy
//! conserving) but not consistent, and the row-wise correction
//! ([`super::correct_curl`]) is consistent but breaks the skew structure and blows up.
//! Here the pair is corrected as one object. For every curl term pair, i.e. an E
//! component e, an H component h and an axis a with `∂_t e ∝ ∂_a h` and
//! `∂_t h ∝ ∂_a e`, the unknowns are the values `G_ik` of the E←H gradient on the SPH
//! pattern, and the H←E gradient is *defined* as its negative adjoint
//!
//! ```text
//! D = −M_H⁻¹ Gᵀ M_E,    D_ki = −(V_i / W_k) G_ik,
//! ```
//! (V_i, W_k the E and H volumes; ε and μ scale rows afterwards), so the leapfrog pair
//! is skew-adjoint in the energy inner product for *any* G ([`super::pair_operators`]).
//! With offsets `d_ik = y_k − x_i` and the monomials `m(d)` of degree ≤ p, both
//! directions are made exact for polynomials of degree ≤ p on the constrained rows:
//!
//! ```text
//! E row i:    Σ_k G_ik m(d_ik)             = ∂_a m(0)      (conditions (8)–(9) for p = 1)
//! H row k:    Σ_i (V_i/W_k) G_ik m(d_ik)   = ∂_a m(0)      (the same for D, using m(−d) = ±m(d))
//! ```
//! Among all such G the one closest to a target G⁰ is taken,
//! `min Σ (G_ik − G⁰_ik)² / ω_ik`; the objective (`kernel.correction_objective`, see
//! [`CorrectionObjective`]) is either the SPH operator with `ω_ik = W(|d_ik|, b)/W(0, b)`
//! (so the change fades out smoothly at the edge of the support) or G⁰ = 0 with a
//! steep weight that favours the nearest neighbours along the derivative's axis. With the constraints written as
//! `C g = r`, the solution is `g = g⁰ + Ω Cᵀ λ` with the sparse symmetric positive
//! definite system `(C Ω Cᵀ) λ = r − C g⁰`, whose unknowns are one multiplier vector of
//! q = dim(monomials) entries per constrained E row and per constrained H row; it is
//! factored with faer's sparse Cholesky (supernodal, AMD ordering).
//!
//! Offsets are minimum-image displacements along the periodic axes of the arrangement,
//! along which no row is free (the argument below needs a global linear function,
//! which a periodic axis does not have). Rows whose support reaches outside the
//! particles' bounding box along a non-periodic axis are left free: a
//! skew-adjoint pair with no boundary term cannot be exact for constants and linear
//! functions on every row (take u = 1, v = x_a in `uᵀ M_E C_EH v = −vᵀ M_H C_HE u`), and the
//! boundary rows absorb that mismatch, as the boundary closure of a
//! summation-by-parts operator does. Degree p = 1 is the first-order consistency of the
//! paper's (8)–(9) on both sides; p = 2 also cancels the quadratic moment, so the local
//! truncation error on irregular particles is O(h²) instead of O(h).
//!
//! Relatives: Chiu, Wang, Hu, Jameson, SIAM J. Sci. Comput. 34 (2012) A2896
//! (reciprocity and consistency of meshless operators); Kwan & Chan, arXiv:2411.03411
//! (graph-Laplacian SBP operators on point clouds, without linear exactness); Hicken,
//! Yan, Kaur, arXiv:2409.00809 (CloudSBP); Trask, Bochev, Perego, arXiv:1903.04621.

use super::{e_terms, negative_adjoint, CorrectionObjective, CurlOperators};
use crate::error::{Error, Result};
use crate::kernel::SmoothingKernel;
use crate::particles::{Arrangement, Periodicity};
use faer::sparse::{SparseColMat, Triplet};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Largest polynomial degree the correction can impose.
pub const MAX_DEGREE: usize = 3;

/// What [`correct_curl_global`] did.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct GlobalCorrectionReport {
    /// Polynomial degree p made exact.
    pub degree: usize,
    /// The objective (`kernel.correction_objective`): `"sph"` or `"compact"`.
    pub objective: &'static str,
    /// Curl term pairs corrected.
    pub blocks: usize,
    /// E rows constrained (summed over the blocks).
    pub constrained_rows: usize,
    /// H rows (columns of G) constrained.
    pub constrained_columns: usize,
    /// E and H rows left free (their support reaches the edge).
    pub free_rows: usize,
    /// Unknown values of G (nonzeros corrected).
    pub values: usize,
    /// Multipliers, the size of the constraint systems summed over the blocks.
    pub multipliers: usize,
    /// Nonzeros of the systems (both triangles), whether stored or applied matrix-free.
    pub system_nnz: usize,
    /// Wall time of the correction (s).
    pub seconds: f64,
    /// Largest constraint violation after the correction, over constrained E rows.
    pub row_residual: f64,
    /// Largest constraint violation after the correction, over constrained H rows.
    pub column_residual: f64,
    /// ‖G − G_SPH‖ / ‖G_SPH‖ (Frobenius) over all blocks, G_SPH the SPH sums.
    pub relative_change: f64,
    /// Blocks whose system was singular to working precision and was solved with the
    /// relative ridge 1e-14 on its diagonal (see [`correct_curl_global`]).
    pub ridged_blocks: usize,
    /// Blocks with no free row (periodic along every axis) whose first E row was left
    /// out of the system, its conditions implied by the others (see
    /// `pin_periodic_row` in this module); it still counts in `constrained_rows`, and its
    /// violation in `row_residual`.
    pub pinned_rows: usize,
}

/// On a block where every E row and every H row is constrained (a set periodic along
/// every axis) leaves the first E row unconstrained and returns true.
///
/// There the translation-invariant multipliers `α_i(d) = V_i ψ_m(d)` on E rows and
/// `β_k(d) = −W_k ψ_m(d)` on H rows, one pair per monomial ψ_m, cancel on every entry
/// (the near-null vectors of [`RIDGE`] with Φ(x, y) = ψ_m(y − x), which stay
/// periodic), and no free edge row holds them: they are exactly null, the constraints
/// are dependent and the plain Cholesky factorisation meets a zero pivot. Each of them
/// is non-zero on every E row's multipliers, so dropping one E row's `q` conditions
/// removes the null space; those conditions are implied by the others whenever the
/// right-hand side is orthogonal to the null vectors, `Σ_i V_i = Σ_k W_k` for the
/// degree-1 condition along the derivative's axis (true of nominal volumes on a
/// periodic lattice, jittered or not). The operators' own residuals, every row
/// included, are in the assembly report's terms as for any other scene.
fn pin_periodic_row(e_free: &mut [bool], h_free: &[bool]) -> bool {
    let all_constrained = e_free.iter().chain(h_free).all(|free| !free);
    if all_constrained && !e_free.is_empty() {
        e_free[0] = true;
    }
    all_constrained && !e_free.is_empty()
}

/// Relative ridge `μ = RIDGE · max_m S_mm` added to the diagonal of a constraint system
/// of degree p ≥ 2, or of the compact objective, that the plain Cholesky factorisation
/// refuses (a non-positive pivot; at p = 1 with the SPH objective that stays an error).
/// The systems
/// carry near-null vectors: for every polynomial Φ(x, y) of degree ≤ p the multipliers
/// `α_i(d) = V_i Φ(x_i, x_i + d)` on E rows and `β_k(d) = −W_k Φ(y_k − d, y_k)` on H rows
/// cancel on every entry whose E and H rows are both constrained
/// (`α_i(d_ik) + (V_i/W_k) β_k(d_ik) = 0`), so only the free edge rows keep them from
/// being null. For p ≥ 2 their eigenvalues fall below rounding on sets of a few
/// hundred particles; at p = 1 the compact objective's weights (down to e^{−30}) leave
/// them as weakly held on a 400² lattice. The ridge solves `(S + μ I) λ = r` instead, i.e. imposes the
/// constraints in the least-squares sense with weight 1/μ (Tikhonov). Along those
/// directions the right-hand side is `Σ_i V_i ∂_yΦ(x_i, x_i) + Σ_k W_k ∂_xΦ(y_k, y_k)`,
/// a boundary term when both quadratures are exact
/// ([`crate::particles::quadrature_volumes`]). The residuals actually reached are
/// reported (`row_residual`, `column_residual`).
pub const RIDGE: f64 = 1e-14;

/// Exponent tuples of the monomials of degree ≤ `degree` in `dim` variables, degree 0
/// first; the index of `x_a` (degree 1 on axis a) is `1 + a`.
pub fn monomials(dim: usize, degree: usize) -> Vec<[u8; 3]> {
    let mut out = Vec::new();
    for total in 0..=degree {
        let mut push = |e: [u8; 3]| out.push(e);
        match dim {
            1 => push([total as u8, 0, 0]),
            2 => {
                for ex in (0..=total).rev() {
                    push([ex as u8, (total - ex) as u8, 0]);
                }
            }
            _ => {
                for ex in (0..=total).rev() {
                    for ey in (0..=total - ex).rev() {
                        push([ex as u8, ey as u8, (total - ex - ey) as u8]);
                    }
                }
            }
        }
    }
    out
}

/// The monomial values `m(d)` for the exponents `exps` into `out`.
fn monomial_values(exps: &[[u8; 3]], d: [f64; 3], out: &mut [f64]) {
    for (o, e) in out.iter_mut().zip(exps) {
        *o = d[0].powi(e[0] as i32) * d[1].powi(e[1] as i32) * d[2].powi(e[2] as i32);
    }
}

/// Whether a particle at `p` has its whole support (radius `r`) inside the box along
/// every non-periodic axis (a periodic axis has no edge).
fn interior(
    p: [f64; 3],
    dim: usize,
    lo: [f64; 3],
    hi: [f64; 3],
    r: f64,
    periodicity: &Periodicity,
) -> bool {
    (0..dim).all(|a| periodicity.is_periodic(a) || (p[a] - lo[a] >= r && hi[a] - p[a] >= r))
}

/// The bounding box of every set of the arrangement.
fn bounding_box(arr: &Arrangement) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for s in &arr.sets {
        if let Some((a, b)) = s.bounds() {
            for d in 0..3 {
                lo[d] = lo[d].min(a[d]);
                hi[d] = hi[d].max(b[d]);
            }
        }
    }
    (lo, hi)
}

/// One E←H gradient block as a list of entries grouped by E row.
struct Block {
    /// Per E row (local index), the range of its entries in `cols`/`pos`.
    row_ptr: Vec<usize>,
    /// Local H index of each entry.
    cols: Vec<usize>,
    /// Position of each entry in `c_eh.data()`.
    pos: Vec<usize>,
}

/// Applies the global correction of degree `degree` (1 ≤ degree ≤ [`MAX_DEGREE`]) to
/// every E←H term of `ops` and rebuilds `C_HE = −M_H⁻¹ C_EHᵀ M_E` from the result
/// (`e_weights = ε V_E`, `h_weights = μ V_H`). `objective`, `kernel` and `b` give the
/// target and the weights ω of the least-squares distance; `eps` is the permittivity
/// folded into the E rows.
///
/// A system of degree ≥ 2, or of the compact objective at any degree, that the plain
/// Cholesky factorisation refuses is solved again with the relative ridge `RIDGE` =
/// 1e-14 on its diagonal (its near-null vectors are described there) and counted in
/// [`GlobalCorrectionReport::ridged_blocks`].
///
/// Errors name the row that makes the constraint system infeasible (too few
/// neighbours or a degenerate spread of them) with its position and neighbour count.
#[allow(clippy::too_many_arguments)]
pub fn correct_curl_global(
    ops: &mut CurlOperators,
    arr: &Arrangement,
    kernel: &dyn SmoothingKernel,
    b: f64,
    eps: f64,
    e_weights: &[f64],
    h_weights: &[f64],
    degree: usize,
    objective: CorrectionObjective,
) -> Result<GlobalCorrectionReport> {
    if !(1..=MAX_DEGREE).contains(&degree) {
        return Err(Error::scene(
            "kernel.correction_degree",
            format!("must be 1, 2 or 3, got {degree}"),
        ));
    }
    let t0 = Instant::now();
    let pol = ops.polarization;
    let dim = pol.dim();
    let exps = monomials(dim, degree);
    let q = exps.len();
    let radius = kernel.support() * b;
    let (lo, hi) = bounding_box(arr);
    let periodic = arr.periodicity;
    let h = arr.dx;
    let w0 = kernel.value(0.0, b, dim);
    let mut report = GlobalCorrectionReport {
        degree,
        objective: objective.name(),
        ..Default::default()
    };
    let (mut change2, mut norm2) = (0.0, 0.0);
    for t in e_terms(pol) {
        let rb = ops.block(t.target).expect("target block");
        let cb = ops.block(t.source).expect("source block");
        let (xs, ys) = (&arr.sets[rb.set], &arr.sets[cb.set]);
        let factor = f64::from(t.sign) * ops.dt / eps;
        let block = extract_block(ops, rb.offset, rb.len, cb.offset, cb.len);
        let target_index = 1 + t.axis;
        let mut e_free: Vec<bool> = (0..rb.len)
            .map(|i| !interior(xs.position(i), dim, lo, hi, radius, &periodic))
            .collect();
        let h_free: Vec<bool> = (0..cb.len)
            .map(|k| !interior(ys.position(k), dim, lo, hi, radius, &periodic))
            .collect();
        let pinned = pin_periodic_row(&mut e_free, &h_free);
        report.pinned_rows += usize::from(pinned);
        let e_id = numbering(&e_free);
        let h_id = numbering(&h_free);
        let n_e = e_id.iter().flatten().count();
        let n_h = h_id.iter().flatten().count();
        // A pinned row counts as constrained: its conditions are implied, and its
        // residual is measured below with the others.
        report.constrained_rows += n_e + usize::from(pinned);
        report.constrained_columns += n_h;
        report.free_rows += rb.len - n_e - usize::from(pinned) + cb.len - n_h;
        report.values += block.cols.len();
        report.blocks += 1;
        let n = q * (n_e + n_h);
        if n == 0 {
            continue;
        }
        let data = ops.c_eh.data();
        // Per entry: ω, ρ = V_i/W_k, the SPH value h·G_SPH, and the monomials of d/h.
        let entries = block.cols.len();
        let mut omega = vec![0.0; entries];
        let mut rho = vec![0.0; entries];
        let mut sph = vec![0.0; entries];
        let mut psi = vec![0.0; entries * q];
        let (vx, vy) = (xs.volumes(), ys.volumes());
        for (i, &v_i) in vx.iter().enumerate().take(rb.len) {
            let p = xs.position(i);
            for n in block.row_ptr[i]..block.row_ptr[i + 1] {
                let k = block.cols[n];
                let y = periodic.displacement(ys.position(k), p, dim);
                let d = [y[0] / h, y[1] / h, y[2] / h];
                let r = (y[0].powi(2) + y[1].powi(2) + y[2].powi(2)).sqrt();
                omega[n] = objective.weight(kernel, r, b, dim, w0, d, t.axis);
                rho[n] = v_i / vy[k];
                sph[n] = data[block.pos[n]] / factor * h;
                monomial_values(&exps, d, &mut psi[n * q..(n + 1) * q]);
            }
        }
        let g0 = if objective.starts_from_sph() {
            sph.clone()
        } else {
            vec![0.0; entries]
        };
        let system = System::new(q, &block, &e_id, &h_id, n_e, n_h, omega, rho, psi);
        check_local_feasibility(&system.diag, q, &e_id, &h_id, n_e, &block, cb.len).map_err(
            |(electric, index, count)| {
                let (name, other, set, p) = if electric {
                    (t.target.name(), t.source.name(), rb.set, xs.position(index))
                } else {
                    (t.source.name(), t.target.name(), cb.set, ys.position(index))
                };
                infeasible(name, other, &particle_label(arr, set, index), p, count, q)
            },
        )?;
        let mut rhs = vec![0.0; n];
        for m in 0..n / q {
            rhs[m * q + target_index] = 1.0;
        }
        let applied = system.constraint_sums(&g0);
        for (r, a) in rhs.iter_mut().zip(&applied) {
            *r -= a;
        }
        report.multipliers += n;
        let lambda = system
            .solve_direct(&rhs, 0.0)
            .or_else(|e| {
                if degree < 2 && objective.starts_from_sph() && !pinned {
                    // With kernel weights no near-null vector of degree 1 falls below
                    // rounding (README): a refused factorisation means conditions that
                    // truly conflict. The compact objective's weights span e^{-30}, which
                    // pushes them below rounding on large sets (a 400² lattice). A
                    // periodic lattice keeps null vectors of its symmetry after the
                    // pin (`pin_periodic_row`), consistent ones: it takes the ridge.
                    return Err(e);
                }
                report.ridged_blocks += 1;
                system.solve_direct(&rhs, RIDGE)
            })
            .map_err(|e| {
                let why = match e {
                    FactorFailure::Pivot { group } => {
                        let (name, set, index, p) = if group < n_e {
                            let i = position_of(&e_id, group);
                            (t.target.name(), rb.set, i, xs.position(i))
                        } else {
                            let k = position_of(&h_id, group - n_e);
                            (t.source.name(), cb.set, k, ys.position(k))
                        };
                        format!(
                            "the conditions of the {name} particle at ({:.6}, {:.6}, {:.6}) \
                             ({}) are redundant with or conflict with those of the \
                             particles before it in the elimination order (a non-positive \
                             pivot in the Cholesky factorisation)",
                            p[0],
                            p[1],
                            p[2],
                            particle_label(arr, set, index)
                        )
                    }
                    FactorFailure::OutOfMemory(what) => {
                        format!("out of memory for the {what}")
                    }
                };
                Error::scene(
                    "kernel.correction",
                    format!(
                        "the global correction's constraint system for {} <- {} d/d{} could \
                         not be factored: {why}; choose a larger kernel.b or a lower \
                         kernel.correction_degree",
                        t.target.name(),
                        t.source.name(),
                        super::axis_name(dim, t.axis)
                    ),
                )
            })?;
        report.system_nnz += system.nnz_estimate();
        let g = system.corrected(&g0, &lambda);
        for (a, b) in g.iter().zip(&sph) {
            change2 += (a - b).powi(2);
            norm2 += b * b;
        }
        let data = ops.c_eh.data_mut();
        for (&p, &v) in block.pos.iter().zip(&g) {
            data[p] = v / h * factor;
        }
        // Residuals recomputed from the values written (scaled back exactly).
        let written: Vec<f64> = block.pos.iter().map(|&p| data[p] / factor * h).collect();
        let sums = system.constraint_sums(&written);
        let violation = |m: usize| -> f64 {
            (0..q)
                .map(|s| {
                    let target = if s == target_index { 1.0 } else { 0.0 };
                    (sums[m * q + s] - target).abs()
                })
                .fold(0.0, f64::max)
        };
        let mut row_res = (0..n_e).map(violation).fold(0.0, f64::max);
        if pinned {
            let mut sums = vec![0.0; q];
            let row = block.row_ptr[0]..block.row_ptr[1];
            for (ps, &v) in system.psi[row.start * q..row.end * q]
                .chunks_exact(q)
                .zip(&written[row])
            {
                for (sum, &p) in sums.iter_mut().zip(ps) {
                    *sum += p * v;
                }
            }
            for (s, sum) in sums.iter().enumerate() {
                let target = if s == target_index { 1.0 } else { 0.0 };
                row_res = row_res.max((sum - target).abs());
            }
        }
        let col_res = (n_e..n_e + n_h).map(violation).fold(0.0, f64::max);
        report.row_residual = report.row_residual.max(row_res);
        report.column_residual = report.column_residual.max(col_res);
    }
    ops.c_he = negative_adjoint(&ops.c_eh, e_weights, h_weights);
    report.relative_change = if norm2 > 0.0 {
        (change2 / norm2).sqrt()
    } else {
        0.0
    };
    report.seconds = t0.elapsed().as_secs_f64();
    Ok(report)
}

/// The index `i` with `ids[i] = Some(id)` (the particle of multiplier group `id`).
///
/// # Panics
/// If no entry holds `id` (groups are numbered from the entries).
fn position_of(ids: &[Option<usize>], id: usize) -> usize {
    ids.iter()
        .position(|&x| x == Some(id))
        .expect("every group has its particle")
}

/// Why [`System::solve_direct`] could not factor its system.
#[derive(Debug, Clone, PartialEq)]
enum FactorFailure {
    /// The first non-positive pivot, at a multiplier of group `group` (its conditions
    /// are linearly dependent on, or conflict with, those eliminated before it).
    Pivot { group: usize },
    /// An allocation of the named part failed.
    OutOfMemory(&'static str),
}

/// Consecutive ids for the constrained (not free) entries.
fn numbering(free: &[bool]) -> Vec<Option<usize>> {
    let mut next = 0;
    free.iter()
        .map(|&f| {
            if f {
                None
            } else {
                next += 1;
                Some(next - 1)
            }
        })
        .collect()
}

/// The entries of the block rows `[r0, r0 + nr)` × columns `[c0, c0 + nc)` of `C_EH`.
fn extract_block(ops: &CurlOperators, r0: usize, nr: usize, c0: usize, nc: usize) -> Block {
    let m = &ops.c_eh;
    let indptr = m.indptr();
    let indptr = indptr.raw_storage();
    let indices = m.indices();
    let (lo, hi) = (c0 as u32, (c0 + nc) as u32);
    let mut row_ptr = Vec::with_capacity(nr + 1);
    row_ptr.push(0);
    let (mut cols, mut pos) = (Vec::new(), Vec::new());
    for i in 0..nr {
        let span = indptr[r0 + i]..indptr[r0 + i + 1];
        let first = span.start + indices[span.clone()].partition_point(|&j| j < lo);
        let last = span.start + indices[span].partition_point(|&j| j < hi);
        cols.extend(indices[first..last].iter().map(|&j| j as usize - c0));
        pos.extend(first..last);
        row_ptr.push(cols.len());
    }
    Block { row_ptr, cols, pos }
}

/// Cholesky of a small dense SPD matrix in place (lower); false if a pivot is not
/// above `rel_tol` times the largest diagonal entry.
fn dense_cholesky_ok(a: &mut [f64], q: usize, rel_tol: f64) -> bool {
    let scale = (0..q).map(|s| a[s * q + s]).fold(0.0f64, f64::max);
    if scale.is_nan() || scale <= 0.0 {
        return false;
    }
    for j in 0..q {
        let mut d = a[j * q + j];
        for k in 0..j {
            d -= a[j * q + k] * a[j * q + k];
        }
        if d.is_nan() || d <= rel_tol * scale {
            return false;
        }
        let d = d.sqrt();
        a[j * q + j] = d;
        for i in j + 1..q {
            let mut s = a[i * q + j];
            for k in 0..j {
                s -= a[i * q + k] * a[j * q + k];
            }
            a[i * q + j] = s / d;
        }
    }
    true
}

/// Refuses a constrained row whose own q × q block is singular: too few neighbours, or
/// neighbours that cannot tell the monomials apart (all on one line, say). The first
/// such row as (true for an E row, its index in its set, the entries in its row).
fn check_local_feasibility(
    diag: &[f64],
    q: usize,
    e_id: &[Option<usize>],
    h_id: &[Option<usize>],
    n_e: usize,
    block: &Block,
    h_len: usize,
) -> std::result::Result<(), (bool, usize, usize)> {
    const REL_TOL: f64 = 1e-10;
    let mut scratch = vec![0.0; q * q];
    for (i, id) in e_id.iter().enumerate() {
        if let Some(m) = id {
            scratch.copy_from_slice(&diag[m * q * q..(m + 1) * q * q]);
            if !dense_cholesky_ok(&mut scratch, q, REL_TOL) {
                return Err((true, i, block.row_ptr[i + 1] - block.row_ptr[i]));
            }
        }
    }
    let mut counts = vec![0usize; h_len];
    for &k in &block.cols {
        counts[k] += 1;
    }
    for (k, id) in h_id.iter().enumerate() {
        if let Some(m) = id {
            let m = n_e + m;
            scratch.copy_from_slice(&diag[m * q * q..(m + 1) * q * q]);
            if !dense_cholesky_ok(&mut scratch, q, REL_TOL) {
                return Err((false, k, counts[k]));
            }
        }
    }
    Ok(())
}

/// How an error names particle `index` of set `set`: its index in the order stepped,
/// and for a set read from a file in another order also its place in the file.
fn particle_label(arr: &Arrangement, set: usize, index: usize) -> String {
    match arr
        .given_order(set)
        .and_then(|given| given.iter().position(|&k| k == index))
    {
        Some(row) => format!(
            "particle {row} of its file, counting from 0; index {index} in the order stepped"
        ),
        None => format!("index {index} in the order stepped"),
    }
}

fn infeasible(comp: &str, other: &str, which: &str, p: [f64; 3], count: usize, q: usize) -> Error {
    Error::scene(
        "kernel.b",
        format!(
            "the global correction is infeasible at the {comp} particle at ({:.6}, {:.6}, \
             {:.6}) ({which}): {count} {other} neighbours in its support cannot fit the {q} \
             polynomial conditions; choose a larger kernel.b",
            p[0], p[1], p[2]
        ),
    )
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The constraint system `S = C Ω Cᵀ` of one block, kept matrix-free: per entry of G its
/// weight ω, volume ratio ρ and monomials ψ = m(d/h); per constrained row the dense
/// q × q diagonal block (for the feasibility check and the block-Jacobi preconditioner).
///
/// Multipliers: q per constrained E row (ids `0..n_e`), then q per constrained H row
/// (ids `n_e..n_e + n_h`). The E row functional of entry (i, k) is ψ, the H row
/// functional ρψ.
struct System {
    q: usize,
    /// Per entry: multiplier group of its E row and of its H row (`usize::MAX`: free).
    e_group: Vec<usize>,
    h_group: Vec<usize>,
    omega: Vec<f64>,
    rho: Vec<f64>,
    psi: Vec<f64>,
    /// Entries of each E row (`row_ptr`), and entries grouped by H row.
    row_ptr: Vec<usize>,
    col_ptr: Vec<usize>,
    col_entries: Vec<usize>,
    n_e: usize,
    /// Dense diagonal blocks, q × q per multiplier group, row-major.
    diag: Vec<f64>,
}

const FREE: usize = usize::MAX;

impl System {
    #[allow(clippy::too_many_arguments)]
    fn new(
        q: usize,
        block: &Block,
        e_id: &[Option<usize>],
        h_id: &[Option<usize>],
        n_e: usize,
        n_h: usize,
        omega: Vec<f64>,
        rho: Vec<f64>,
        psi: Vec<f64>,
    ) -> System {
        let entries = block.cols.len();
        let mut e_group = vec![FREE; entries];
        let mut h_group = vec![FREE; entries];
        for (i, id) in e_id.iter().enumerate() {
            for n in block.row_ptr[i]..block.row_ptr[i + 1] {
                e_group[n] = id.unwrap_or(FREE);
                h_group[n] = h_id[block.cols[n]].map_or(FREE, |k| n_e + k);
            }
        }
        let h_len = h_id.len();
        let mut col_ptr = vec![0usize; h_len + 1];
        for &k in &block.cols {
            col_ptr[k + 1] += 1;
        }
        for k in 0..h_len {
            col_ptr[k + 1] += col_ptr[k];
        }
        let mut fill = col_ptr.clone();
        let mut col_entries = vec![0usize; entries];
        for (n, &k) in block.cols.iter().enumerate() {
            col_entries[fill[k]] = n;
            fill[k] += 1;
        }
        let groups = n_e + n_h;
        let mut diag = vec![0.0; groups * q * q];
        for n in 0..entries {
            let ps = &psi[n * q..(n + 1) * q];
            for (g, scale) in [(e_group[n], 1.0), (h_group[n], rho[n])] {
                if g == FREE {
                    continue;
                }
                let w = omega[n] * scale * scale;
                let d = &mut diag[g * q * q..(g + 1) * q * q];
                for s in 0..q {
                    for u in 0..q {
                        d[s * q + u] += w * ps[s] * ps[u];
                    }
                }
            }
        }
        System {
            q,
            e_group,
            h_group,
            omega,
            rho,
            psi,
            row_ptr: block.row_ptr.clone(),
            col_ptr,
            col_entries,
            n_e,
            diag,
        }
    }

    fn len(&self) -> usize {
        self.diag.len() / self.q
    }

    /// Nonzeros of S: the diagonal blocks and one q × q block per entry coupling a
    /// constrained E row with a constrained H row (twice, both triangles).
    fn nnz_estimate(&self) -> usize {
        let coupled = self
            .e_group
            .iter()
            .zip(&self.h_group)
            .filter(|(e, h)| **e != FREE && **h != FREE)
            .count();
        self.diag.len() + 2 * coupled * self.q * self.q
    }

    /// `C g`: the constraint functionals of the entry values `g`, per multiplier.
    fn constraint_sums(&self, g: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        self.gather(|n| g[n], &mut out);
        out
    }

    /// `out[group] = Σ_entries of the group (ψ or ρψ) · value(entry)`.
    fn gather(&self, value: impl Fn(usize) -> f64 + Sync, out: &mut [f64]) {
        let q = self.q;
        let (e_out, h_out) = out.split_at_mut(self.n_e * q);
        // E rows: the entries of a row are contiguous.
        let rows = self.row_ptr.len() - 1;
        let mut e_rows: Vec<(usize, &mut [f64])> = Vec::with_capacity(self.n_e);
        let mut rest = e_out;
        for i in 0..rows {
            let start = self.row_ptr[i];
            if start < self.row_ptr[i + 1] && self.e_group[start] != FREE {
                let (head, tail) = std::mem::take(&mut rest).split_at_mut(q);
                e_rows.push((i, head));
                rest = tail;
            }
        }
        e_rows.into_par_iter().for_each(|(i, o)| {
            o.iter_mut().for_each(|v| *v = 0.0);
            for n in self.row_ptr[i]..self.row_ptr[i + 1] {
                let v = value(n);
                let ps = &self.psi[n * q..(n + 1) * q];
                for s in 0..q {
                    o[s] += ps[s] * v;
                }
            }
        });
        h_out
            .par_chunks_mut(q)
            .enumerate()
            .for_each(|(_, o)| o.iter_mut().for_each(|v| *v = 0.0));
        let cols = self.col_ptr.len() - 1;
        let mut h_cols: Vec<(usize, &mut [f64])> = Vec::new();
        let mut rest = h_out;
        for k in 0..cols {
            let (a, b) = (self.col_ptr[k], self.col_ptr[k + 1]);
            if a < b && self.h_group[self.col_entries[a]] != FREE {
                let (head, tail) = std::mem::take(&mut rest).split_at_mut(q);
                h_cols.push((k, head));
                rest = tail;
            }
        }
        h_cols.into_par_iter().for_each(|(k, o)| {
            for &n in &self.col_entries[self.col_ptr[k]..self.col_ptr[k + 1]] {
                let v = self.rho[n] * value(n);
                let ps = &self.psi[n * q..(n + 1) * q];
                for s in 0..q {
                    o[s] += ps[s] * v;
                }
            }
        });
    }

    /// `Ω Cᵀ λ` at entry n.
    fn spread(&self, n: usize, lambda: &[f64]) -> f64 {
        let q = self.q;
        let ps = &self.psi[n * q..(n + 1) * q];
        let mut t = 0.0;
        if self.e_group[n] != FREE {
            let g = self.e_group[n];
            t += dot(ps, &lambda[g * q..(g + 1) * q]);
        }
        if self.h_group[n] != FREE {
            let g = self.h_group[n];
            t += self.rho[n] * dot(ps, &lambda[g * q..(g + 1) * q]);
        }
        self.omega[n] * t
    }

    /// `g⁰ + Ω Cᵀ λ`.
    fn corrected(&self, g0: &[f64], lambda: &[f64]) -> Vec<f64> {
        (0..g0.len())
            .into_par_iter()
            .map(|n| g0[n] + self.spread(n, lambda))
            .collect()
    }

    /// Solves `S λ = b` by faer's sparse Cholesky factorisation (lower triangle; AMD
    /// ordering, supernodal). A refused factorisation names the multiplier group of
    /// the first non-positive pivot, mapped back through the ordering.
    ///
    /// `ridge` > 0 adds `ridge · max_m S_mm` to the diagonal (see `RIDGE`).
    fn solve_direct(&self, b: &[f64], ridge: f64) -> std::result::Result<Vec<f64>, FactorFailure> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::solvers::LltError;
        use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymmetricOrdering};
        let q = self.q;
        let n = self.len();
        let mut triplets: Vec<Triplet<usize, usize, f64>> = Vec::new();
        let largest = (0..n).map(|m| self.diag[m * q + m % q]).fold(0.0, f64::max);
        for g in 0..n / q {
            for s in 0..q {
                for u in 0..=s {
                    let shift = if s == u { ridge * largest } else { 0.0 };
                    triplets.push(Triplet::new(
                        g * q + s,
                        g * q + u,
                        self.diag[(g * q + s) * q + u] + shift,
                    ));
                }
            }
        }
        for e in 0..self.omega.len() {
            let (ge, gh) = (self.e_group[e], self.h_group[e]);
            if ge == FREE || gh == FREE {
                continue;
            }
            let ps = &self.psi[e * q..(e + 1) * q];
            let w = self.omega[e] * self.rho[e];
            // gh > ge: the H groups follow the E groups, so this is the lower triangle.
            for s in 0..q {
                for u in 0..q {
                    triplets.push(Triplet::new(gh * q + s, ge * q + u, w * ps[s] * ps[u]));
                }
            }
        }
        let system = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
            .map_err(|_| FactorFailure::OutOfMemory("constraint system"))?;
        drop(triplets);
        // As `sp_cholesky` does it (AMD, default parameters), in its two steps, so
        // that the ordering is at hand to name a failed pivot.
        let symbolic = factorize_symbolic_cholesky(
            system.symbolic(),
            faer::Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|_| FactorFailure::OutOfMemory("symbolic factorisation"))?;
        let par = faer::get_global_parallelism();
        let mut values = Vec::new();
        values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|_| FactorFailure::OutOfMemory("Cholesky factor"))?;
        values.resize(symbolic.len_val(), 0.0);
        let mut scratch = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|_| FactorFailure::OutOfMemory("factorisation workspace"))?;
        let llt = symbolic
            .factorize_numeric_llt(
                &mut values,
                system.as_ref(),
                faer::Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map_err(|e| match e {
                // `index` is the order of the leading minor that is not positive: the
                // pivot at column index − 1 of the permuted system.
                LltError::NonPositivePivot { index } => {
                    let column = index.saturating_sub(1).min(n - 1);
                    let original = match symbolic.perm() {
                        Some(p) => p.arrays().0[column],
                        None => column,
                    };
                    FactorFailure::Pivot {
                        group: original / q,
                    }
                }
            })?;
        drop(system);
        let mut lambda = faer::Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
        let mut scratch = MemBuffer::try_new(symbolic.solve_in_place_scratch::<f64>(1, par))
            .map_err(|_| FactorFailure::OutOfMemory("solve workspace"))?;
        llt.solve_in_place_with_conj(
            faer::Conj::No,
            lambda.as_mut(),
            par,
            MemStack::new(&mut scratch),
        );
        Ok((0..n).map(|i| lambda[(i, 0)]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monomials_are_listed_by_degree_with_the_linear_ones_at_one_plus_axis() {
        assert_eq!(monomials(1, 3).len(), 4);
        assert_eq!(monomials(2, 1), vec![[0, 0, 0], [1, 0, 0], [0, 1, 0]]);
        assert_eq!(monomials(2, 2).len(), 6);
        assert_eq!(monomials(2, 3).len(), 10);
        let m3 = monomials(3, 1);
        assert_eq!(m3, vec![[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]);
        assert_eq!(monomials(3, 2).len(), 10);
    }

    #[test]
    fn a_refused_factorisation_names_a_group_of_the_dependent_conditions() {
        // q = 1 (ψ = 1, ρ = 1): E row 0 and H row 0 hold only the entry (0, 0), so
        // their conditions are the same row of C and S = C Ω Cᵀ is singular; E row 1
        // holds (1, 1) and (1, 2), H row 1 only (1, 1), H row 2 is free, and these
        // two conditions are independent of each other and of the first pair.
        let block = Block {
            row_ptr: vec![0, 1, 3],
            cols: vec![0, 1, 2],
            pos: vec![0, 1, 2],
        };
        let e_id = vec![Some(0), Some(1)];
        let system = |h_id: &[Option<usize>]| {
            let n_h = h_id.iter().flatten().count();
            System::new(
                1,
                &block,
                &e_id,
                h_id,
                2,
                n_h,
                vec![1.0; 3],
                vec![1.0; 3],
                vec![1.0; 3],
            )
        };
        let failure = system(&[Some(0), Some(1), None])
            .solve_direct(&[1.0; 4], 0.0)
            .unwrap_err();
        // Groups: E rows 0, 1 then H rows 2, 3; the dependent pair is {0, 2}.
        match failure {
            FactorFailure::Pivot { group } => assert!(group == 0 || group == 2, "{group}"),
            other => panic!("{other:?}"),
        }
        // Without the duplicate (H row 0 free as well) it factors.
        let system = system(&[None, Some(0), None]);
        assert!(system.solve_direct(&[1.0; 3], 0.0).is_ok());
    }

    #[test]
    fn dense_cholesky_refuses_a_singular_block() {
        let mut a = vec![1.0, 1.0, 1.0, 1.0];
        assert!(!dense_cholesky_ok(&mut a, 2, 1e-10));
        let mut b = vec![2.0, 1.0, 1.0, 2.0];
        assert!(dense_cholesky_ok(&mut b, 2, 1e-10));
    }
}
