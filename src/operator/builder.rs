//! Assembly of the SPH gradient and interpolation matrices.

use super::SparseMatrix;
use crate::kernel::{with_concrete_kernel, KernelTask, SmoothingKernel};
use crate::neighbours::{neighbour_pairs, NeighbourPairs};
use crate::particles::ParticleSet;
use rayon::prelude::*;
use std::time::Instant;

/// Counts from one assembly.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct AssemblyStats {
    /// Neighbour pairs found (|x_i − x_j| < support · b).
    pub pairs: usize,
    /// Pairs dropped because every entry was below the relative threshold.
    pub dropped: usize,
    /// Stored nonzeros per matrix.
    pub nnz: usize,
    /// Wall time of the neighbour search.
    pub search_seconds: f64,
    /// Wall time of the value computation and CSR fill.
    pub fill_seconds: f64,
}

/// Gradient matrices `G_a` for the requested axes, sharing one sparsity pattern.
#[derive(Debug, Clone)]
pub struct GradientOperator {
    /// The axes, in the order of `matrices`.
    pub axes: Vec<usize>,
    /// `G_a` for each axis in `axes`.
    pub matrices: Vec<SparseMatrix>,
    /// Assembly counts.
    pub stats: AssemblyStats,
}

impl GradientOperator {
    /// The matrix for axis `a`.
    ///
    /// # Panics
    /// If `a` was not assembled.
    pub fn axis(&self, a: usize) -> &SparseMatrix {
        let k = self
            .axes
            .iter()
            .position(|&x| x == a)
            .unwrap_or_else(|| panic!("gradient operator: axis {a} not assembled"));
        &self.matrices[k]
    }
}

/// Assembles SPH sums between a source set S (columns) and a target set T (rows).
///
/// ```text
/// G_a[i, j] = V_j · ∂W(x_i − x_j, b)/∂x_{i,a}      (gradient, derivative w.r.t. target)
/// W[i, j]   = V_j · W(x_i − x_j, b)                 (interpolation, eq. 3)
/// ```
/// so that `(G_a f)_i ≈ ∂f/∂x_a (x_i)` and `(W f)_i ≈ f(x_i)`. This is eq. (4) of the
/// paper with the gradient moved from the source to the target, which removes its
/// minus sign.
///
/// Entries whose magnitude is at most `drop_tolerance` times the largest magnitude in
/// their row are dropped (for the gradient: a pair is kept if any axis keeps it, so
/// the axes share one pattern); with tolerance 0 only exact zeros (the self pair of a
/// gradient) are dropped.
pub struct OperatorBuilder<'k> {
    kernel: &'k dyn SmoothingKernel,
    b: f64,
    drop_tolerance: f64,
}

/// Rows per parallel task.
const CHUNK_ROWS: usize = 2048;

impl<'k> OperatorBuilder<'k> {
    /// A builder for kernel `kernel` and smoothing length `b` (absolute units).
    ///
    /// # Panics
    /// If `b` is not positive and finite.
    pub fn new(kernel: &'k dyn SmoothingKernel, b: f64) -> Self {
        assert!(b.is_finite() && b > 0.0, "operator builder: b = {b}");
        OperatorBuilder {
            kernel,
            b,
            drop_tolerance: 0.0,
        }
    }

    /// Sets the relative drop threshold (see the type docs).
    pub fn drop_tolerance(mut self, tol: f64) -> Self {
        self.drop_tolerance = tol;
        self
    }

    /// Support radius `support · b`.
    pub fn radius(&self) -> f64 {
        self.kernel.support() * self.b
    }

    /// The smoothing length.
    pub fn b(&self) -> f64 {
        self.b
    }

    /// Neighbour pairs of `target` among `source` within the support.
    pub fn pairs(&self, target: &ParticleSet, source: &ParticleSet) -> NeighbourPairs {
        neighbour_pairs(target, source, self.radius())
    }

    /// `G_a(T ← S)` for each axis in `axes`.
    pub fn gradient(
        &self,
        target: &ParticleSet,
        source: &ParticleSet,
        axes: &[usize],
    ) -> GradientOperator {
        let t0 = Instant::now();
        let pairs = self.pairs(target, source);
        let search_seconds = t0.elapsed().as_secs_f64();
        let (matrices, mut stats) = self.gradient_from_pairs(target, source, axes, &pairs);
        stats.search_seconds = search_seconds;
        GradientOperator {
            axes: axes.to_vec(),
            matrices,
            stats,
        }
    }

    /// `G_a(T ← S)` from precomputed pairs.
    pub fn gradient_from_pairs(
        &self,
        target: &ParticleSet,
        source: &ParticleSet,
        axes: &[usize],
        pairs: &NeighbourPairs,
    ) -> (Vec<SparseMatrix>, AssemblyStats) {
        with_concrete_kernel(
            self.kernel,
            KernelFill {
                builder: self,
                target,
                source,
                pairs,
                sum: PairSum::Gradient(axes),
            },
        )
    }

    /// `W(T ← S)` (single matrix).
    pub fn interpolation(
        &self,
        target: &ParticleSet,
        source: &ParticleSet,
    ) -> (SparseMatrix, AssemblyStats) {
        let t0 = Instant::now();
        let pairs = self.pairs(target, source);
        let search_seconds = t0.elapsed().as_secs_f64();
        let task = KernelFill {
            builder: self,
            target,
            source,
            pairs: &pairs,
            sum: PairSum::Interpolation,
        };
        let (mut m, mut stats) = with_concrete_kernel(self.kernel, task);
        stats.search_seconds = search_seconds;
        (m.pop().expect("one matrix"), stats)
    }

