//! Assembly of the curl operators C_EH and C_HE from an arrangement and a kernel.

use super::{e_terms, h_terms, ComponentBlock, CurlOperators, CurlTerm};
use crate::kernel::SmoothingKernel;
use crate::operator::{
    gradient_residuals, interior_rows, AssemblyStats, GradientOperator, OperatorBuilder,
    ResidualStats, SparseMatrix,
};
use crate::particles::{Arrangement, Component};
use serde::Serialize;

/// Material constants of a homogeneous medium (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Medium {
    /// Permittivity ε (F/m).
    pub eps: f64,
    /// Permeability μ (H/m).
    pub mu: f64,
}

impl Medium {
    /// Vacuum.
    pub fn vacuum() -> Self {
        Medium {
            eps: crate::units::EPS0,
            mu: crate::units::MU0,
        }
    }

    /// Speed of light in the medium, 1/√(εμ).
    pub fn c(&self) -> f64 {
        1.0 / (self.eps * self.mu).sqrt()
    }
}

/// Consistency of one curl term's derivative: conditions (8) and (9).
#[derive(Debug, Clone, Serialize)]
pub struct TermConsistency {
    /// `"Ez <- Hy d/dx"`.
    pub term: String,
    /// (8).
    pub grad0: ResidualStats,
    /// (9).
    pub grad1: ResidualStats,
}

/// What the assembly did and how consistent the result is.
#[derive(Debug, Clone, Serialize)]
pub struct AssemblyReport {
    /// Per-term consistency.
    pub terms: Vec<TermConsistency>,
    /// Totals over all gradient assemblies.
    pub stats: AssemblyStats,
}

impl AssemblyReport {
    /// Worst interior (9) residual over the terms.
    pub fn worst_interior_grad1(&self) -> f64 {
        self.terms
            .iter()
            .map(|t| t.grad1.interior_max)
            .fold(0.0, f64::max)
    }
}

