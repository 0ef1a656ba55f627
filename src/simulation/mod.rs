//! From a scene to a finished run: the drives, the observers and the run loop, on a
//! [`Model`] (particles and assembled operators, [`crate::model`]).

mod dft;
mod drives;
mod energy_log;
mod exact;
mod field_error;
mod fit;
mod interrupt;
mod observers;
mod petsc_export;
mod plane_wave;
mod probe_phase;
mod probe_stream;
mod progress;
mod run;
mod run_folder;
mod run_options;
mod scattering_error;
mod setup;
mod snapshots;
mod streamed_build;
mod summary;
mod vtk_snapshots;

pub use crate::model::{weights, Model, ObjectOptions, OperatorOptions};
pub use dft::{DftAccumulator, DftFile};
pub use exact::ExactSolution;
pub use fit::check_scene_fits;
pub use interrupt::{clear_interrupt, install_interrupt_handler, interrupted, request_interrupt};
pub use observers::{Probe, ProbeRecord};
pub use petsc_export::{check_petsc_export, write_petsc_export};
pub use plane_wave::{plane_wave_drives, IncidentWave};
pub use probe_stream::{read_probe_traces, ProbeStream, ProbeTrace};
pub use run::Simulation;
pub use run_folder::{RunFolder, LOCK_FILE, PLOTS_FOLDER};
pub use run_options::{RunFinisher, RunOptions};
pub use scattering_error::{mie_error, ScatteringError};
pub use streamed_build::{streamed_build_refusal, StreamedModel};
pub use summary::{FailedRun, ProbePhase, RunSummary};
