//! The largest stable time step of the assembled leapfrog pair.
//!
//! Leapfrog `E⁺ = E + A H`, `H⁺ = H + B E⁺` eliminates to `H^{n+1} − 2H^n + H^{n−1} =
//! −K H^n` with `K = −B A`. Each eigenvalue λ of K gives amplification factors z with
//! `z² − (2 − λ) z + 1 = 0`; for real 0 ≤ λ ≤ 4 both lie on the unit circle. With the
//! operators scaled by dt, λ scales with dt², so the step is stable iff
//! `dt < dt_max = 2 dt / √λ_max(K)`. The E-side matrix `−A B` has the same non-zero
//! eigenvalues; the smaller of the two sides is iterated.
//!
//! When the pair is skew-adjoint in the energy inner product (`B = −M_H⁻¹ Aᵀ M_E`,
//! `M = diag(ε V)` or `diag(μ V)`: uniform volumes and an even kernel, or a paired
//! operator), K is self-adjoint and positive semi-definite in the `M` inner product of
//! its side, and λ_max is enclosed from both sides ([`lambda_bounds`]): the top Lanczos
//! Ritz value θ from below, and from above the smaller of an unconditional norm bound
//! and the residual bound θ + ‖r‖. dt_max is taken from the **upper** bound, so it errs
//! on the stable side. On long vectors the lower bound comes first from a patch of the
//! set ([`patch_lambda_lower`]), at a few percent of the cost of the whole iteration.
//! Otherwise K is not symmetric: its spectral radius is estimated by
//! power iteration (a lower estimate of the radius, so that dt_max is not certified),
//! and complex eigenvalues (which make leapfrog grow for every dt) are not detected by
//! this estimate.

use super::lattice_spectrum::lattice_lambda_max_of_rows;
use super::patch_bound::PatchCompression;
use super::{EntryWeights, SpmvKernel, StencilOperator};
use crate::maxwell::{CurlOperators, CurlRows};
use crate::operator::{RowBuffer, SparseMatrix};
use crate::particles::Arrangement;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::Serialize;

/// Iteration cap of the Lanczos enclosure, whatever the vector length: without
/// reorthogonalisation the iteration may usefully run past n (the top Ritz value keeps
/// converging while copies of it appear), which small sets need to close the gap.
const MAX_LANCZOS: usize = 300;

/// The top Ritz value counts as converged when it moved by at most this, relative,
/// over [`STALL_WINDOW`] iterations.
const RITZ_TOLERANCE: f64 = 1e-6;

/// Iterations over which convergence of the Ritz value and progress of the upper
/// bound are judged.
const STALL_WINDOW: usize = 10;

/// A converged Ritz value stops the iteration once the enclosure gap shrank by less
/// than this factor over [`STALL_WINDOW`] iterations (the upper bound has stopped
/// tightening) and the gap is at most [`TARGET_GAP`] (dt_max proven within 1e-4); a
/// stall with a wider gap iterates on.
const BOUND_PROGRESS: f64 = 0.9;

/// The enclosure counts as closed (to rounding) below this relative gap.
const CLOSED_GAP: f64 = 1e-13;

/// On long vectors (at least [`LONG_VECTORS`] entries, where every iteration is a pass
/// over both operators) the iteration also stops once the norm bound is the active
/// upper bound and the gap is below this: dt_max, taken from the norm bound, is then
/// proven within 1e-4 of the exact value, and further iterations could only raise θ.
const TARGET_GAP: f64 = 2e-4;

/// Vector length from which [`TARGET_GAP`] applies; shorter problems iterate to a
/// closed or stalled enclosure, which costs little.
const LONG_VECTORS: usize = 1 << 16;

/// Result of [`stable_dt`].
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StabilityEstimate {
    /// Largest stable time step (s); from the upper bound on λ_max when `method` is
    /// `"lanczos"`.
    pub dt_max: f64,
    /// λ_max of K at the operators' current dt (the upper bound of
    /// [`LambdaBounds`] for `"lanczos"`).
    pub lambda_max: f64,
    /// Iterations used.
    pub iterations: usize,
    /// `"lattice"` (closed form, see [`super::lattice_lambda_max`]), `"lanczos"` or `"power"`.
    pub method: &'static str,
    /// Skew-adjointness defect of the pair (see [`skew_defect`]).
    pub skew_defect: f64,
    /// Wall time of the estimate (s); 0 for an estimate read from an operator file.
    pub seconds: f64,
}

/// Two-sided bounds on λ_max of K for a skew-adjoint pair (see [`lambda_bounds`]).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LambdaBounds {
    /// The top Ritz value θ: `θ ≤ λ_max`.
    pub lower: f64,
    /// Residual `‖K y − θ y‖_M` of the top Ritz pair (y of unit M-norm).
    pub residual: f64,
    /// The norm bound `max_i (|Q| |P| 1)_i ≥ λ_max` (unconditional).
    pub norm_bound: f64,
    /// `min(norm_bound, lower + residual)`: the value dt_max is taken from.
    pub upper: f64,
    /// Lanczos iterations (operator products `K v`).
    pub iterations: usize,
}

