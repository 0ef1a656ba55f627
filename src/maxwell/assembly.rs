//! Assembly of the curl operators C_EH and C_HE from an arrangement and a kernel.

use super::chunk_consistency::{merge_accumulators, TermAccumulators, TermCheck};
use super::gradient_memo::GradientMemo;
use super::lattice_offsets::OffsetSnap;
use super::row_shift::RowShift;
use super::{e_terms, h_terms, ComponentBlock, CurlOperators, CurlTerm};
use crate::kernel::{with_concrete_kernel, KernelTask, SmoothingKernel};
use crate::neighbours::{LatticeNeighbours, NeighbourSource, SearchedSet};
use crate::operator::{AssemblyStats, ResidualStats, SparseMatrix};
use crate::particles::{Arrangement, Component, Periodicity};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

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

    /// The medium of relative permittivity `eps_r` and permeability `mu_r`:
    /// ε = ε₀ ε_r, μ = μ₀ μ_r.
    pub fn relative(eps_r: f64, mu_r: f64) -> Self {
        Medium {
            eps: crate::units::EPS0 * eps_r,
            mu: crate::units::MU0 * mu_r,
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

impl TermConsistency {
    /// The residual statistics of term `t` of polarization `pol`, named
    /// `"<target> <- <source> d/d<axis>"`.
    pub(super) fn of(
        pol: crate::particles::Polarization,
        t: &CurlTerm,
        grad0: ResidualStats,
        grad1: ResidualStats,
    ) -> Self {
        TermConsistency {
            term: format!(
                "{} <- {} d/d{}",
                t.target.name(),
                t.source.name(),
                axis_name(pol.dim(), t.axis)
            ),
            grad0,
            grad1,
        }
    }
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
/// contributes the block `sign/ε · G_a(T ← S)` (or `/μ`) with
/// `G_a[i, j] = V_j ∂W(x_i − x_j, b)/∂x_{i,a}` (see
/// [`OperatorBuilder`](crate::operator::OperatorBuilder)). The rows are assembled in
/// one parallel pass over the neighbour pairs, chunks of rows into their own buffers,
/// which are then copied (in parallel) into the final CSR arrays: the kernel
/// gradients are evaluated once per pair, and the peak memory of the assembly is the
/// operators plus one copy of the entries of the operator being assembled. In each row
/// and term, entries with `|v| ≤ drop_tolerance · max|v|` are dropped (exact zeros
/// always: the self pair and offsets orthogonal to the axis).
///
/// Along the periodic axes of the arrangement ([`Arrangement::periodicity`]) the
/// neighbours are found across the faces and `x_i − x_j` is the minimum-image
/// displacement, so those axes have no boundary rows; the caller must have checked
/// that every period is at least twice the support radius
/// ([`crate::particles::Periodicity::check_support`]).
pub fn assemble_curl(
    arr: &Arrangement,
    kernel: &dyn SmoothingKernel,
    b: f64,
    medium: Medium,
    drop_tolerance: f64,
) -> (CurlOperators, AssemblyReport) {
    with_concrete_kernel(
        kernel,
        CurlAssembly {
            arr,
            b,
            medium,
            drop_tolerance,
        },
    )
}

/// [`assemble_curl`] with its arguments but the kernel, run on the concrete kernel
/// type ([`with_concrete_kernel`]) so that the pair loop inlines ∇W.
struct CurlAssembly<'a> {
    arr: &'a Arrangement,
    b: f64,
    medium: Medium,
    drop_tolerance: f64,
}

impl KernelTask for CurlAssembly<'_> {
    type Output = (CurlOperators, AssemblyReport);

    fn run<K: SmoothingKernel + ?Sized>(self, kernel: &K) -> Self::Output {
        let CurlAssembly {
            arr,
            b,
            medium,
            drop_tolerance,
        } = self;
        assemble_curl_with(arr, kernel, b, medium, drop_tolerance)
    }
}

fn assemble_curl_with<K: SmoothingKernel + ?Sized>(
    arr: &Arrangement,
    kernel: &K,
    b: f64,
    medium: Medium,
    drop_tolerance: f64,
) -> (CurlOperators, AssemblyReport) {
    let pol = arr.polarization;
    let set_len = |c: Component| {
        let set = arr.set_of(c);
        (set, arr.sets[set].len())
    };
    let e_blocks = component_blocks(pol.e_components(), set_len);
    let h_blocks = component_blocks(pol.h_components(), set_len);
    let radius = kernel.support() * b;
    // Generated lattices are searched by index arithmetic (the candidates a cell list
    // would give, in another order; each entry is one pair's value, so the operators
    // are bitwise the same), anything else with cell lists.
    let search = PairSearch {
        arr,
        kernel,
        b,
        radius,
        medium,
        drop_tolerance,
    };
    let (c_eh, c_he, stats, checks) = match arr.lattice_sources() {
        Some(sites) => {
            let sets: Vec<LatticeNeighbours> = sites
                .iter()
                .map(|&set| LatticeNeighbours { set, radius })
                .collect();
            search.operators(&sets, &e_blocks, &h_blocks)
        }
        None => {
            let sets: Vec<SearchedSet> = arr
                .sets
                .iter()
                .map(|s| SearchedSet::new(s, radius, arr.periodicity))
                .collect();
            search.operators(&sets, &e_blocks, &h_blocks)
        }
    };
    // The consistency report, checked on every chunk as it was assembled: the E terms,
    // then the H terms.
    let terms = e_terms(pol)
        .iter()
        .chain(h_terms(pol))
        .zip(checks)
        .map(|(t, (g0, g1))| TermConsistency::of(pol, t, g0.finish(), g1.finish()))
        .collect();
    let ops = CurlOperators {
        polarization: pol,
        e_blocks,
        h_blocks,
        c_eh,
        c_he,
        dt: 1.0,
    };
    (ops, AssemblyReport { terms, stats })
}

/// What the pair loop of [`assemble_curl`] needs besides the neighbour search.
struct PairSearch<'a, K: ?Sized> {
    arr: &'a Arrangement,
    kernel: &'a K,
    b: f64,
    radius: f64,
    medium: Medium,
    drop_tolerance: f64,
}

