//! The largest stable time step of the assembled leapfrog pair.
//!
//! Leapfrog `E⁺ = E + A H`, `H⁺ = H + B E⁺` eliminates to `H^{n+1} − 2H^n + H^{n−1} =
//! −K H^n` with `K = −B A`. Each eigenvalue λ of K gives amplification factors z with
//! `z² − (2 − λ) z + 1 = 0`; for real 0 ≤ λ ≤ 4 both lie on the unit circle. With the
//! operators scaled by dt, λ scales with dt², so the step is stable iff
//! `dt < dt_max = 2 dt / √λ_max(K)`.
//!
//! When the pair is skew-adjoint in the energy inner product (`B = −M_H⁻¹ Aᵀ M_E`,
//! `M = diag(ε V)` or `diag(μ V)`: uniform volumes and an even kernel), K is
//! self-adjoint and positive semi-definite in the `M_H` inner product and λ_max is
//! found by Lanczos to near machine precision. Otherwise K is not symmetric: its
//! spectral radius is estimated by power iteration, and complex eigenvalues (which
//! make leapfrog grow for every dt) are not detected by this estimate.

use super::SpmvKernel;
use crate::maxwell::CurlOperators;
use crate::operator::SparseMatrix;
use rand::{Rng, SeedableRng};
use serde::Serialize;

/// Iteration cap of the Lanczos estimate.
const MAX_LANCZOS: usize = 300;

/// Result of [`stable_dt`].
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StabilityEstimate {
    /// Largest stable time step (s).
    pub dt_max: f64,
    /// λ_max of K at the operators' current dt.
    pub lambda_max: f64,
    /// Iterations used.
    pub iterations: usize,
    /// `"lanczos"` or `"power"`.
    pub method: &'static str,
    /// Skew-adjointness defect of the pair (see [`skew_defect`]).
    pub skew_defect: f64,
}

/// Pairs with a relative skew defect below this are treated as skew-adjoint.
const SKEW_TOLERANCE: f64 = 1e-10;

/// `‖C_HE + M_H⁻¹ C_EHᵀ M_E‖_F / ‖C_HE‖_F`: zero for a skew-adjoint pair.
pub fn skew_defect(ops: &CurlOperators, e_weights: &[f64], h_weights: &[f64]) -> f64 {
    let t: SparseMatrix = ops.c_eh.transpose_view().to_csr();
    let (mut diff2, mut norm2) = (0.0, 0.0);
    for (i, &hw) in h_weights.iter().enumerate().take(ops.c_he.rows()) {
        let a = ops.c_he.outer_view(i).expect("row");
        let b = t.outer_view(i).expect("row");
        let (ai, av) = (a.indices(), a.data());
        let (bi, bv) = (b.indices(), b.data());
        let (mut p, mut q) = (0, 0);
        while p < ai.len() || q < bi.len() {
            let (ja, jb) = (
                ai.get(p).copied().unwrap_or(u32::MAX),
                bi.get(q).copied().unwrap_or(u32::MAX),
            );
            let j = ja.min(jb);
            let va = if ja == j { av[p] } else { 0.0 };
            let vb = if jb == j {
                bv[q] * e_weights[j as usize] / hw
            } else {
                0.0
            };
            if ja == j {
                p += 1;
            }
            if jb == j {
                q += 1;
            }
            diff2 += (va + vb) * (va + vb);
            norm2 += va * va;
        }
    }
    if norm2 == 0.0 {
        0.0
    } else {
        (diff2 / norm2).sqrt()
    }
}

/// Estimates `dt_max` for `ops` (see the module docs). `e_weights = ε V_E`,
/// `h_weights = μ V_H` per vector entry.
pub fn stable_dt(ops: &CurlOperators, e_weights: &[f64], h_weights: &[f64]) -> StabilityEstimate {
    let defect = skew_defect(ops, e_weights, h_weights);
    let ke = SpmvKernel::new(&ops.c_eh);
    let kh = SpmvKernel::new(&ops.c_he);
    let mut tmp = vec![0.0; ops.e_len()];
    // K v = −C_HE (C_EH v)
    let mut apply = |v: &[f64], out: &mut [f64]| {
        tmp.iter_mut().for_each(|x| *x = 0.0);
        ke.apply_add(&ops.c_eh, v, &mut tmp);
        out.iter_mut().for_each(|x| *x = 0.0);
        kh.apply_add(&ops.c_he, &tmp, out);
        out.iter_mut().for_each(|x| *x = -*x);
    };
    let n = ops.h_len();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    let start: Vec<f64> = (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let (lambda, iterations, method) = if defect <= SKEW_TOLERANCE {
        let (l, it) = lanczos_max(&mut apply, h_weights, start);
        (l, it, "lanczos")
    } else {
        let (l, it) = power_max(&mut apply, start);
        (l, it, "power")
    };
    StabilityEstimate {
        dt_max: if lambda > 0.0 {
            2.0 * ops.dt / lambda.sqrt()
        } else {
            f64::INFINITY
        },
        lambda_max: lambda,
        iterations,
        method,
        skew_defect: defect,
    }
}

/// Largest eigenvalue of an operator self-adjoint in the inner product
/// `⟨u, v⟩ = Σ w_i u_i v_i`, by Lanczos without reorthogonalisation (extremal Ritz
/// values converge first; spurious copies do not affect the largest one). Stops when
/// the top Ritz value changes by less than 1e-10 relative over 10 iterations, or after `MAX_LANCZOS`
/// iterations: for a dense spectrum the top Ritz value is then within O(1/k²) of
/// the spread of the spectrum below λ_max (a few 1e-6 relative at k = 300).
fn lanczos_max(
    apply: &mut impl FnMut(&[f64], &mut [f64]),
    w: &[f64],
    start: Vec<f64>,
) -> (f64, usize) {
    let n = start.len();
    let dot =
        |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).zip(w).map(|((x, y), z)| x * y * z).sum() };
    let max_iter = n.min(MAX_LANCZOS);
    let mut v = start;
    let nv = dot(&v, &v).sqrt();
    v.iter_mut().for_each(|x| *x /= nv);
    let mut v_prev = vec![0.0; n];
    let mut u = vec![0.0; n];
    let mut alphas = Vec::new();
    let mut betas: Vec<f64> = Vec::new();
    let mut history: Vec<f64> = Vec::new();
    let mut beta = 0.0;
    for k in 0..max_iter {
        apply(&v, &mut u);
        let alpha = dot(&u, &v);
        for i in 0..n {
            u[i] -= alpha * v[i] + beta * v_prev[i];
        }
        alphas.push(alpha);
        let top = tridiagonal_max(&alphas, &betas);
        history.push(top);
        let b = dot(&u, &u).sqrt();
        let converged = history.len() > 10 && {
            let old = history[history.len() - 11];
            (top - old).abs() <= 1e-10 * top.abs()
        };
        if converged || b <= 1e-14 * top.abs().max(1e-300) || k + 1 == max_iter {
            return (top, k + 1);
        }
        betas.push(b);
        std::mem::swap(&mut v_prev, &mut v);
        for i in 0..n {
            v[i] = u[i] / b;
        }
        beta = b;
    }
    (history.last().copied().unwrap_or(0.0), max_iter)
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

/// Spectral radius by power iteration: the growth ‖K v‖/‖v‖ of a normalised iterate,
/// up to 2000 iterations or a relative change below 1e-10 over 20 iterations.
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