impl LambdaBounds {
    /// `(upper − lower) / upper`: dt_max from `upper` is within half of this of the
    /// exact value (relative), and never above it.
    pub fn relative_gap(&self) -> f64 {
        if self.upper > 0.0 {
            (self.upper - self.lower) / self.upper
        } else {
            0.0
        }
    }
}

/// Pairs with a relative skew defect below this are treated as skew-adjoint.
const SKEW_TOLERANCE: f64 = 1e-10;

/// `‖C_HE + M_H⁻¹ C_EHᵀ M_E‖_F / ‖C_HE‖_F`: zero for a skew-adjoint pair.
///
/// Computed without forming the transpose, in parallel over rows: every entry of C_HE
/// meets its mirror `C_EH[j, i]` (binary search in the sorted row j), and the entries
/// of C_EH without a mirror in C_HE add their own square.
pub fn skew_defect(ops: &CurlOperators, e_weights: &[f64], h_weights: &[f64]) -> f64 {
    skew_defect_of_rows(ops.as_rows(), &e_weights, &h_weights)
}

/// [`skew_defect`] of a pair held in any storage ([`CurlRows`]).
pub fn skew_defect_of_rows(
    ops: CurlRows<'_>,
    e_weights: &dyn EntryWeights,
    h_weights: &dyn EntryWeights,
) -> f64 {
    let (he, eh) = (ops.c_he, ops.c_eh);
    // Per block of rows: the row being read, the mirror row, and their lookup hints,
    // one per place in the row: the k-th entries of consecutive rows of a run have
    // mirror rows one apart, where the storage's hint finds them at once (one hint per
    // component block would alternate between the lines and planes a row reaches).
    #[derive(Default)]
    struct Reader {
        row: RowBuffer,
        mirror: RowBuffer,
        row_hint: usize,
        mirror_hints: Vec<usize>,
    }
    fn hint_of(hints: &mut Vec<usize>, k: usize) -> &mut usize {
        if hints.len() <= k {
            hints.resize(k + 1, 0);
        }
        &mut hints[k]
    }
    // Rows of C_HE: (a_ij + t_ij)² with t_ij = C_EH[j, i] ε V_j / (μ V_i), and ‖C_HE‖².
    let [matched, norm2] = ordered_sums_with(
        he.rows().min(h_weights.entries()),
        Reader::default,
        |rd, i| {
            let (idx, val) = he.row(i, &mut rd.row_hint, &mut rd.row);
            let (mut d2, mut n2) = (0.0, 0.0);
            for (k, (&j, &a)) in idx.iter().zip(val).enumerate() {
                let j = j as usize;
                let hint = hint_of(&mut rd.mirror_hints, k);
                let t = eh
                    .entry(j, i, hint, &mut rd.mirror)
                    .map_or(0.0, |v| v * e_weights.at(j) / h_weights.at(i));
                d2 += (a + t) * (a + t);
                n2 += a * a;
            }
            [d2, n2]
        },
    );
    // Rows of C_EH: entries whose mirror in C_HE is absent.
    let [unmatched] = ordered_sums_with(eh.rows(), Reader::default, |rd, j| {
        let (idx, val) = eh.row(j, &mut rd.row_hint, &mut rd.row);
        let mut d2 = 0.0;
        for (k, (&i, &v)) in idx.iter().zip(val).enumerate() {
            let i = i as usize;
            if i < h_weights.entries() {
                let hint = hint_of(&mut rd.mirror_hints, k);
                if he.entry(i, j, hint, &mut rd.mirror).is_none() {
                    let t = v * e_weights.at(j) / h_weights.at(i);
                    d2 += t * t;
                }
            }
        }
        [d2]
    });
    if norm2 == 0.0 {
        0.0
    } else {
        ((matched + unmatched) / norm2).sqrt()
    }
}

