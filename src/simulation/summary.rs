//! What a run reports: the summary of a completed run (and how it is put together
//! from the simulation and the run's measurements), of a failed one, and the phase
//! error of a probe.

use super::run::Simulation;
use super::scattering_error::{mie_error, ScatteringError};
use crate::boundary::{BoundaryResiduals, CpmlReport};
use crate::error::Result;
use crate::maxwell::GlobalCorrectionReport;
use crate::metrics::ErrorReport;
use crate::scene::ReferenceKind;
use serde::Serialize;

/// What `sph-op step --json` prints, and `summary.json` of a completed run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// `"completed"`.
    pub status: String,
    /// Scene name.
    pub scene: String,
    /// Steps taken.
    pub steps: usize,
    /// Time step (s).
    pub dt: f64,
    /// Largest stable time step (s).
    pub dt_max: f64,
    /// dt / dt_max.
    pub courant: f64,
    /// Particles over all distinct sets.
    pub particles: usize,
    /// Field unknowns.
    pub unknowns: usize,
    /// Nonzeros of C_EH + C_HE.
    pub nnz: usize,
    /// Kernel name.
    pub kernel: String,
    /// b/Δx used.
    pub b_over_dx: f64,
    /// Layout name.
    pub layout: String,
    /// Polarization.
    pub polarization: String,
    /// Worst interior residual of condition (9) over the assembled derivatives.
    pub consistency_grad1: Option<f64>,
    /// Wall time of the whole run (s): the build, the setup, the steps with their
    /// outputs and the final error against the reference.
    pub wall_s: f64,
    /// Assembly and dt_max (s).
    pub build_s: f64,
    /// How the operators were built: `"streamed"` (straight into stencil storage, on a
    /// plain vacuum lattice, no CSR matrix held) or `"stored"` (as CSR matrices,
    /// assembled or read from an operator file, then given their stepping storage).
    pub assembly: String,
    /// Preparing the stepper on the built operators (s): sources, probes, PML, the
    /// stepping storage of the operators and the active set.
    pub setup_s: f64,
    /// Time stepping alone (s).
    pub step_s: f64,
    /// `(U_end − U_0)/U_0` of the discrete energy after the last drive stopped
    /// (null if a drive acts until the end or the field is zero).
    pub energy_drift: Option<f64>,
    /// Error against the scene's reference at the final time (null without one).
    pub error: Option<ErrorReport>,
    /// Component the error is measured on.
    pub error_component: Option<String>,
    /// Phase error of each probe on the reference component against the exact
    /// solution at the probe's position (cross-correlation shift, see
    /// [`crate::metrics::phase_error`]), at the source's frequency.
    pub probe_phase: Vec<ProbePhase>,
    /// Output folder, if any.
    pub output_dir: Option<String>,
    /// What the global correction did (`kernel.correction = "global"`), else null.
    pub global_correction: Option<GlobalCorrectionReport>,
    /// The Mie comparison (`[reference] kind = "mie_cylinder"`), else null.
    pub scattering_error: Option<ScatteringError>,
    /// The PML (`[boundary]` faces of kind `pml`), else null.
    pub pml: Option<CpmlReport>,
    /// (8)/(9) residuals on the rows whose support crosses a face of the domain box:
    /// `wrapped` (periodic faces only: interior after the wrap), `open` (boundary rows
    /// as assembled) and `with_walls` (after PEC/PMC, the held rows left out and
    /// counted in `held_excluded`); null for operators read from a file.
    pub boundary_residuals: Option<BoundaryResiduals>,
    /// Lossy rows `[E, H]` (conductive materials).
    pub lossy_rows: [usize; 2],
    /// Files written into the output folder, relative to it, besides the snapshots.
    pub files: Vec<String>,
    /// Snapshot steps written (`snapshots/<component>_<step>.npy`, one file per
    /// component and step).
    pub snapshots: usize,
    /// The last snapshot file, relative to the output folder.
    pub last_snapshot: Option<String>,
}

