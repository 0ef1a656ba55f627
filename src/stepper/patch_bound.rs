//! The compression of the leapfrog matrix `K = −Q P` to a patch of its vector entries,
//! whose Lanczos Ritz values are certified lower bounds on λ_max of the whole K.
//!
//! For an index set S of the iterated side and `E_S` the injection that extends a
//! vector on S by zeros, the compression is `K_SS = E_Sᵀ K E_S`. With R the rows of P
//! that have an entry in a column of S (the intermediate entries S reaches),
//! `K_SS = −Q[S, R] P[R, S]` exactly: the columns of P outside S multiply zeros and
//! the rows of P outside R are zero on such vectors. The energy weights are diagonal,
//! so `⟨E_S x, K E_S x⟩_M = ⟨x, K_SS x⟩_{M_S}` with `M_S = M[S, S]`: every Rayleigh
//! quotient of K_SS (in `M_S`) is a Rayleigh quotient of K (in `M`), and for K
//! self-adjoint in `M` the Rayleigh–Ritz principle gives `θ ≤ λ_max(K_SS) ≤ λ_max(K)`
//! for every Lanczos Ritz value θ of K_SS (Cauchy interlacing; R. A. Horn, C. R.
//! Johnson, *Matrix Analysis*, 2nd ed., §4.2–4.3; B. N. Parlett, *The Symmetric
//! Eigenvalue Problem*, SIAM 1998, §10.1). On a lattice whose top eigenvectors are
//! spread over the whole set, a patch of m entries per axis misses λ_max by
//! O((π / 2m)²) relative, so a patch of 2¹⁶ entries in 2-D certifies the norm bound
//! within the 2e-4 that dt_max needs at a few percent of the cost of one product of
//! the whole K per iteration.

use crate::operator::SparseMatrix;
use std::collections::VecDeque;

/// `K_SS = −Q[S, R] P[R, S]` and the weights `w[S]` on a patch S, in local numbering.
#[derive(Debug, Clone)]
pub(super) struct PatchCompression {
    /// Row pointers, local columns (into S) and values of `P[R, S]`.
    p: (Vec<usize>, Vec<u32>, Vec<f64>),
    /// Row pointers, local columns (into R) and values of `Q[S, R]`.
    q: (Vec<usize>, Vec<u32>, Vec<f64>),
    /// `w[S]`.
    weights: Vec<f64>,
}

impl PatchCompression {
    /// The compression of `K = −Q P` to the [`breadth_first_patch`] of `size` entries
    /// around `seed`.
    ///
    /// # Panics
    /// As [`breadth_first_patch`] and [`PatchCompression::on`].
    pub(super) fn around(
        p: &SparseMatrix,
        q: &SparseMatrix,
        w: &[f64],
        seed: usize,
        size: usize,
    ) -> PatchCompression {
        PatchCompression::on(p, q, w, &breadth_first_patch(p, q, seed, size))
    }

    /// The compression `K_SS = −Q[S, R] P[R, S]` of `K = −Q P` to the entries S
    /// (`patch`, ascending and distinct; local entry k is `patch[k]`), R the rows of P
    /// reached from S through Q.
    ///
    /// # Panics
    /// If the shapes of `p`, `q`, `w` disagree, or `patch` is not ascending and
    /// distinct below `p.cols()`.
    pub(super) fn on(
        p: &SparseMatrix,
        q: &SparseMatrix,
        w: &[f64],
        patch: &[usize],
    ) -> PatchCompression {
        let n = p.cols();
        assert!(
            q.rows() == n && q.cols() == p.rows() && w.len() == n,
            "patch compression: P {:?}, Q {:?}, {} weights",
            p.shape(),
            q.shape(),
            w.len()
        );
        assert!(
            patch.windows(2).all(|t| t[0] < t[1]) && patch.last().is_none_or(|&l| l < n),
            "patch compression: entries not ascending below {n}"
        );
        // Local numbers of the patch entries (S) and of the intermediate rows (R).
        let mut local_s = vec![NONE; n];
        let mut local_r = vec![NONE; p.rows()];
        for (k, &i) in patch.iter().enumerate() {
            local_s[i] = k as u32;
        }
        let mut rows_r = Vec::new();
        let mut q_sub = (vec![0usize], Vec::new(), Vec::new());
        for &i in patch {
            let qi = q.outer_view(i).expect("row of Q");
            for (&r, &v) in qi.indices().iter().zip(qi.data()) {
                let r = r as usize;
                if local_r[r] == NONE {
                    local_r[r] = rows_r.len() as u32;
                    rows_r.push(r);
                }
                q_sub.1.push(local_r[r]);
                q_sub.2.push(v);
            }
            q_sub.0.push(q_sub.1.len());
        }
        let mut p_sub = (vec![0usize], Vec::new(), Vec::new());
        for &r in &rows_r {
            let pr = p.outer_view(r).expect("row of P");
            for (&j, &v) in pr.indices().iter().zip(pr.data()) {
                let l = local_s[j as usize];
                if l != NONE {
                    p_sub.1.push(l);
                    p_sub.2.push(v);
                }
            }
            p_sub.0.push(p_sub.1.len());
        }
        PatchCompression {
            p: p_sub,
            q: q_sub,
            weights: patch.iter().map(|&i| w[i]).collect(),
        }
    }