impl<K: SmoothingKernel + ?Sized> PairSearch<'_, K> {
    /// The two operators with the neighbour search `sets` (one per set of the
    /// arrangement), the statistics of their pairs, and the (8)/(9) accumulators of
    /// the E terms followed by those of the H terms.
    fn operators<S: NeighbourSource>(
        &self,
        sets: &[S],
        e_blocks: &[ComponentBlock],
        h_blocks: &[ComponentBlock],
    ) -> (SparseMatrix, SparseMatrix, AssemblyStats, TermAccumulators) {
        let pol = self.arr.polarization;
        let ctx = Context {
            sets,
            kernel: self.kernel,
            b: self.b,
            radius: self.radius,
            periodicity: self.arr.periodicity,
            dx: self.arr.dx,
            drop_tolerance: self.drop_tolerance,
        };
        let mut stats = AssemblyStats::default();
        let (eps, mu) = (self.medium.eps, self.medium.mu);
        // The sets' bounding boxes from the stored positions, once per assembly.
        let bounds: Vec<([f64; 3], [f64; 3])> = self
            .arr
            .sets
            .iter()
            .map(|s| s.bounds().unwrap_or(([0.0; 3], [0.0; 3])))
            .collect();
        let check = |rows, cols, terms, material| TermCheck {
            rows,
            cols,
            terms,
            material,
            radius: self.radius,
            periodicity: self.arr.periodicity,
            bounds: bounds.clone(),
        };
        let e_check = check(e_blocks, h_blocks, e_terms(pol), eps);
        let h_check = check(h_blocks, e_blocks, h_terms(pol), mu);
        // The check reads the stored positions (the lattice search computes them).
        let position = |s: usize, i: usize| self.arr.sets[s].position(i);
        let (c_eh, mut checks) = ctx.operator(&e_check, &position, 1.0 / eps, &mut stats);
        let (c_he, h_checks) = ctx.operator(&h_check, &position, 1.0 / mu, &mut stats);
        checks.extend(h_checks);
        (c_eh, c_he, stats, checks)
    }
}

