//! A stepper for a vacuum lattice built without the particle coordinates or the CSR
//! matrices: the rows are streamed from the assembly straight into stencil storage
//! ([`streamed_stencils`]), the energy weights are one run per component block, and
//! the time step is the ∞-norm bound of [`super::safe_dt`] read from the stencils.
//!
//! The peak memory of the build is then the stepper's own arrays plus one block of
//! rows, against the coordinates (24 B per particle in 2-D) as well on the path of
//! `sph-op step` ([`crate::simulation::StreamedModel`]).

use crate::error::Result;
use crate::kernel::SmoothingKernel;
use crate::maxwell::{AssemblyReport, ComponentBlock, Medium};
use crate::particles::LatticeArrangement;
use crate::stepper::{streamed_stencils, RunLengthWeights, Stepper};

/// A stepper on `lattice` in `medium` with kernel `kernel` at `b` (no dropping), at
/// `courant` times the ∞-norm bound on dt_max, and the assembly report.
///
/// # Errors
/// As [`streamed_stencils`].
pub fn streamed_lattice_stepper(
    lattice: &LatticeArrangement,
    kernel: &dyn SmoothingKernel,
    b: f64,
    medium: Medium,
    courant: f64,
) -> Result<(Stepper, AssemblyReport)> {
    let (mut c_eh, mut c_he, out) = streamed_stencils(lattice, kernel, b, medium, 0.0)?;
    // `safe_dt` on the stored matrices, from the same row sums.
    let dt = courant * (2.0 / (c_eh.max_abs_row_sum() * c_he.max_abs_row_sum()).sqrt());
    c_eh.scale_values(dt);
    c_he.scale_values(dt);
    let runs = |blocks: &[ComponentBlock], material: f64| {
        RunLengthWeights::from_runs(
            blocks
                .iter()
                .map(|b| (b.len, lattice.sets[b.set].volume() * material)),
        )
    };
    let (shell, report) = out.into_blocks(dt);
    let (ew, hw) = (
        runs(&shell.e_blocks, medium.eps),
        runs(&shell.h_blocks, medium.mu),
    );
    Ok((Stepper::from_stencil(shell, c_eh, c_he, ew, hw), report))
}