    /// Entries of the patch.
    pub(super) fn len(&self) -> usize {
        self.weights.len()
    }

    /// The weights `w[S]` of the inner product on the patch.
    pub(super) fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// `out = −K_SS v = Q[S, R] (P[R, S] v)` (the sign as [`super::stability`]'s
    /// Lanczos takes it).
    pub(super) fn product(&self) -> impl FnMut(&[f64], &mut [f64]) + '_ {
        let mut tmp = vec![0.0; self.p.0.len() - 1];
        move |v: &[f64], out: &mut [f64]| {
            csr_times(&self.p, v, &mut tmp);
            csr_times(&self.q, &tmp, out);
        }
    }
}

/// Marks an entry without a local number.
const NONE: u32 = u32::MAX;

/// The first `size` entries of the iterated side reached by a breadth-first search
/// from `seed` through the pattern of `K = −Q P` (`i → r` for `Q[i, r] ≠ 0`, `r → j`
/// for `P[r, j] ≠ 0`), ascending. Fewer than `size` when the component of `seed` is
/// smaller.
///
/// # Panics
/// If `seed` is not below `p.cols()`, or `q` is not `p.cols() × p.rows()`.
pub(super) fn breadth_first_patch(
    p: &SparseMatrix,
    q: &SparseMatrix,
    seed: usize,
    size: usize,
) -> Vec<usize> {
    let n = p.cols();
    assert!(
        seed < n && q.rows() == n && q.cols() == p.rows(),
        "patch search: seed {seed}, P {:?}, Q {:?}",
        p.shape(),
        q.shape()
    );
    let mut reached = vec![false; n];
    let mut patch = Vec::with_capacity(size.min(n));
    let mut queue = VecDeque::new();
    if size > 0 {
        reached[seed] = true;
        patch.push(seed);
        queue.push_back(seed);
    }
    'search: while let Some(i) = queue.pop_front() {
        let qi = q.outer_view(i).expect("row of Q");
        for &r in qi.indices() {
            let pr = p.outer_view(r as usize).expect("row of P");
            for &j in pr.indices() {
                let j = j as usize;
                if !reached[j] {
                    if patch.len() == size {
                        break 'search;
                    }
                    reached[j] = true;
                    patch.push(j);
                    queue.push_back(j);
                }
            }
        }
    }
    // Ascending order: the products then walk the source arrays forwards.
    patch.sort_unstable();
    patch
}

/// `out = A x` for a CSR triple (row pointers, columns, values).
fn csr_times(a: &(Vec<usize>, Vec<u32>, Vec<f64>), x: &[f64], out: &mut [f64]) {
    let (ptr, idx, val) = a;
    for (i, o) in out.iter_mut().enumerate() {
        *o = (ptr[i]..ptr[i + 1])
            .map(|k| val[k] * x[idx[k] as usize])
            .sum();
    }
}

#[cfg(test)]
mod tests {
    use super::{breadth_first_patch, PatchCompression};
    use crate::operator::{dense_to_sparse, sparse_to_dense, SparseMatrix};
    use faer::{Mat, Side};
    use rand::{RngExt, SeedableRng};

    /// A random `rows × cols` matrix with about `per_row` entries per row, uniform in
    /// [−1, 1).
    fn random_sparse(
        rng: &mut rand_chacha::ChaCha8Rng,
        rows: usize,
        cols: usize,
        per_row: usize,
    ) -> Mat<f64> {
        let mut d = Mat::zeros(rows, cols);
        for i in 0..rows {
            for _ in 0..per_row {
                let j = rng.random_range(0..cols);
                d[(i, j)] = rng.random_range(-1.0..1.0);
            }
        }
        d
    }

    /// Largest eigenvalue of `K` (square, dense), self-adjoint in the weights `w`: of
    /// the symmetric `W^½ K W^-½`.
    fn dense_lambda_max(k: &Mat<f64>, w: &[f64]) -> f64 {
        let n = w.len();
        let sym = Mat::from_fn(n, n, |i, j| {
            let s = k[(i, j)] * w[i].sqrt() / w[j].sqrt();
            let t = k[(j, i)] * w[j].sqrt() / w[i].sqrt();
            0.5 * (s + t)
        });
        let eig = sym
            .self_adjoint_eigenvalues(Side::Lower)
            .expect("eigenvalues");
        eig.into_iter().fold(f64::NEG_INFINITY, f64::max)
    }

    /// The compression of K as a dense matrix: `K_SS e_k` for every local unit vector
    /// (the negated product).
    fn dense_compression(c: &PatchCompression) -> Mat<f64> {
        let m = c.len();
        let mut apply = c.product();
        let mut out = Mat::zeros(m, m);
        let (mut e, mut col) = (vec![0.0; m], vec![0.0; m]);
        for k in 0..m {
            e[k] = 1.0;
            apply(&e, &mut col);
            e[k] = 0.0;
            for (i, &v) in col.iter().enumerate() {
                out[(i, k)] = -v;
            }
        }
        out
    }

