//! The build of a run on a plain vacuum lattice with its operators streamed straight
//! into stencil storage: the CSR matrices are never held.
//!
//! A scene takes this path ([`streamed_build_refusal`] is `None`) when its particles
//! are a generated lattice left as generated (no file, jitter, grading, rings, dual
//! set, volume rule other than nominal, periodic axis), its operators are the plain
//! SPH sums (no correction, independent pairing, no objects, no PEC/PMC wall, no PML)
//! and it steps from stencil storage (`time.operator_values` `auto` or `stencil`).
//! Then [`streamed_stencils`] hands the rows of C_EH and C_HE block by block to
//! stencil storage, bitwise the rows the stored assembly gives, and every check the
//! stored path runs on the matrices reads the stencil storage instead through
//! [`crate::operator::RowEntries`]: the closed-form dt_max of the lattice
//! ([`lattice_stable_dt`], with the skew defect), and the consistency of the rows at the
//! domain faces ([`open_boundary_residuals_of_rows`]). Where the closed form does not
//! apply (a kernel support wider than the nearest neighbours) the two matrices are
//! rebuilt from the storage for the Lanczos estimate and dropped after it.
//!
//! The run is then the stored path's, bitwise: the same fields, probes, errors and
//! summary (`tests/streamed_run.rs`), with a peak memory of the particles, the fields
//! and one block of rows instead of the particles and both CSR matrices.

use crate::boundary::{open_boundary_residuals_of_rows, WallFaces, WallReport};
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::maxwell::{
    AssemblyReport, Correction, CorrectionObjective, CurlOperators, CurlRows, Medium, Pairing,
};
use crate::model::{b_over_dx, run_weights};
use crate::particles::{Arrangement, LatticeArrangement, VolumeRule};
use crate::scene::{Scene, ValuePrecision};
use crate::stepper::{
    csr_bytes, lattice_stable_dt, stable_dt, streamed_stencils, StabilityEstimate, StencilOperator,
};
use std::time::Instant;

/// Why `scene` cannot take the streamed build (the first reason found), or `None`
/// when it can (see the module docs).
pub fn streamed_build_refusal(scene: &Scene) -> Option<&'static str> {
    let d = &scene.domain;
    let k = &scene.kernel;
    let dim = scene.dim();
    let walls = {
        let (lo, hi) = scene.bounds();
        WallFaces::new(&scene.boundary, dim, &lo, &hi).any()
    };
    let reasons = [
        (d.particles.is_some(), "particles read from a file"),
        (d.jitter > 0.0, "jittered particles"),
        (d.grading.is_some(), "a graded set"),
        (d.body_fitted.is_some(), "body-fitted rings"),
        (d.dual.is_some(), "a generated dual set"),
        (
            d.volumes != VolumeRule::Nominal,
            "a volume rule other than nominal",
        ),
        (scene.periodic_axes().iter().any(|&p| p), "a periodic axis"),
        (k.correction != Correction::None, "a corrected derivative"),
        (
            k.correction_objective != CorrectionObjective::Sph,
            "a correction objective",
        ),
        (k.pairing != Pairing::Independent, "a paired C_HE"),
        (!scene.objects.is_empty(), "objects"),
        (walls, "a PEC or PMC wall"),
        (scene.boundary.has_pml(dim), "a PML"),
        (
            scene.time.operator_values == ValuePrecision::Csr,
            "CSR operator storage",
        ),
    ];
    reasons.iter().find(|(r, _)| *r).map(|&(_, why)| why)
}

/// What the streamed build leaves for the run: what [`crate::model::Model`] holds, with
/// the operators in stencil storage (time step 1) instead of CSR matrices.
#[derive(Debug)]
pub struct StreamedModel {
    /// Particles (the generated lattice).
    pub arrangement: Arrangement,
    /// Kernel.
    pub kernel: KernelKind,
    /// b/Δx.
    pub b_over_dx: f64,
    /// Medium.
    pub medium: Medium,
    /// The E and H blocks of the operators (their matrices empty), time step 1.
    pub blocks: CurlOperators,
    /// C_EH at time step 1.
    pub c_eh: StencilOperator,
    /// C_HE at time step 1.
    pub c_he: StencilOperator,
    /// Consistency of the assembled derivatives.
    pub report: AssemblyReport,
    /// dt_max and how it was found.
    pub stability: StabilityEstimate,
    /// The face rows' consistency (there is no wall on this path).
    pub walls: WallReport,
    /// Wall time of assembly and stability analysis (s).
    pub build_seconds: f64,
}