/// Builds `C_EH = (1/ε) curl` and `C_HE = (1/μ) curl` (time step 1: multiply by dt with
/// [`CurlOperators::set_dt`]) for the components of the arrangement's polarization.
///
/// Each curl term `sign · ∂_a S` of a target component T (see [`e_terms`], [`h_terms`])
/// contributes the block `sign / ε · G_a(T ← S)` (or `/ μ`). Gradients between the same
/// pair of sets are assembled once for all the axes they need. Exact zeros (a pair
/// whose offset is orthogonal to the axis) are not stored.
pub fn assemble_curl(
    arr: &Arrangement,
    kernel: &dyn SmoothingKernel,
    b: f64,
    medium: Medium,
    drop_tolerance: f64,
) -> (CurlOperators, AssemblyReport) {
    let builder = OperatorBuilder::new(kernel, b).drop_tolerance(drop_tolerance);
    let pol = arr.polarization;
    let blocks = |comps: &[Component]| -> Vec<ComponentBlock> {
        let mut offset = 0;
        comps
            .iter()
            .map(|&c| {
                let set = arr.set_of(c);
                let len = arr.sets[set].len();
                let b = ComponentBlock {
                    component: c,
                    set,
                    offset,
                    len,
                };
                offset += len;
                b
            })
            .collect()
    };
    let e_blocks = blocks(pol.e_components());
    let h_blocks = blocks(pol.h_components());

    // One gradient assembly per (target set, source set), with all axes it needs.
    let terms: Vec<CurlTerm> = e_terms(pol).iter().chain(h_terms(pol)).copied().collect();
    let mut pairs: Vec<((usize, usize), Vec<usize>)> = Vec::new();
    for t in &terms {
        let key = (arr.set_of(t.target), arr.set_of(t.source));
        match pairs.iter_mut().find(|(k, _)| *k == key) {
            Some((_, axes)) => {
                if !axes.contains(&t.axis) {
                    axes.push(t.axis)
                }
            }
            None => pairs.push((key, vec![t.axis])),
        }
    }
    let mut stats = AssemblyStats::default();
    let grads: Vec<((usize, usize), GradientOperator)> = pairs
        .into_iter()
        .map(|((ts, ss), axes)| {
            let g = builder.gradient(&arr.sets[ts], &arr.sets[ss], &axes);
            stats.pairs += g.stats.pairs;
            stats.dropped += g.stats.dropped;
            stats.nnz += g.stats.nnz * axes.len();
            stats.search_seconds += g.stats.search_seconds;
            stats.fill_seconds += g.stats.fill_seconds;
            ((ts, ss), g)
        })
        .collect();
    let grad = |t: &CurlTerm| -> &SparseMatrix {
        let key = (arr.set_of(t.target), arr.set_of(t.source));
        grads
            .iter()
            .find(|(k, _)| *k == key)
            .expect("assembled pair")
            .1
            .axis(t.axis)
    };

    let mut report = Vec::new();
    for t in &terms {
        let (target, source) = (arr.set(t.target), arr.set(t.source));
        let g = grad(t);
        let res = gradient_residuals(g, t.axis, target, source);
        let interior = interior_rows(target, source, builder.radius());
        report.push(TermConsistency {
            term: format!(
                "{} <- {} d/d{}",
                t.target.name(),
                t.source.name(),
                axis_name(pol.dim(), t.axis)
            ),
            grad0: ResidualStats::from_rows(&res.order0, 1, &interior),
            grad1: ResidualStats::from_rows(&res.order1, target.dim(), &interior),
        });
    }

    let block_matrix = |row_blocks: &[ComponentBlock],
                        col_blocks: &[ComponentBlock],
                        terms: &[CurlTerm],
                        scale: f64|
     -> SparseMatrix {
        let rows: usize = row_blocks.iter().map(|b| b.len).sum();
        let cols: usize = col_blocks.iter().map(|b| b.len).sum();
        let mut indptr = Vec::with_capacity(rows + 1);
        indptr.push(0usize);
        let mut indices = Vec::new();
        let mut data = Vec::new();
        let mut row_buf: Vec<(u32, f64)> = Vec::new();
        for rb in row_blocks {
            let mine: Vec<(&CurlTerm, &ComponentBlock)> = terms
                .iter()
                .filter(|t| t.target == rb.component)
                .map(|t| {
                    let cb = col_blocks
                        .iter()
                        .find(|c| c.component == t.source)
                        .expect("source block");
                    (t, cb)
                })
                .collect();
            let mats: Vec<&SparseMatrix> = mine.iter().map(|(t, _)| grad(t)).collect();
            for i in 0..rb.len {
                row_buf.clear();
                for ((t, cb), m) in mine.iter().zip(&mats) {
                    let s = f64::from(t.sign) * scale;
                    let row = m.outer_view(i).expect("row in range");
                    for (j, &v) in row.iter() {
                        if v != 0.0 {
                            row_buf.push(((cb.offset + j) as u32, s * v));
                        }
                    }
                }
                row_buf.sort_unstable_by_key(|e| e.0);
                for &(j, v) in row_buf.iter() {
                    indices.push(j);
                    data.push(v);
                }
                indptr.push(indices.len());
            }
        }
        SparseMatrix::new((rows, cols), indptr, indices, data)
    };
    let c_eh = block_matrix(&e_blocks, &h_blocks, e_terms(pol), 1.0 / medium.eps);
    let c_he = block_matrix(&h_blocks, &e_blocks, h_terms(pol), 1.0 / medium.mu);
    (
        CurlOperators {
            polarization: pol,
            e_blocks,
            h_blocks,
            c_eh,
            c_he,
            dt: 1.0,
        },
        AssemblyReport {
            terms: report,
            stats,
        },
    )
}

/// `x`, `y`, `z`; the single axis of a 1-D scene is `z`.
pub fn axis_name(dim: usize, axis: usize) -> &'static str {
    if dim == 1 {
        "z"
    } else {
        ["x", "y", "z"][axis]
    }
}