    /// A skew-adjoint pair on random patterns: `P` (m × n), `Q = −W⁻¹ Pᵀ U` with
    /// positive weights W (n) and U (m), so that `K = −Q P = W⁻¹ Pᵀ U P` is
    /// self-adjoint in W. Returns P, Q and W.
    fn skew_pair(seed: u64, n: usize, m: usize) -> (SparseMatrix, SparseMatrix, Vec<f64>) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let p = random_sparse(&mut rng, m, n, 3);
        let w: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..2.0)).collect();
        let u: Vec<f64> = (0..m).map(|_| rng.random_range(0.5..2.0)).collect();
        let q = Mat::from_fn(n, m, |i, r| -p[(r, i)] * u[r] / w[i]);
        (dense_to_sparse(p.as_ref()), dense_to_sparse(q.as_ref()), w)
    }

    #[test]
    fn compression_is_the_submatrix_of_k_on_the_patch() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let (n, m) = (40, 55);
        // Independent random patterns: the identity K_SS = E_Sᵀ K E_S needs no
        // structure of the pair.
        let p = random_sparse(&mut rng, m, n, 3);
        let q = random_sparse(&mut rng, n, m, 4);
        let k = -(&q * &p);
        let w: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..2.0)).collect();
        let (ps, qs) = (dense_to_sparse(p.as_ref()), dense_to_sparse(q.as_ref()));
        let patch: Vec<usize> = (0..n)
            .filter(|_| rng.random_range(0.0..1.0) < 0.4)
            .collect();
        assert!(patch.len() >= 5, "{} entries", patch.len());
        let c = PatchCompression::on(&ps, &qs, &w, &patch);
        assert_eq!(c.len(), patch.len());
        let want_w: Vec<f64> = patch.iter().map(|&i| w[i]).collect();
        assert_eq!(c.weights(), &want_w[..]);
        let got = dense_compression(&c);
        let scale = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| k[(i, j)].abs())
            .fold(0.0, f64::max);
        for (a, &i) in patch.iter().enumerate() {
            for (b, &j) in patch.iter().enumerate() {
                assert!(
                    (got[(a, b)] - k[(i, j)]).abs() <= 1e-14 * scale,
                    "K_SS[{a}, {b}] = {:e}, K[{i}, {j}] = {:e}",
                    got[(a, b)],
                    k[(i, j)]
                );
            }
        }
        // The whole set: K itself.
        let all: Vec<usize> = (0..n).collect();
        let whole = dense_compression(&PatchCompression::on(&ps, &qs, &w, &all));
        assert!((&whole - &k).norm_max() <= 1e-14 * scale);
    }

    #[test]
    fn breadth_first_patch_takes_the_nearest_entries_of_the_pattern() {
        // A path graph: K couples i with i − 1, i, i + 1 (P the difference operator).
        let n = 30;
        let mut d = Mat::zeros(n - 1, n);
        for r in 0..n - 1 {
            d[(r, r)] = -1.0;
            d[(r, r + 1)] = 1.0;
        }
        let p = dense_to_sparse(d.as_ref());
        let q = dense_to_sparse(d.transpose().to_owned().as_ref());
        // From entry 10, five entries: 10, then 9 and 11, then 8 and 12.
        assert_eq!(breadth_first_patch(&p, &q, 10, 5), vec![8, 9, 10, 11, 12]);
        // From an end the search runs one way.
        assert_eq!(breadth_first_patch(&p, &q, 0, 3), vec![0, 1, 2]);
        // More than the component: all of it.
        assert_eq!(
            breadth_first_patch(&p, &q, 4, 100),
            (0..n).collect::<Vec<_>>()
        );
        assert!(breadth_first_patch(&p, &q, 4, 0).is_empty());
    }

    /// Cauchy interlacing: λ_max of every compression is at most λ_max of K, and the
    /// compression to the whole set has λ_max of K.
    #[test]
    fn compressions_never_exceed_lambda_max_of_k() {
        for seed in 0..6 {
            let (n, m) = (48, 60);
            let (p, q, w) = skew_pair(seed, n, m);
            let k = -(&sparse_to_dense(&q) * &sparse_to_dense(&p));
            let top = dense_lambda_max(&k, &w);
            assert!(top > 0.0, "seed {seed}: λ_max {top:e}");
            for (start, size) in [(0, 8), (seed as usize * 7 % n, 20), (n / 2, 35), (3, n)] {
                let c = PatchCompression::around(&p, &q, &w, start, size);
                let top_s = dense_lambda_max(&dense_compression(&c), c.weights());
                println!(
                    "seed {seed}, {} entries: {top_s:.12e} vs λ_max {top:.12e}",
                    c.len()
                );
                assert!(
                    top_s <= top * (1.0 + 1e-12),
                    "seed {seed}, patch of {} from {start}: {top_s:e} above λ_max {top:e}",
                    c.len()
                );
                if c.len() == n {
                    assert!((top_s - top).abs() <= 1e-12 * top, "{top_s:e} vs {top:e}");
                }
            }
        }
    }
}
