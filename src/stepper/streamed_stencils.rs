//! The operators of a plain lattice streamed from the assembly
//! ([`assemble_curl_streamed`]) straight into stencil storage ([`StencilBuilder`]):
//! C_EH and C_HE at time step 1, without the CSR matrices ever being held.
//!
//! The peak memory of the build is then the two stencil storages plus one block of
//! rows, against the full CSR matrices (12 B per nonzero, 8 B per row) and a copy of
//! the rows being assembled on the stored path.

use super::{StencilBuilder, StencilOperator};
use crate::error::Result;
use crate::kernel::SmoothingKernel;
use crate::maxwell::{assemble_curl_streamed, Medium, StreamedCurl};
use crate::particles::LatticeArrangement;

/// Rows per block handed from the assembly to the stencil builders.
pub const STREAM_BLOCK_ROWS: usize = 1 << 17;

/// C_EH and C_HE of `lattice` in `medium` with `kernel` at `b`, entries below
/// `drop_tolerance` dropped, in stencil storage at time step 1 — bitwise the rows
/// [`crate::maxwell::assemble_curl`] assembles — and what the assembly leaves besides
/// the rows (blocks, report).
///
/// # Errors
/// As [`assemble_curl_streamed`].
pub fn streamed_stencils(
    lattice: &LatticeArrangement,
    kernel: &dyn SmoothingKernel,
    b: f64,
    medium: Medium,
    drop_tolerance: f64,
) -> Result<(StencilOperator, StencilOperator, StreamedCurl)> {
    let (e_len, h_len) = (lattice.field_len(true), lattice.field_len(false));
    let mut eh = StencilBuilder::new(e_len, h_len);
    let mut he = StencilBuilder::new(h_len, e_len);
    let out = assemble_curl_streamed(
        lattice,
        kernel,
        b,
        medium,
        drop_tolerance,
        STREAM_BLOCK_ROWS,
        &mut |r| eh.push_rows(r.ptr, r.indices, r.data),
        &mut |r| he.push_rows(r.ptr, r.indices, r.data),
    )?;
    Ok((eh.finish(), he.finish(), out))
}