impl StreamedModel {
    /// The rows of the operators ([`CurlRows`]) at time step 1.
    pub fn rows(&self) -> CurlRows<'_> {
        self.blocks.rows_with(&self.c_eh, &self.c_he)
    }

    /// Builds the particles and operators of `scene`, which must take the streamed
    /// path ([`streamed_build_refusal`]).
    ///
    /// # Errors
    /// As [`crate::model::Model::build`] for the same scene: a kernel, b or memory
    /// estimate the scene cannot have.
    pub fn build(scene: &Scene) -> Result<StreamedModel> {
        let t0 = Instant::now();
        if let Some(why) = streamed_build_refusal(scene) {
            return Err(Error::arg(
                "scene",
                format!("the streamed build does not take {why}"),
            ));
        }
        let kernel = scene.kernel_kind()?;
        let layout = scene.layout();
        let b_over_dx = b_over_dx(scene, kernel)?;
        crate::scene::estimate(scene, kernel, b_over_dx, None).check(false)?;
        let lattice = LatticeArrangement::new(
            layout,
            scene.domain.polarization,
            &scene.cells(),
            scene.domain.dx,
            &scene.origin(),
            &scene.periodic_axes(),
        )
        .map_err(|e| Error::scene("domain", e.to_string()))?;
        let medium = Medium::relative(scene.medium.eps_r, scene.medium.mu_r);
        let k = kernel.kernel();
        let b = b_over_dx * lattice.dx;
        let (c_eh, c_he, out) =
            streamed_stencils(&lattice, k.as_ref(), b, medium, scene.kernel.drop_tolerance)?;
        let arrangement = lattice.into_arrangement();
        let (blocks, report) = out.into_blocks(1.0);
        let ew = run_weights(&arrangement, &blocks.e_blocks, medium.eps);
        let hw = run_weights(&arrangement, &blocks.h_blocks, medium.mu);
        let rows = blocks.rows_with(&c_eh, &c_he);
        let stability = match lattice_stable_dt(rows, &ew, &hw, &arrangement) {
            Some(s) => s,
            None => {
                // No closed form: Lanczos on the matrices, rebuilt for it alone.
                let ops = CurlOperators {
                    c_eh: c_eh.to_csr(),
                    c_he: c_he.to_csr(),
                    ..blocks.clone()
                };
                stable_dt(&ops, &ew.to_vec(), &hw.to_vec(), None)
            }
        };
        drop((ew, hw));
        let walls = WallReport {
            boundary_residuals: Some(open_boundary_residuals_of_rows(
                rows,
                &arrangement,
                k.support() * b,
                medium.eps,
                medium.mu,
            )),
            ..WallReport::default()
        };
        let mut model = StreamedModel {
            arrangement,
            kernel,
            b_over_dx,
            medium,
            blocks,
            c_eh,
            c_he,
            report,
            stability,
            walls,
            build_seconds: 0.0,
        };
        model.build_seconds = t0.elapsed().as_secs_f64();
        Ok(model)
    }

    /// Whether the stepper should step from the stencil storage under `mode`: always
    /// for `stencil`; for `auto` when it cuts the matrix bytes of a product by at least
    /// a quarter against CSR (the rule of [`crate::stepper::ValueStore::auto`]).
    pub fn stencil_pays(&self, mode: ValuePrecision) -> bool {
        let pays =
            |op: &StencilOperator| op.matrix_bytes() <= 0.75 * csr_bytes(op.rows(), op.nnz());
        match mode {
            ValuePrecision::Stencil => true,
            ValuePrecision::Auto => pays(&self.c_eh) && pays(&self.c_he),
            ValuePrecision::Csr => false,
        }
    }
}