    /// Computes `k` values per pair, applies the drop rule and builds `k` CSR matrices
    /// with one shared pattern. Parallel over chunks of rows.
    fn fill(
        &self,
        rows: usize,
        cols: usize,
        k: usize,
        pairs: &NeighbourPairs,
        entry: impl Fn(usize, usize, &mut [f64]) + Sync,
    ) -> (Vec<SparseMatrix>, AssemblyStats) {
        let t0 = Instant::now();
        let tol = self.drop_tolerance;
        struct Chunk {
            counts: Vec<usize>,
            indices: Vec<u32>,
            values: Vec<Vec<f64>>,
            dropped: usize,
        }
        let chunks: Vec<Chunk> = (0..rows.div_ceil(CHUNK_ROWS))
            .into_par_iter()
            .map(|c| {
                let range = c * CHUNK_ROWS..((c + 1) * CHUNK_ROWS).min(rows);
                let mut out = Chunk {
                    counts: Vec::with_capacity(range.len()),
                    indices: Vec::new(),
                    values: vec![Vec::new(); k],
                    dropped: 0,
                };
                let mut row_vals: Vec<f64> = Vec::new();
                for i in range {
                    let srcs = pairs.row(i);
                    row_vals.clear();
                    row_vals.resize(srcs.len() * k, 0.0);
                    let mut row_max = 0.0f64;
                    for (n, &j) in srcs.iter().enumerate() {
                        let e = &mut row_vals[n * k..(n + 1) * k];
                        entry(i, j as usize, e);
                        for v in e.iter() {
                            row_max = row_max.max(v.abs());
                        }
                    }
                    let threshold = tol * row_max;
                    let before = out.indices.len();
                    for (n, &j) in srcs.iter().enumerate() {
                        let e = &row_vals[n * k..(n + 1) * k];
                        let keep = e.iter().any(|v| v.abs() > threshold);
                        if keep {
                            out.indices.push(j);
                            for (m, v) in e.iter().enumerate() {
                                out.values[m].push(*v);
                            }
                        } else {
                            out.dropped += 1;
                        }
                    }
                    out.counts.push(out.indices.len() - before);
                }
                out
            })
            .collect();
        let nnz: usize = chunks.iter().map(|c| c.indices.len()).sum();
        let mut indptr = Vec::with_capacity(rows + 1);
        indptr.push(0usize);
        let mut indices = Vec::with_capacity(nnz);
        let mut values: Vec<Vec<f64>> = (0..k).map(|_| Vec::with_capacity(nnz)).collect();
        let mut dropped = 0;
        for c in chunks {
            for n in c.counts {
                indptr.push(indptr.last().unwrap() + n);
            }
            indices.extend_from_slice(&c.indices);
            for (dst, src) in values.iter_mut().zip(&c.values) {
                dst.extend_from_slice(src);
            }
            dropped += c.dropped;
        }
        let matrices = values
            .into_iter()
            .map(|v| SparseMatrix::new((rows, cols), indptr.clone(), indices.clone(), v))
            .collect();
        let stats = AssemblyStats {
            pairs: pairs.len(),
            dropped,
            nnz,
            search_seconds: 0.0,
            fill_seconds: t0.elapsed().as_secs_f64(),
        };
        (matrices, stats)
    }
}

/// Which kernel sum a [`KernelFill`] evaluates per pair (i, j):
/// `Gradient`: `G_a[i, j] = V_j ∂W(x_i − x_j, b)/∂x_{i,a}` for each listed axis;
/// `Interpolation`: `W[i, j] = V_j W(|x_i − x_j|, b)`.
enum PairSum<'a> {
    Gradient(&'a [usize]),
    Interpolation,
}

/// [`OperatorBuilder::gradient_from_pairs`] and [`OperatorBuilder::interpolation`] on the
/// concrete kernel type ([`with_concrete_kernel`]).
struct KernelFill<'a> {
    builder: &'a OperatorBuilder<'a>,
    target: &'a ParticleSet,
    source: &'a ParticleSet,
    pairs: &'a NeighbourPairs,
    sum: PairSum<'a>,
}

impl KernelTask for KernelFill<'_> {
    type Output = (Vec<SparseMatrix>, AssemblyStats);

    fn run<K: SmoothingKernel + ?Sized>(self, kernel: &K) -> Self::Output {
        let KernelFill {
            builder,
            target,
            source,
            pairs,
            sum,
        } = self;
        let dim = target.dim();
        let b = builder.b;
        let vol = source.volumes();
        let (rows, cols) = (target.len(), source.len());
        match sum {
            PairSum::Gradient(axes) => {
                let entry = |i: usize, j: usize, out: &mut [f64]| {
                    let p = target.position(i);
                    let q = source.position(j);
                    let dx = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                    let g = kernel.gradient(dx, b, dim);
                    for (o, &a) in out.iter_mut().zip(axes) {
                        *o = vol[j] * g[a];
                    }
                };
                builder.fill(rows, cols, axes.len(), pairs, entry)
            }
            PairSum::Interpolation => {
                let entry = |i: usize, j: usize, out: &mut [f64]| {
                    let p = target.position(i);
                    let q = source.position(j);
                    let r2: f64 = (0..dim).map(|a| (p[a] - q[a]) * (p[a] - q[a])).sum();
                    out[0] = vol[j] * kernel.value(r2.sqrt(), b, dim);
                };
                builder.fill(rows, cols, 1, pairs, entry)
            }
        }
    }
}
