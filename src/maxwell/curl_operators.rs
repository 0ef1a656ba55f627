//! The assembled leapfrog update operators.

use crate::operator::{RowEntries, SparseMatrix};
use crate::particles::{Component, Polarization};
use serde::{Deserialize, Serialize};

/// Where one field component sits in the concatenated E or H vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ComponentBlock {
    /// The component.
    pub component: Component,
    /// Index of its particle set in the arrangement.
    pub set: usize,
    /// First index in the field vector.
    pub offset: usize,
    /// Number of particles (entries).
    pub len: usize,
}

impl ComponentBlock {
    /// True when vector entry `i` lies in this block.
    #[inline]
    pub fn holds(&self, i: usize) -> bool {
        i >= self.offset && i < self.offset + self.len
    }

    /// The index in `blocks` (contiguous, offsets increasing, as a vector's blocks
    /// are) of the block holding entry `k`; `blocks.len()` when `k` is past them all.
    #[inline]
    pub fn index_of(blocks: &[ComponentBlock], k: usize) -> usize {
        blocks.partition_point(|b| b.offset + b.len <= k)
    }
}

/// The two update operators of the leapfrog scheme
///
/// ```text
/// E^{n+1/2} = E^{n−1/2} + C_EH · H^n
/// H^{n+1}   = H^n       + C_HE · E^{n+1/2}
/// ```
/// with the curl signs, the gradient weights and `dt/ε_i`, `dt/μ_i` folded into the rows.
/// E and H are the concatenations of their components in the order of `e_blocks` and
/// `h_blocks`.
///
/// # Invariants
/// - `c_eh` is `e_len × h_len`, `c_he` is `h_len × e_len`;
/// - the blocks tile their vectors contiguously from offset 0;
/// - the stored values are the continuous-time operators times `dt`.
#[derive(Debug, Clone)]
pub struct CurlOperators {
    /// Components carried.
    pub polarization: Polarization,
    /// E components in the E vector.
    pub e_blocks: Vec<ComponentBlock>,
    /// H components in the H vector.
    pub h_blocks: Vec<ComponentBlock>,
    /// `dt · (1/ε) · curl` from H to E.
    pub c_eh: SparseMatrix,
    /// `dt · (1/μ) · curl` from E to H.
    pub c_he: SparseMatrix,
    /// The time step folded into the values.
    pub dt: f64,
}

/// A curl pair as rows, whatever storage holds them (the CSR matrices of
/// [`CurlOperators`], or the stepper's compressed storage): what the checks that read
/// every row take.
#[derive(Clone, Copy)]
pub struct CurlRows<'a> {
    /// Components carried.
    pub polarization: Polarization,
    /// E components in the E vector.
    pub e_blocks: &'a [ComponentBlock],
    /// H components in the H vector.
    pub h_blocks: &'a [ComponentBlock],
    /// `dt · (1/ε) · curl` from H to E.
    pub c_eh: &'a dyn RowEntries,
    /// `dt · (1/μ) · curl` from E to H.
    pub c_he: &'a dyn RowEntries,
    /// The time step folded into the values.
    pub dt: f64,
}

impl CurlRows<'_> {
    /// Length of the E vector.
    pub fn e_len(&self) -> usize {
        self.c_eh.rows()
    }

    /// Length of the H vector.
    pub fn h_len(&self) -> usize {
        self.c_he.rows()
    }

    /// The block of component `c`, if carried.
    pub fn block(&self, c: Component) -> Option<ComponentBlock> {
        self.e_blocks
            .iter()
            .chain(self.h_blocks)
            .find(|b| b.component == c)
            .copied()
    }
}

impl CurlOperators {
    /// The pair as rows ([`CurlRows`]).
    pub fn as_rows(&self) -> CurlRows<'_> {
        self.rows_with(&self.c_eh, &self.c_he)
    }

    /// The blocks and time step of this pair with the rows of `c_eh` and `c_he`
    /// (another storage of the same operators, where these matrices are empty).
    pub fn rows_with<'a>(
        &'a self,
        c_eh: &'a dyn RowEntries,
        c_he: &'a dyn RowEntries,
    ) -> CurlRows<'a> {
        CurlRows {
            polarization: self.polarization,
            e_blocks: &self.e_blocks,
            h_blocks: &self.h_blocks,
            c_eh,
            c_he,
            dt: self.dt,
        }
    }

    /// Length of the E vector.
    pub fn e_len(&self) -> usize {
        self.c_eh.rows()
    }

    /// Length of the H vector.
    pub fn h_len(&self) -> usize {
        self.c_he.rows()
    }

    /// Total stored nonzeros of both operators.
    pub fn nnz(&self) -> usize {
        self.c_eh.nnz() + self.c_he.nnz()
    }

    /// The block of component `c`, if carried.
    pub fn block(&self, c: Component) -> Option<ComponentBlock> {
        self.e_blocks
            .iter()
            .chain(&self.h_blocks)
            .find(|b| b.component == c)
            .copied()
    }

    /// Rescales both operators from their current `dt` to `new_dt`.
    pub fn set_dt(&mut self, new_dt: f64) {
        assert!(new_dt.is_finite() && new_dt > 0.0, "set_dt: {new_dt}");
        let s = new_dt / self.dt;
        self.c_eh.data_mut().iter_mut().for_each(|v| *v *= s);
        self.c_he.data_mut().iter_mut().for_each(|v| *v *= s);
        self.dt = new_dt;
    }
}