/// The consecutive blocks of components `comps` in a field vector; `set_len(c)` is
/// the set index and particle count of component `c`.
pub(super) fn component_blocks(
    comps: &[Component],
    set_len: impl Fn(Component) -> (usize, usize),
) -> Vec<ComponentBlock> {
    let mut offset = 0;
    comps
        .iter()
        .map(|&c| {
            let (set, len) = set_len(c);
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
}

/// Rows per parallel task of the assembly.
pub(super) const CHUNK_ROWS: usize = 2048;

/// What every row of an assembly needs: the sets (each with its neighbour search),
/// the kernel and b, the periodic axes and the nominal spacing Δx (which snaps
/// lattice offsets, [`snap_lattice_offset`]).
pub(super) struct Context<'a, K: ?Sized, S> {
    pub(super) sets: &'a [S],
    pub(super) kernel: &'a K,
    pub(super) b: f64,
    pub(super) radius: f64,
    pub(super) periodicity: Periodicity,
    pub(super) dx: f64,
    pub(super) drop_tolerance: f64,
}

/// The entries of one chunk of rows, in row order.
#[derive(Default)]
pub(super) struct ChunkEntries {
    /// Entries per row.
    pub(super) counts: Vec<usize>,
    /// Columns.
    pub(super) indices: Vec<u32>,
    /// Values.
    pub(super) data: Vec<f64>,
    /// Neighbour pairs examined (inside the support).
    pub(super) pairs: usize,
}

/// One term of a row block: source set, column offset, axis and factor sign·scale.
pub(super) struct RowTerm {
    set: usize,
    col_offset: usize,
    axis: usize,
    factor: f64,
}

/// Per row block, the terms its rows sum.
pub(super) type RowPlan = Vec<(ComponentBlock, Vec<RowTerm>)>;

/// The plan of an operator with rows `row_blocks` and columns `col_blocks`: each row
/// block's terms with factor `sign · scale`.
pub(super) fn row_plan(
    row_blocks: &[ComponentBlock],
    col_blocks: &[ComponentBlock],
    terms: &[CurlTerm],
    scale: f64,
) -> RowPlan {
    row_blocks
        .iter()
        .map(|rb| {
            let rts = terms
                .iter()
                .filter(|t| t.target == rb.component)
                .map(|t| {
                    let cb = col_blocks
                        .iter()
                        .find(|c| c.component == t.source)
                        .expect("source block");
                    RowTerm {
                        set: cb.set,
                        col_offset: cb.offset,
                        axis: t.axis,
                        factor: f64::from(t.sign) * scale,
                    }
                })
                .collect();
            (*rb, rts)
        })
        .collect()
}

impl<K: SmoothingKernel + ?Sized, S: NeighbourSource> Context<'_, K, S> {
    /// The rows `rows` of the operator of `plan`.
    ///
    /// On generated lattices a row that is the row before it moved one site along x
    /// ([`RowShift`]) is that row with every column one more, without the pair loop.
    pub(super) fn chunk(&self, plan: &RowPlan, rows: std::ops::Range<usize>) -> ChunkEntries {
        let mut buf: Vec<(u32, f64)> = Vec::new();
        let mut out = ChunkEntries {
            counts: Vec::with_capacity(rows.len()),
            ..ChunkEntries::default()
        };
        let mut scratch = RowScratch::new(self, plan);
        let shift = RowShift::of(self.sets, self.periodicity, 0.5 * self.dx);
        let (mut before, mut now) = (Vec::new(), Vec::new());
        // The row before, when it is in this chunk: its block, its target's site index
        // along x and its pair count.
        let mut last: Option<(usize, usize, usize)> = None;
        for i in rows.clone() {
            let block = block_of_row(plan, i);
            let same_block = last.is_some_and(|(b, _, _)| b == block);
            let (mut moved, mut x_index) = (false, 0);
            if let Some(shift) = &shift {
                let (rb, rts) = &plan[block];
                let (target, _) = self.sets[rb.set].lattice().expect("checked");
                let n0 = target.counts()[0];
                x_index = match last {
                    Some((_, k, _)) if same_block => (k + 1) % n0,
                    _ => (i - rb.offset) % n0,
                };
                let sources = rts.iter().map(|t| t.set);
                shift.x_ranges(self.sets, sources, target.coordinate(0, x_index), &mut now);
                moved = same_block && x_index != 0 && RowShift::moved_one_site(&before, &now);
                std::mem::swap(&mut before, &mut now);
            }
            let pairs = match last {
                Some((_, _, pairs)) if moved => {
                    buf.iter_mut().for_each(|e| e.0 += 1);
                    pairs
                }
                _ => self.row(plan, i, &mut scratch, &mut buf),
            };
            last = Some((block, x_index, pairs));
            out.pairs += pairs;
            if out.indices.capacity() == 0 {
                // Room for the chunk at the first row's count, plus a little.
                let estimate = (buf.len() + 1) * rows.len();
                out.indices.reserve(estimate);
                out.data.reserve(estimate);
            }
            out.counts.push(buf.len());
            out.indices.extend(buf.iter().map(|e| e.0));
            out.data.extend(buf.iter().map(|e| e.1));
        }
        out
    }

    /// Assembles one operator with the rows, columns and terms of `check` and checks
    /// (8) and (9) on each chunk of rows as it is assembled.
    fn operator(
        &self,
        check: &TermCheck<'_>,
        position: &(impl Fn(usize, usize) -> [f64; 3] + Sync),
        scale: f64,
        stats: &mut AssemblyStats,
    ) -> (SparseMatrix, TermAccumulators) {
        let dim = self.sets.first().map_or(1, |s| s.dim());
        let (row_blocks, col_blocks) = (check.rows, check.cols);
        let plan = row_plan(row_blocks, col_blocks, check.terms, scale);
        let rows: usize = row_blocks.iter().map(|b| b.len).sum();
        let cols: usize = col_blocks.iter().map(|b| b.len).sum();
        let chunks = rows.div_ceil(CHUNK_ROWS);
        // One pass over the pairs: every chunk of rows into its own buffers, checked
        // while they are in cache.
        let t0 = Instant::now();
        let (assembled, checked): (Vec<ChunkEntries>, Vec<TermAccumulators>) = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let first = c * CHUNK_ROWS;
                let entries = self.chunk(&plan, first..(first + CHUNK_ROWS).min(rows));
                let acc = check.chunk(position, dim, &entries, first);
                (entries, acc)
            })
            .unzip();
        let mut acc = check.empty();
        for part in &checked {
            merge_accumulators(&mut acc, part);
        }
        let mut indptr = Vec::with_capacity(rows + 1);
        indptr.push(0usize);
        for chunk in &assembled {
            for n in &chunk.counts {
                indptr.push(indptr.last().expect("non-empty") + n);
            }
            stats.pairs += chunk.pairs;
            stats.dropped += chunk.pairs - chunk.indices.len();
        }
        let nnz = *indptr.last().expect("non-empty");
        stats.nnz += nnz;
        stats.search_seconds += t0.elapsed().as_secs_f64();
        // The chunks' entries into the final arrays, each chunk into its own slice.
        let t1 = Instant::now();
        let mut indices = vec![0u32; nnz];
        let mut data = vec![0.0f64; nnz];
        let mut slices = Vec::with_capacity(chunks);
        let (mut irest, mut drest) = (&mut indices[..], &mut data[..]);
        for chunk in assembled {
            let len = chunk.indices.len();
            let (ih, it) = std::mem::take(&mut irest).split_at_mut(len);
            let (dh, dtail) = std::mem::take(&mut drest).split_at_mut(len);
            irest = it;
            drest = dtail;
            slices.push((chunk, ih, dh));
        }
        slices.into_par_iter().for_each(|(chunk, is, ds)| {
            is.copy_from_slice(&chunk.indices);
            ds.copy_from_slice(&chunk.data);
        });
        stats.fill_seconds += t1.elapsed().as_secs_f64();
        (SparseMatrix::new((rows, cols), indptr, indices, data), acc)
    }

    /// The sorted entries `(column, value)` of global row `i` into `out`; returns the
    /// number of neighbour pairs examined (inside the support).
    fn row(
        &self,
        plan: &RowPlan,
        i: usize,
        scratch: &mut RowScratch,
        out: &mut Vec<(u32, f64)>,
    ) -> usize {
        out.clear();
        let block = block_of_row(plan, i);
        let (rb, rts) = &plan[block];
        let target = &self.sets[rb.set];
        let dim = target.dim();
        let p = target.position(i - rb.offset);
        let r2max = self.radius * self.radius;
        let periodic = self.periodicity;
        let snap = scratch.snap;
        let mut pairs = 0;
        for (rt, memo) in rts.iter().zip(scratch.memos[block].iter_mut()) {
            let source = &self.sets[rt.set];
            let start = out.len();
            source.for_each_candidate(p, |j, q| {
                let (dx, multiples) = snap.snap(periodic.displacement(p, q, dim), dim);
                let r2: f64 = dx[..dim].iter().map(|d| d * d).sum();
                if r2 < r2max {
                    pairs += 1;
                    let evaluate = || self.kernel.gradient(dx, self.b, dim)[rt.axis];
                    let g = match (multiples, memo.as_mut()) {
                        (Some(m), Some(memo)) => memo.get(m, dim, evaluate),
                        _ => evaluate(),
                    };
                    out.push((
                        (rt.col_offset + j as usize) as u32,
                        rt.factor * (source.volume(j as usize) * g),
                    ));
                }
            });
            let row_max = out[start..].iter().fold(0.0f64, |m, e| m.max(e.1.abs()));
            let threshold = self.drop_tolerance * row_max;
            let mut k = start;
            for n in start..out.len() {
                if out[n].1.abs() > threshold {
                    out[k] = out[n];
                    k += 1;
                }
            }
            out.truncate(k);
        }
        out.sort_unstable_by_key(|e| e.0);
        pairs
    }
}

