//! Step throughput of a stepper and the traffic model used to turn it into GB/s.

use crate::maxwell::CurlOperators;
use crate::stepper::Stepper;
use serde::Serialize;
use std::time::Instant;

/// Median of `v` (sorted in place).
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Bytes one leapfrog step must move at least, for CSR with f64 values and u32
/// indices: per operator 12 B per nonzero (value + index), 8 B per row pointer,
/// the output vector read and written (16 B per row) and the input vector read once
/// (8 B per column). Re-reads of the input vector that miss the cache are not
/// counted, so the model is a lower bound and the GB/s it gives a conservative
/// figure.
pub fn traffic_bytes_per_step(ops: &CurlOperators) -> f64 {
    let shape = |m: &crate::operator::SparseMatrix| (m.rows(), m.cols(), m.nnz());
    traffic_bytes_of(&[shape(&ops.c_eh), shape(&ops.c_he)])
}

/// [`traffic_bytes_per_step`] of operators with these `(rows, cols, nnz)`.
pub fn traffic_bytes_of(shapes: &[(usize, usize, usize)]) -> f64 {
    shapes
        .iter()
        .map(|&(rows, cols, nnz)| {
            12.0 * nnz as f64 + 8.0 * (rows + 1) as f64 + 16.0 * rows as f64 + 8.0 * cols as f64
        })
        .sum()
}

/// Measured stepping speed.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Throughput {
    /// Steps per repeat.
    pub steps: usize,
    /// Median seconds per step.
    pub seconds_per_step: f64,
    /// Field unknowns × steps per second.
    pub unknown_steps_per_s: f64,
    /// Nonzeros × steps per second.
    pub nnz_per_s: f64,
    /// Traffic model bytes per second.
    pub gb_per_s: f64,
}

/// Times `repeats` runs of `steps` steps and reports the median.
pub fn step_throughput(
    st: &mut Stepper,
    steps: usize,
    repeats: usize,
) -> crate::Result<Throughput> {
    let unknowns = (st.e().len() + st.h().len()) as f64;
    let nnz = st.nnz() as f64;
    let bytes = traffic_bytes_of(&st.operator_shapes()) - st.value_bytes_saved();
    // One untimed step warms caches and page tables.
    st.step()?;
    let mut times = Vec::new();
    for _ in 0..repeats.max(1) {
        let t0 = Instant::now();
        for _ in 0..steps {
            st.step()?;
        }
        times.push(t0.elapsed().as_secs_f64() / steps as f64);
    }
    let t = median(&mut times);
    Ok(Throughput {
        steps,
        seconds_per_step: t,
        unknown_steps_per_s: unknowns / t,
        nnz_per_s: nnz / t,
        gb_per_s: bytes / t / 1e9,
    })
}
