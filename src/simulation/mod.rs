//! From a scene to a finished run: the model (particles and assembled operators), the
//! drives, the observers and the run loop.

mod drives;
mod exact;
mod model;
mod observers;
mod run;

pub use exact::ExactSolution;
pub use model::{weights, Model, OperatorOptions};
pub use observers::{Probe, ProbeRecord};
pub use run::{ProbePhase, RunOptions, RunSummary, Simulation};
