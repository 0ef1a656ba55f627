//! From a scene to a finished run: the model (particles and assembled operators), the
//! drives, the observers and the run loop.

mod drives;
mod exact;
mod model;
mod observers;
mod petsc_export;
mod run;

pub use exact::ExactSolution;
pub use model::{weights, Model};
pub use observers::{Probe, ProbeRecord};
pub use petsc_export::{check_petsc_export, write_petsc_export};
pub use run::{ProbePhase, RunOptions, RunSummary, Simulation};
