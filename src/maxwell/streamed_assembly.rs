//! Assembly of the curl operators of a lattice handed to the caller block of rows by
//! block of rows, with neither the particle coordinates nor the full CSR matrices
//! ever held.
//!
//! The rows are the rows of [`assemble_curl`](super::assemble_curl) on the stored
//! lattice ([`LatticeArrangement::into_arrangement`]), bitwise: the positions are
//! computed by the same formula ([`crate::particles::LatticeSet::position`]) and
//! every row is summed from the same pairs ([`super::assembly`]'s row). A block of
//! `block_rows` rows is assembled in parallel (chunks of up to 2048 rows), passed to
//! the sink and dropped, so the assembly's own memory is one block. Conditions (8)
//! and (9) are checked on every row while its block is at hand, so the report is the
//! one `assemble_curl` gives (maxima and row counts exactly, RMS values up to the
//! order of the sums).

use super::assembly::{component_blocks, row_plan, ChunkEntries, Context, RowPlan, CHUNK_ROWS};
use super::chunk_consistency::{merge_accumulators, TermAccumulators, TermCheck};
use super::{
    e_terms, h_terms, AssemblyReport, ComponentBlock, CurlOperators, Medium, TermConsistency,
};
use crate::error::{Error, Result};
use crate::kernel::{with_concrete_kernel, KernelTask, SmoothingKernel};
use crate::neighbours::{LatticeNeighbours, NeighbourSource};
use crate::operator::{AssemblyStats, SparseMatrix};
use crate::particles::{LatticeArrangement, Polarization};
use rayon::prelude::*;
use std::time::Instant;

/// Consecutive rows of an operator: row `r` of the block has the columns
/// `indices[ptr[r] .. ptr[r + 1]]` (ascending) and the values at the same places of
/// `data`; `ptr[0] = 0`.
#[derive(Debug, Clone, Copy)]
pub struct RowBlock<'a> {
    /// First row of the block in the operator.
    pub first_row: usize,
    /// Row pointers, local to the block.
    pub ptr: &'a [usize],
    /// Columns.
    pub indices: &'a [u32],
    /// Values.
    pub data: &'a [f64],
}

/// What [`assemble_curl_streamed`] leaves besides the rows it handed over: the
/// blocks of the field vectors and the assembly report.
#[derive(Debug, Clone)]
pub struct StreamedCurl {
    /// Components carried.
    pub polarization: Polarization,
    /// E components in the E vector.
    pub e_blocks: Vec<ComponentBlock>,
    /// H components in the H vector.
    pub h_blocks: Vec<ComponentBlock>,
    /// Per-term consistency and totals, as [`super::assemble_curl`] reports them.
    pub report: AssemblyReport,
}

impl StreamedCurl {
    /// The blocks as a [`CurlOperators`] whose matrices are empty (the rows live in
    /// the storage they were handed to), at time step `dt`, and the report.
    pub fn into_blocks(self, dt: f64) -> (CurlOperators, AssemblyReport) {
        let blocks = CurlOperators {
            polarization: self.polarization,
            e_blocks: self.e_blocks,
            h_blocks: self.h_blocks,
            c_eh: SparseMatrix::zero((0, 0)),
            c_he: SparseMatrix::zero((0, 0)),
            dt,
        };
        (blocks, self.report)
    }
}

/// Assembles `C_EH = (1/ε) curl` and `C_HE = (1/μ) curl` (time step 1) of `lattice`
/// as [`super::assemble_curl`] does, handing the rows of C_EH to `eh` and then those
/// of C_HE to `he`, in order, `block_rows` rows at a time.
///
/// # Errors
/// If the lattice has a periodic axis (not supported here; the stored arrangement
/// and `assemble_curl` handle it), `block_rows` is zero, or the unknowns do not fit
/// the operators' 32-bit indices.
#[allow(clippy::too_many_arguments)]
pub fn assemble_curl_streamed(
    lattice: &LatticeArrangement,
    kernel: &dyn SmoothingKernel,
    b: f64,
    medium: Medium,
    drop_tolerance: f64,
    block_rows: usize,
    eh: &mut dyn FnMut(RowBlock<'_>),
    he: &mut dyn FnMut(RowBlock<'_>),
) -> Result<StreamedCurl> {
    if (0..lattice.polarization.dim()).any(|a| lattice.periodicity.is_periodic(a)) {
        return Err(Error::arg(
            "periodic",
            "the streamed lattice assembly has no periodic axes; assemble the stored arrangement",
        ));
    }
    if block_rows == 0 {
        return Err(Error::arg("block_rows", "must be at least 1"));
    }
    // Columns are u32 (as on the stored path), and each operator's rows follow one
    // another in its field vector.
    let carried = lattice.field_len(true) + lattice.field_len(false);
    if carried >= u32::MAX as usize {
        return Err(Error::arg(
            "cells",
            format!("{carried} unknowns: the operators index at most 2³² − 1"),
        ));
    }
    Ok(with_concrete_kernel(
        kernel,
        Streamed {
            lattice,
            b,
            medium,
            drop_tolerance,
            block_rows,
            eh,
            he,
        },
    ))
}

/// [`assemble_curl_streamed`]'s arguments but the kernel.
struct Streamed<'a, 'b> {
    lattice: &'a LatticeArrangement,
    b: f64,
    medium: Medium,
    drop_tolerance: f64,
    block_rows: usize,
    eh: &'b mut dyn FnMut(RowBlock<'_>),
    he: &'b mut dyn FnMut(RowBlock<'_>),
}