/// The row block of `plan` holding global row `i`.
#[inline]
fn block_of_row(plan: &RowPlan, i: usize) -> usize {
    plan.iter()
        .position(|(b, _)| b.holds(i))
        .expect("row in a block")
}

/// What the rows of one chunk share: the snapping of offsets to Δx/2 and, mirroring
/// the plan, the gradient memo of each of its terms ([`GradientMemo`]; the values
/// are the kernel's, bitwise).
struct RowScratch {
    snap: OffsetSnap,
    memos: Vec<Vec<Option<GradientMemo>>>,
}

impl RowScratch {
    fn new<K: SmoothingKernel + ?Sized, S: NeighbourSource>(
        ctx: &Context<'_, K, S>,
        plan: &RowPlan,
    ) -> Self {
        let (half, dim) = (0.5 * ctx.dx, ctx.sets[0].dim());
        RowScratch {
            snap: OffsetSnap::new(half),
            memos: plan
                .iter()
                .map(|(_, rts)| {
                    rts.iter()
                        .map(|_| GradientMemo::new(ctx.radius, half, dim))
                        .collect()
                })
                .collect(),
        }
    }
}

/// `x`, `y`, `z`; the single axis of a 1-D scene is `z`.
pub fn axis_name(dim: usize, axis: usize) -> &'static str {
    if dim == 1 {
        "z"
    } else {
        ["x", "y", "z"][axis]
    }
}