/// `summary.json` of a run that stopped early.
#[derive(Debug, Clone, Serialize)]
pub struct FailedRun {
    /// `"failed"`.
    pub status: String,
    /// Scene name.
    pub scene: String,
    /// Why the run stopped.
    pub reason: String,
    /// Steps asked for.
    pub steps_requested: usize,
    /// Last step whose fields were finite (the steps taken before the failure).
    pub last_good_step: usize,
    /// Snapshot steps written.
    pub snapshots: usize,
    /// The last snapshot written, relative to the output folder.
    pub last_snapshot: Option<String>,
    /// Rows in `probes.csv`.
    pub probe_rows: usize,
    /// Files in the output folder besides the snapshots, relative to it.
    pub files: Vec<String>,
}

/// Phase error of one probe.
#[derive(Debug, Clone, Serialize)]
pub struct ProbePhase {
    /// Probe name.
    pub probe: String,
    /// Time shift (s), positive when the computed signal is late.
    pub shift_s: f64,
    /// Shift as a fraction of the source period.
    pub periods: f64,
}

/// What the run loop measured, for [`Simulation::completed_summary`].
pub(super) struct CompletedRun {
    /// Seconds of the run (without the build).
    pub wall_s: f64,
    /// Seconds in the step loop.
    pub step_s: f64,
    /// Energy drift once the drives are off.
    pub energy_drift: Option<f64>,
    /// Phase errors of the probes.
    pub probe_phase: Vec<ProbePhase>,
    /// The output folder, if any.
    pub output_dir: Option<String>,
    /// Files written, relative to the output folder.
    pub files: Vec<String>,
    /// Snapshots written.
    pub snapshots: usize,
    /// The last snapshot file, relative to the output folder.
    pub last_snapshot: Option<String>,
}

impl Simulation {
    /// The summary of a completed run: the scene's sizes and operators, the run's
    /// measurements, and the errors against the scene's reference (fields now, and the
    /// Mie scattering error of the DFTs).
    pub(super) fn completed_summary(&self, run: CompletedRun) -> Result<RunSummary> {
        let t_error = std::time::Instant::now();
        let error = self.error_now();
        let error_s = t_error.elapsed().as_secs_f64();
        let [eh, he] = self.stepper.operator_shapes();
        let dt = self.stepper.dt();
        Ok(RunSummary {
            status: "completed".into(),
            scene: self.scene.name.clone(),
            steps: self.stepper.steps(),
            dt,
            dt_max: self.stability.dt_max,
            courant: dt / self.stability.dt_max,
            particles: self.arrangement.particle_count(),
            unknowns: eh.0 + he.0,
            nnz: eh.2 + he.2,
            kernel: self.kernel_name.clone(),
            b_over_dx: self.b_over_dx,
            layout: self
                .arrangement
                .layout
                .map(|l| l.name().to_string())
                .unwrap_or_else(|| "file".into()),
            polarization: self.scene.domain.polarization.name().into(),
            consistency_grad1: self.report.as_ref().map(|r| r.worst_interior_grad1()),
            wall_s: self.build_seconds + self.setup_seconds + run.wall_s + error_s,
            build_s: self.build_seconds,
            assembly: self.assembly.to_string(),
            setup_s: self.setup_seconds,
            step_s: run.step_s,
            energy_drift: run.energy_drift,
            error_component: error.as_ref().map(|(_, c)| c.clone()),
            error: error.map(|(e, _)| e),
            probe_phase: run.probe_phase,
            output_dir: run.output_dir,
            global_correction: self.global_correction.clone(),
            scattering_error: match self.scene.reference.as_ref().map(|r| r.kind) {
                Some(ReferenceKind::MieCylinder) => mie_error(
                    &self.scene,
                    &self.arrangement,
                    &self.stepper.operator_rows(),
                    &self.dft,
                    self.incident.as_ref(),
                )?,
                _ => None,
            },
            pml: self.pml.clone(),
            boundary_residuals: self.boundary_residuals.clone(),
            lossy_rows: self.stepper.lossy_rows().into(),
            files: run.files,
            snapshots: run.snapshots,
            last_snapshot: run.last_snapshot,
        })
    }
}