impl KernelTask for Streamed<'_, '_> {
    type Output = StreamedCurl;

    fn run<K: SmoothingKernel + ?Sized>(self, kernel: &K) -> StreamedCurl {
        let lat = self.lattice;
        let pol = lat.polarization;
        let set_len = |c| {
            let set = lat.set_of(c);
            (set, lat.sets[set].len())
        };
        let e_blocks = component_blocks(pol.e_components(), set_len);
        let h_blocks = component_blocks(pol.h_components(), set_len);
        let radius = kernel.support() * self.b;
        let sets: Vec<LatticeNeighbours> = lat
            .sets
            .iter()
            .map(|&set| LatticeNeighbours { set, radius })
            .collect();
        let ctx = Context {
            sets: &sets,
            kernel,
            b: self.b,
            radius,
            periodicity: lat.periodicity,
            dx: lat.dx,
            drop_tolerance: self.drop_tolerance,
        };
        let mut stats = AssemblyStats::default();
        let mut terms = Vec::new();
        let bounds: Vec<([f64; 3], [f64; 3])> = sets.iter().map(|s| s.bounds()).collect();
        for (rows, cols, curl, material, sink) in [
            (&e_blocks, &h_blocks, e_terms(pol), self.medium.eps, self.eh),
            (&h_blocks, &e_blocks, h_terms(pol), self.medium.mu, self.he),
        ] {
            let op = OperatorStream {
                ctx: &ctx,
                plan: row_plan(rows, cols, curl, 1.0 / material),
                check: TermCheck {
                    rows,
                    cols,
                    terms: curl,
                    material,
                    radius,
                    periodicity: lat.periodicity,
                    bounds: bounds.clone(),
                },
            };
            let acc = op.run(self.block_rows, sink, &mut stats);
            for (t, (g0, g1)) in curl.iter().zip(acc) {
                terms.push(TermConsistency::of(pol, t, g0.finish(), g1.finish()));
            }
        }
        StreamedCurl {
            polarization: pol,
            e_blocks,
            h_blocks,
            report: AssemblyReport { terms, stats },
        }
    }
}

/// One operator's rows with the consistency check of its terms.
struct OperatorStream<'c, 'a, K: ?Sized, S> {
    ctx: &'c Context<'a, K, S>,
    plan: RowPlan,
    check: TermCheck<'c>,
}

impl<K: SmoothingKernel + ?Sized, S: NeighbourSource> OperatorStream<'_, '_, K, S> {
    /// Assembles every row, `block_rows` at a time, into `sink`; returns the terms'
    /// accumulators.
    fn run(
        &self,
        block_rows: usize,
        sink: &mut dyn FnMut(RowBlock<'_>),
        stats: &mut AssemblyStats,
    ) -> TermAccumulators {
        let rows: usize = self.check.rows.iter().map(|b| b.len).sum();
        let chunk = CHUNK_ROWS.min(block_rows);
        let mut acc = self.check.empty();
        let (mut ptr, mut idx, mut val) = (vec![0usize], Vec::new(), Vec::new());
        let mut first = 0;
        while first < rows {
            let end = (first + block_rows).min(rows);
            let t0 = Instant::now();
            let parts: Vec<(ChunkEntries, TermAccumulators)> = (first..end)
                .step_by(chunk)
                .collect::<Vec<_>>()
                .into_par_iter()
                .map(|s| {
                    let r = s..(s + chunk).min(end);
                    let entries = self.ctx.chunk(&self.plan, r.clone());
                    let sets = self.ctx.sets;
                    let position = |s: usize, i: usize| sets[s].position(i);
                    let dim = sets.first().map_or(1, |s| s.dim());
                    let check = self.check.chunk(&position, dim, &entries, r.start);
                    (entries, check)
                })
                .collect();
            stats.search_seconds += t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            ptr.truncate(1);
            idx.clear();
            val.clear();
            for (entries, check) in parts {
                for n in &entries.counts {
                    ptr.push(ptr[ptr.len() - 1] + n);
                }
                idx.extend_from_slice(&entries.indices);
                val.extend_from_slice(&entries.data);
                stats.pairs += entries.pairs;
                stats.dropped += entries.pairs - entries.indices.len();
                merge_accumulators(&mut acc, &check);
            }
            stats.nnz += idx.len();
            sink(RowBlock {
                first_row: first,
                ptr: &ptr,
                indices: &idx,
                data: &val,
            });
            stats.fill_seconds += t1.elapsed().as_secs_f64();
            first = end;
        }
        acc
    }
}
