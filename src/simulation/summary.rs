//! What a run reports: the summary of a completed run, of a failed one, and the
//! phase error of a probe.

use super::scattering_error::ScatteringError;
use crate::boundary::{BoundaryResiduals, CpmlReport};
use crate::maxwell::GlobalCorrectionReport;
use crate::metrics::ErrorReport;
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
    /// Wall time of the whole run including assembly (s).
    pub wall_s: f64,
    /// Assembly and dt_max (s).
    pub build_s: f64,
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