/// Estimates `dt_max` for `ops` (see the module docs). `e_weights = ε V_E`,
/// `h_weights = μ V_H` per vector entry.
///
/// With the `arrangement` the operators were assembled on, a pair that is the
/// nearest-neighbour curl of a lattice its particles lie on gets λ_max in closed form
/// ([`super::lattice_lambda_max`], method `"lattice"`, no iterations); any other pair is
/// estimated as without it.
pub fn stable_dt(
    ops: &CurlOperators,
    e_weights: &[f64],
    h_weights: &[f64],
    arrangement: Option<&Arrangement>,
) -> StabilityEstimate {
    let start = std::time::Instant::now();
    if let Some(estimate) =
        arrangement.and_then(|arr| lattice_stable_dt(ops.as_rows(), &e_weights, &h_weights, arr))
    {
        return estimate;
    }
    let defect = skew_defect(ops, e_weights, h_weights);
    let (lambda, iterations, method) = if defect <= SKEW_TOLERANCE {
        let b = lambda_bounds(ops, e_weights, h_weights);
        (b.upper, b.iterations, "lanczos")
    } else {
        // The H side, as for Lanczos before it took the smaller side: the power
        // estimate of a pair without the skew structure is unchanged.
        let side = Side::h(ops, h_weights);
        let mut apply = side.product();
        let (l, it) = power_max(&mut apply, random_start(side.len()));
        (l, it, "power")
    };
    StabilityEstimate {
        dt_max: dt_from_lambda(ops.dt, lambda),
        lambda_max: lambda,
        iterations,
        method,
        skew_defect: defect,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// The estimate of [`stable_dt`] when the pair `ops`, in any storage, has λ_max in
/// closed form on the lattice of `arrangement` ([`lattice_lambda_max_of_rows`],
/// method `"lattice"`); `None` otherwise, and the caller estimates it on the CSR
/// matrices.
pub fn lattice_stable_dt(
    ops: CurlRows<'_>,
    e_weights: &dyn EntryWeights,
    h_weights: &dyn EntryWeights,
    arrangement: &Arrangement,
) -> Option<StabilityEstimate> {
    let start = std::time::Instant::now();
    let lambda = lattice_lambda_max_of_rows(ops, arrangement)?;
    Some(StabilityEstimate {
        dt_max: dt_from_lambda(ops.dt, lambda),
        lambda_max: lambda,
        iterations: 0,
        method: "lattice",
        skew_defect: skew_defect_of_rows(ops, e_weights, h_weights),
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// `2 dt / √λ` (infinite for λ ≤ 0).
fn dt_from_lambda(dt: f64, lambda: f64) -> f64 {
    if lambda > 0.0 {
        2.0 * dt / lambda.sqrt()
    } else {
        f64::INFINITY
    }
}

/// The seeded random start vector of the iterations (reproducible dt_max): uniform in
/// [−1, 1) on ChaCha8 seeded by `seed_from_u64(0x5eed)`, each entry
/// `u·2 − 1` with `u = f64::from_bits((next_u64 >> 12) | 1.0f64.to_bits()) − 1` — the
/// draw of rand 0.8's `gen_range(-1.0..1.0)` and of `random_range` in rand ≥ 0.9 (on
/// this range rand 0.8's rejection of results ≥ 1 never fires, as `u ≤ 1 − 2⁻⁵²`).
fn random_start(n: usize) -> Vec<f64> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

/// The side of the leapfrog pair that is iterated: `K = −Q P` on vectors of length
/// `P.cols()`, self-adjoint in the inner product with weights `w` when the pair is
/// skew-adjoint. E side: `P = C_HE`, `Q = C_EH`, `w = ε V_E`; H side: `P = C_EH`,
/// `Q = C_HE`, `w = μ V_H`.
struct Side<'a> {
    p: &'a SparseMatrix,
    q: &'a SparseMatrix,
    w: &'a [f64],
}

impl<'a> Side<'a> {
    /// The side with the shorter vectors.
    fn smaller(ops: &'a CurlOperators, e_weights: &'a [f64], h_weights: &'a [f64]) -> Self {
        if ops.e_len() < ops.h_len() {
            Side {
                p: &ops.c_he,
                q: &ops.c_eh,
                w: e_weights,
            }
        } else {
            Side::h(ops, h_weights)
        }
    }

    /// The H side.
    fn h(ops: &'a CurlOperators, h_weights: &'a [f64]) -> Self {
        Side {
            p: &ops.c_eh,
            q: &ops.c_he,
            w: h_weights,
        }
    }

    fn len(&self) -> usize {
        self.p.cols()
    }

    /// `v ↦ Q (P v) = −K v` with the parallel step kernel, on the stencil storage of
    /// P and Q where it cuts their bytes by a quarter (lattices; the products are
    /// bitwise those of CSR, so dt_max does not depend on the choice). The sign is
    /// left to the caller ([`lanczos`] folds it into its first update).
    fn product(&self) -> impl FnMut(&[f64], &mut [f64]) + 'a {
        let (p, q) = (self.p, self.q);
        let (kp, kq) = (SpmvKernel::new(p), SpmvKernel::new(q));
        let stencil = |m: &SparseMatrix| {
            let csr = super::csr_matrix_bytes(m);
            StencilOperator::build_if(m, |op| op.matrix_bytes() <= 0.75 * csr)
        };
        let (sp, sq) = (stencil(p), stencil(q));
        let mut tmp = vec![0.0; p.rows()];
        move |v: &[f64], out: &mut [f64]| {
            match &sp {
                Some(op) => op.apply(&kp, v, &mut tmp),
                None => kp.apply(p, v, &mut tmp),
            };
            match &sq {
                Some(op) => op.apply(&kq, &tmp, out),
                None => kq.apply(q, &tmp, out),
            };
        }
    }

    /// `max_i (|Q| (|P| 1))_i`, an upper bound on every |λ| of K.
    ///
    /// Proof: `|K| ≤ |Q| |P|` entrywise, so by Wielandt's theorem and the monotonicity
    /// of the spectral radius of non-negative matrices `|λ| ≤ ρ(K) ≤ ρ(|K|) ≤
    /// ρ(|Q| |P|)`, and by the Collatz–Wielandt formula `ρ(N) ≤ max_i (N x)_i / x_i`
    /// for any non-negative N and positive x, here x = 1 (R. A. Horn, C. R. Johnson,
    /// *Matrix Analysis*, 2nd ed., Thms. 8.1.18, 8.1.26). It equals the Gershgorin row
    /// bound of K when no products cancel; on a nearest-neighbour (Yee) lattice it is
    /// the unbounded-lattice λ_max, within O(1/N²) of the exact value.
    ///
    /// Returned with the middle one, in index order, of the entries where the row sum
    /// is within 1e-9 of the maximum: where the bound is attained, the seed of the
    /// patch of [`patch_lower_bound`] (on a lattice numbered in cell order, a row near
    /// the centre).
    fn norm_bound(&self) -> (f64, usize) {
        let ones = vec![1.0; self.p.cols()];
        let pa = abs_product(self.p, &ones);
        let sums = abs_product(self.q, &pa);
        let max = sums.par_iter().copied().reduce(|| 0.0, f64::max);
        let near: Vec<usize> = (0..sums.len())
            .filter(|&i| sums[i] >= (1.0 - 1e-9) * max)
            .collect();
        (max, near.get(near.len() / 2).copied().unwrap_or(0))
    }
}

/// `|A| x` for non-negative x, parallel over rows.
fn abs_product(a: &SparseMatrix, x: &[f64]) -> Vec<f64> {
    let ptr = a.indptr();
    let ptr = ptr.raw_storage();
    let (idx, val) = (a.indices(), a.data());
    (0..a.rows())
        .into_par_iter()
        .map(|i| {
            (ptr[i]..ptr[i + 1])
                .map(|k| val[k].abs() * x[idx[k] as usize])
                .sum()
        })
        .collect()
}

/// Two-sided bounds on λ_max of K for a skew-adjoint pair (defect below the
/// tolerance of [`stable_dt`]), by Lanczos in the energy inner product of the smaller
/// side with a seeded random start.
///
/// What is proven, in exact arithmetic (rounding perturbs each bound by
/// O(ε‖K‖); C. C. Paige, *J. Inst. Maths Applics* 18 (1976) 341, shows the computed
/// Ritz values and residuals keep these meanings without reorthogonalisation):
/// - `lower = θ`, the largest eigenvalue of the Lanczos tridiagonal T_k, is a
///   Rayleigh quotient of K, so `θ ≤ λ_max` (Rayleigh–Ritz).
/// - `norm_bound = max_i (|Q| |P| 1)_i ≥ λ_max` unconditionally (see
///   `Side::norm_bound`: Wielandt and Collatz–Wielandt).
/// - `residual = |β_k s_k|` (β_k the next Lanczos coefficient, s_k the last entry of
///   T_k's top unit eigenvector) is `‖K y − θ y‖_M` for the Ritz vector y, and an
///   eigenvalue of K lies in `[θ − ‖r‖, θ + ‖r‖]` (B. N. Parlett, *The Symmetric
///   Eigenvalue Problem*, SIAM 1998, Thm. 4.5.1 and §13.2). `θ + ‖r‖ ≥ λ_max` holds
///   when that eigenvalue is λ_max, i.e. when the start vector is not deficient in
///   the top eigenvector: the condition under which Y. Zhou and R.-C. Li, "Bounding
///   the spectrum of large Hermitian matrices", *Linear Algebra Appl.* 435 (2011)
///   480–493, prove their Lanczos upper bounds of this form. With a random start the
///   probability that Lanczos misses λ_max by a relative ε after k steps is at most
///   `1.648 √n e^{−√ε (2k − 1)}` (J. Kuczyński, H. Woźniakowski, *SIAM J. Matrix
///   Anal. Appl.* 13 (1992) 1094); the tests compare with dense eigen-solves.
/// - `upper = min(norm_bound, θ + ‖r‖)`. On small sets the residual bound closes the
///   enclosure to rounding; on large lattices, where the top of the spectrum is dense
///   and ‖r‖ stays large, the norm bound is within O(1/N²) of λ_max.
///
/// Stops when the enclosure is closed (`relative_gap ≤ 1e-13`), when the top Ritz
/// value has converged to 1e-6 relative over 10 iterations and the gap stopped
/// shrinking (by less than 10 % over those iterations), at an invariant subspace, on
/// vectors of 65 536 entries or more once the norm bound is the active upper bound
/// and the gap is at most 2e-4 (dt_max proven within 1e-4: on a large lattice the top
/// of the spectrum is dense, θ creeps up as O(1/k²) and only the lower bound would
/// improve), or after 300 iterations.
///
/// On sides of 262 144 entries or more, a patch of 65 536 entries around the row where
/// the norm bound is attained is tried first (`patch_bound`): its top Ritz
/// value is a Rayleigh quotient of K, hence also a lower bound on λ_max, and once it
/// is within 2e-4 of the norm bound the result is `lower` = that value, `upper` = the
/// norm bound (`residual` infinite: not computed), with `iterations` the products of
/// the patch. Only when the patch cannot prove the norm bound does the whole side
/// iterate. Either way dt_max comes from a proven upper bound; where the whole side
/// also stops on the norm bound (large lattices, TMz 1000²) it is bitwise the same.
pub fn lambda_bounds(ops: &CurlOperators, e_weights: &[f64], h_weights: &[f64]) -> LambdaBounds {
    let side = Side::smaller(ops, e_weights, h_weights);
    let (norm_bound, seed) = side.norm_bound();
    if side.len() >= PATCH_FROM {
        let patch = PatchCompression::around(side.p, side.q, side.w, seed, PATCH_ROWS);
        let (theta, iterations) = patch_lower_bound(&patch, norm_bound);
        if proves_norm_bound(theta, norm_bound) {
            return LambdaBounds {
                lower: theta,
                residual: f64::INFINITY,
                norm_bound,
                upper: norm_bound,
                iterations,
            };
        }
    }
    whole_side_bounds(&side, norm_bound)
}

/// [`lambda_bounds`] without the patch: the Lanczos enclosure on the whole smaller
/// side, whatever its length (the reference the patch path is checked against).
pub fn whole_side_lambda_bounds(
    ops: &CurlOperators,
    e_weights: &[f64],
    h_weights: &[f64],
) -> LambdaBounds {
    let side = Side::smaller(ops, e_weights, h_weights);
    let (norm_bound, _) = side.norm_bound();
    whole_side_bounds(&side, norm_bound)
}

/// The Lanczos enclosure of [`lambda_bounds`] on the whole of `side`.
fn whole_side_bounds(side: &Side<'_>, norm_bound: f64) -> LambdaBounds {
    let mut apply = side.product();
    lanczos_bounds(&mut apply, side.w, random_start(side.len()), norm_bound)
}

/// True when the lower bound `theta` is within [`TARGET_GAP`] (relative) of a positive
/// norm bound: dt_max from the norm bound is then proven within 1e-4.
fn proves_norm_bound(theta: f64, norm_bound: f64) -> bool {
    norm_bound > 0.0 && norm_bound - theta <= TARGET_GAP * norm_bound
}

/// A lower bound on λ_max of K from a patch: the top Lanczos Ritz value of the
/// compression of K to the `rows` entries of the smaller side first reached by a
/// breadth-first search through the pattern of K from the entry where the norm bound
/// is attained (`patch_bound`), and the iterations taken, with the stopping
/// rule of the patch in [`lambda_bounds`] (which uses it with 65 536 rows on long
/// vectors). For a skew-adjoint pair (as [`lambda_bounds`]).
pub fn patch_lambda_lower(
    ops: &CurlOperators,
    e_weights: &[f64],
    h_weights: &[f64],
    rows: usize,
) -> (f64, usize) {
    let side = Side::smaller(ops, e_weights, h_weights);
    if side.len() == 0 {
        return (0.0, 0);
    }
    let (norm_bound, seed) = side.norm_bound();
    let patch = PatchCompression::around(side.p, side.q, side.w, seed, rows);
    patch_lower_bound(&patch, norm_bound)
}

/// Entries of the patch of [`patch_lower_bound`]: 256² in 2-D, where a patch that
/// size misses λ_max of a lattice by about (π / 512)² ≈ 4e-5 relative.
const PATCH_ROWS: usize = 1 << 16;

/// Vector length from which the patch is tried first (the patch is then at most a
/// quarter of the side, and a failed attempt costs little next to the full Lanczos).
const PATCH_FROM: usize = 4 * PATCH_ROWS;

/// The top Lanczos Ritz value θ of the compression of K to a patch
/// (`patch_bound`) and the iterations taken: a Rayleigh quotient of K, so
/// `θ ≤ λ_max(K)` (see `patch_bound`). Stops once `θ ≥ (1 − 2e-4) · norm_bound`
/// (dt_max from the norm bound is then proven within 1e-4 of the exact value), when θ
/// has converged to 1e-6 relative over 10 iterations below that (the patch is too
/// small to prove the norm bound; the caller falls back to the whole K), at an
/// invariant subspace, or after 300 iterations.
fn patch_lower_bound(patch: &PatchCompression, norm_bound: f64) -> (f64, usize) {
    let mut apply = patch.product();
    let mut thetas: Vec<f64> = Vec::new();
    let last = lanczos(
        &mut apply,
        patch.weights(),
        random_start(patch.len()),
        MAX_LANCZOS,
        false,
        |step| {
            let k = step.iteration;
            thetas.push(step.theta);
            let converged = k >= STALL_WINDOW
                && (step.theta - thetas[k - STALL_WINDOW]).abs()
                    <= RITZ_TOLERANCE * step.theta.abs();
            proves_norm_bound(step.theta, norm_bound) || converged || step.invariant
        },
    );
    last.map_or((0.0, 0), |s| (s.theta, s.iteration + 1))
}

/// `Σ w_i a_i b_i`, reproducible ([`ordered_sums`]; serial with the same blocks and
/// so the same value when not `parallel`).
fn weighted_dot(a: &[f64], b: &[f64], w: &[f64], parallel: bool) -> f64 {
    let term = |i: usize| [a[i] * b[i] * w[i]];
    if parallel {
        ordered_sums(a.len(), term)[0]
    } else {
        block_sums((0..a.len().div_ceil(SUM_BLOCK)).map(|blk| block_sum(blk, a.len(), &term)))[0]
    }
}

/// `f(i, &mut x_i)` for every entry of `x`, then `Σ_i term(i, x_i)` over the updated
/// entries, summed in the blocks and order of [`ordered_sums`] (serially when not
/// `parallel`): bitwise the update followed by that sum, in one pass over `x`.
fn update_and_sum(
    parallel: bool,
    x: &mut [f64],
    f: impl Fn(usize, &mut f64) + Sync,
    term: impl Fn(usize, f64) -> f64 + Sync,
) -> f64 {
    let block = |(blk, chunk): (usize, &mut [f64])| {
        let mut acc = [0.0];
        for (k, e) in chunk.iter_mut().enumerate() {
            let i = blk * SUM_BLOCK + k;
            f(i, e);
            acc[0] += term(i, *e);
        }
        acc
    };
    let partial: Vec<[f64; 1]> = if parallel {
        x.par_chunks_mut(SUM_BLOCK).enumerate().map(block).collect()
    } else {
        x.chunks_mut(SUM_BLOCK).enumerate().map(block).collect()
    };
    block_sums(partial.into_iter())[0]
}

/// Terms summed per block in [`ordered_sums`].
const SUM_BLOCK: usize = 4096;

/// `Σ_{i < n} f(i)` for `K` sums at once, in parallel over fixed blocks of
/// [`SUM_BLOCK`] terms whose partial sums are added in block order: the result does
/// not depend on the number of threads or on how rayon splits the work, so dt_max is
/// bitwise the same from run to run (a rayon `sum` of floats is not: its association
/// follows the work stealing, and the Lanczos stopping rule can then end one iteration
/// earlier or later).
fn ordered_sums<const K: usize>(n: usize, f: impl Fn(usize) -> [f64; K] + Sync) -> [f64; K] {
    ordered_sums_with(n, || (), |_, i| f(i))
}

/// [`ordered_sums`] with a scratch state `S` made by `init` once per block and handed
/// to every term of it.
fn ordered_sums_with<const K: usize, S>(
    n: usize,
    init: impl Fn() -> S + Sync,
    f: impl Fn(&mut S, usize) -> [f64; K] + Sync,
) -> [f64; K] {
    let partial: Vec<[f64; K]> = (0..n.div_ceil(SUM_BLOCK))
        .into_par_iter()
        .map(|block| {
            let mut state = init();
            let mut acc = [0.0; K];
            for i in block * SUM_BLOCK..((block + 1) * SUM_BLOCK).min(n) {
                for (a, t) in acc.iter_mut().zip(f(&mut state, i)) {
                    *a += t;
                }
            }
            acc
        })
        .collect();
    block_sums(partial.into_iter())
}

/// The partial sum of block `block` of [`ordered_sums`].
fn block_sum<const K: usize>(block: usize, n: usize, f: &impl Fn(usize) -> [f64; K]) -> [f64; K] {
    let mut acc = [0.0; K];
    for i in block * SUM_BLOCK..((block + 1) * SUM_BLOCK).min(n) {
        for (a, t) in acc.iter_mut().zip(f(i)) {
            *a += t;
        }
    }
    acc
}

/// The block partial sums of [`ordered_sums`] added in block order.
fn block_sums<const K: usize>(partial: impl Iterator<Item = [f64; K]>) -> [f64; K] {
    let mut total = [0.0; K];
    for p in partial {
        for (a, t) in total.iter_mut().zip(p) {
            *a += t;
        }
    }
    total
}

/// What a stopping rule of [`lanczos`] sees after each iteration.
#[derive(Debug, Clone, Copy)]
struct LanczosStep {
    /// Index of the iteration (0 for the first product).
    iteration: usize,
    /// Top Ritz value θ of the tridiagonal so far.
    theta: f64,
    /// `β_{k+1} |s_k|`: the residual of the top Ritz pair.
    residual: f64,
    /// The Krylov space is invariant (β_{k+1} below 1e-14 θ).
    invariant: bool,
}

/// Lanczos on K in the inner product `⟨u, v⟩ = Σ w_i u_i v_i` (without
/// reorthogonalisation; extremal Ritz values converge first and spurious copies do not
/// affect the largest one), with `apply(v, out)` giving `out = −K v`, calling `stop`
/// after each iteration until it returns true or `max_iter` iterations are done;
/// returns the last step (none for an empty or zero-iteration run).
fn lanczos(
    apply: &mut impl FnMut(&[f64], &mut [f64]),
    w: &[f64],
    start: Vec<f64>,
    max_iter: usize,
    parallel: bool,
    mut stop: impl FnMut(&LanczosStep) -> bool,
) -> Option<LanczosStep> {
    let n = start.len();
    let dot = |a: &[f64], b: &[f64]| weighted_dot(a, b, w, parallel);
    // Equal weights (a lattice in one medium) are not read in every pass.
    let uniform = w.first().copied().filter(|&c| w.iter().all(|&x| x == c));
    let mut v = start;
    let nv = dot(&v, &v).sqrt();
    update(parallel, &mut v, &[], |x, _| *x /= nv);
    let mut v_prev = vec![0.0; n];
    let mut u = vec![0.0; n];
    let mut alphas = Vec::new();
    let mut betas: Vec<f64> = Vec::new();
    let mut beta = 0.0;
    let mut last = None;
    // An empty side has no spectrum.
    let max_iter = if n == 0 { 0 } else { max_iter };
    for k in 0..max_iter {
        apply(&v, &mut u);
        let (alpha, b) = match uniform {
            Some(c) => orthogonalise(parallel, &mut u, &v, &v_prev, beta, |_| c),
            None => orthogonalise(parallel, &mut u, &v, &v_prev, beta, |i| w[i]),
        };
        alphas.push(alpha);
        let theta = tridiagonal_max(&alphas, &betas);
        let step = LanczosStep {
            iteration: k,
            theta,
            residual: b * top_eigenvector_last(&alphas, &betas, theta).abs(),
            invariant: b <= 1e-14 * theta.abs().max(1e-300),
        };
        last = Some(step);
        if stop(&step) {
            break;
        }
        betas.push(b);
        std::mem::swap(&mut v_prev, &mut v);
        update(parallel, &mut v, &u, |x, r| *x = r / b);
        beta = b;
    }
    last
}

/// The two passes of a Lanczos iteration after the product `u = −K v`:
/// `u ← −u − β v_prev` with α = ⟨u, v⟩, then `u ← u − α v` with β' = ‖u‖, the inner
/// products weighted by `weight(i)` and summed as [`weighted_dot`] sums them (bitwise
/// the negation, the updates and the sums done one after the other). Returns (α, β').
fn orthogonalise(
    parallel: bool,
    u: &mut [f64],
    v: &[f64],
    v_prev: &[f64],
    beta: f64,
    weight: impl Fn(usize) -> f64 + Sync,
) -> (f64, f64) {
    let alpha = update_and_sum(
        parallel,
        u,
        |i, x| *x = -*x - beta * v_prev[i],
        |i, x| x * v[i] * weight(i),
    );
    let norm2 = update_and_sum(
        parallel,
        u,
        |i, x| *x -= alpha * v[i],
        |i, x| x * x * weight(i),
    );
    (alpha, norm2.sqrt())
}

/// `f(x_i, y_i)` for every entry of `x` (`y_i = 0` past the end of `y`), in parallel
/// or not: the same values either way.
fn update(parallel: bool, x: &mut [f64], y: &[f64], f: impl Fn(&mut f64, f64) + Sync + Send) {
    let at = |i: usize| y.get(i).copied().unwrap_or(0.0);
    if parallel {
        x.par_iter_mut().enumerate().for_each(|(i, e)| f(e, at(i)));
    } else {
        x.iter_mut().enumerate().for_each(|(i, e)| f(e, at(i)));
    }
}

/// [`lanczos`] on the whole side with the bounds and stopping rule of
/// [`lambda_bounds`].
fn lanczos_bounds(
    apply: &mut impl FnMut(&[f64], &mut [f64]),
    w: &[f64],
    start: Vec<f64>,
    norm_bound: f64,
) -> LambdaBounds {
    let n = start.len();
    let mut thetas: Vec<f64> = Vec::new();
    let mut gaps: Vec<f64> = Vec::new();
    let bounds_of = |s: &LanczosStep| LambdaBounds {
        lower: s.theta,
        residual: s.residual,
        norm_bound,
        upper: norm_bound.min(s.theta + s.residual).max(s.theta),
        iterations: s.iteration + 1,
    };
    let last = lanczos(apply, w, start, MAX_LANCZOS, true, |s| {
        let bounds = bounds_of(s);
        let (k, theta) = (s.iteration, s.theta);
        let gap = bounds.relative_gap();
        thetas.push(theta);
        gaps.push(gap);
        let stalled = k >= STALL_WINDOW && {
            let (t_old, g_old) = (thetas[k - STALL_WINDOW], gaps[k - STALL_WINDOW]);
            (theta - t_old).abs() <= RITZ_TOLERANCE * theta.abs()
                && gap > BOUND_PROGRESS * g_old
                && gap <= TARGET_GAP
        };
        let certified = n >= LONG_VECTORS && gap <= TARGET_GAP && theta + s.residual >= norm_bound;
        gap <= CLOSED_GAP || stalled || s.invariant || certified
    });
    // An empty side has no spectrum: the bounds stay at the norm bound.
    last.as_ref().map_or(
        LambdaBounds {
            lower: 0.0,
            residual: f64::INFINITY,
            norm_bound,
            upper: norm_bound,
            iterations: 0,
        },
        bounds_of,
    )
}

/// Last entry of the unit eigenvector of the symmetric tridiagonal matrix T (diagonal
/// `a`, off-diagonal `b`) for its largest eigenvalue `top`, by inverse iteration with
/// the shift σ just above `top`: T − σI is then negative definite, so its LDLᵀ
/// factorisation needs no pivoting (G. H. Golub, C. F. Van Loan, *Matrix
/// Computations*, 4th ed., §8.2.2 and §4.3.6).
fn top_eigenvector_last(a: &[f64], b: &[f64], top: f64) -> f64 {
    let k = a.len();
    if k == 1 {
        return 1.0;
    }
    let scale = a
        .iter()
        .map(|x| x.abs())
        .chain(b.iter().map(|x| x.abs()))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let sigma = top + 1e-14 * scale;
    // T − σI = L D Lᵀ, L unit lower bidiagonal with subdiagonal l.
    let mut d = vec![0.0; k];
    let mut l = vec![0.0; k];
    d[0] = a[0] - sigma;
    for i in 1..k {
        let prev = if d[i - 1] == 0.0 {
            -f64::EPSILON * scale
        } else {
            d[i - 1]
        };
        l[i] = b[i - 1] / prev;
        d[i] = a[i] - sigma - l[i] * b[i - 1];
    }
    for x in d.iter_mut() {
        if *x == 0.0 {
            *x = -f64::EPSILON * scale;
        }
    }
    let mut z = vec![1.0; k];
    for _ in 0..3 {
        for i in 1..k {
            z[i] -= l[i] * z[i - 1];
        }
        for i in 0..k {
            z[i] /= d[i];
        }
        for i in (0..k - 1).rev() {
            z[i] -= l[i + 1] * z[i + 1];
        }
        let norm = z.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return 1.0;
        }
        z.iter_mut().for_each(|x| *x /= norm);
    }
    z[k - 1]
}

/// Largest eigenvalue of the symmetric tridiagonal matrix (diagonal `a`, off-diagonal
/// `b`) by Sturm-sequence bisection: the number of eigenvalues below x is the number
/// of negative pivots of the LDLᵀ factorisation of T − xI (O(k) per evaluation).
fn tridiagonal_max(a: &[f64], b: &[f64]) -> f64 {
    let k = a.len();
    // Gershgorin bounds.
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..k {
        let r = if i > 0 { b[i - 1].abs() } else { 0.0 } + if i + 1 < k { b[i].abs() } else { 0.0 };
        lo = lo.min(a[i] - r);
        hi = hi.max(a[i] + r);
    }
    let below = |x: f64| -> usize {
        let mut count = 0;
        let mut d = 1.0;
        for i in 0..k {
            let off = if i > 0 { b[i - 1] * b[i - 1] } else { 0.0 };
            d = a[i] - x - if i > 0 { off / d } else { 0.0 };
            if d == 0.0 {
                d = -f64::EPSILON * (x.abs() + 1.0);
            }
            if d < 0.0 {
                count += 1;
            }
        }
        count
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(mid) < k {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Spectral radius by power iteration: the growth ‖K v‖/‖v‖ of a normalised iterate
/// (`apply` may give `±K v`: the norms are the same bitwise), up to 2000 iterations or a relative change below 1e-10 over 20 iterations.
fn power_max(apply: &mut impl FnMut(&[f64], &mut [f64]), start: Vec<f64>) -> (f64, usize) {
    let n = start.len();
    let norm = |a: &[f64]| a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut v = start;
    let nv = norm(&v);
    v.iter_mut().for_each(|x| *x /= nv);
    let mut u = vec![0.0; n];
    let mut history = Vec::new();
    for k in 0..2000 {
        apply(&v, &mut u);
        let g = norm(&u);
        history.push(g);
        if g == 0.0 {
            return (0.0, k + 1);
        }
        if history.len() > 20 {
            let old = history[history.len() - 21];
            if (g - old).abs() <= 1e-10 * g {
                return (g, k + 1);
            }
        }
        for i in 0..n {
            v[i] = u[i] / g;
        }
    }
    let tail = &history[history.len() - 20..];
    (tail.iter().copied().fold(0.0, f64::max), 2000)
}

#[cfg(test)]
mod tests {
    use super::random_start;

    /// The first entries of the start vector as rand 0.8.8 + rand_chacha 0.3.1 drew
    /// them: the dt_max estimates (and the numbers computed from them) do not move.
    #[test]
    fn start_vector_is_that_of_rand_0_8() {
        let want: [f64; 6] = [
            0.20167229839873269,
            0.7922818688766142,
            -0.17764345264370718,
            -0.781627439021376,
            0.8147150691477982,
            0.05540112709132483,
        ];
        for (g, w) in random_start(want.len()).iter().zip(want) {
            assert_eq!(g.to_bits(), w.to_bits(), "{g:e} vs {w:e}");
        }
    }
}
