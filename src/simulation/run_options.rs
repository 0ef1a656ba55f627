//! What a run is asked to do beyond the scene: step count, output folder, progress bar,
//! the files it reads, and the last outputs of a completed run.

use super::run::Simulation;
use crate::error::Result;
use std::path::{Path, PathBuf};

/// Called at the end of a completed run with the output folder (still claimed by the
/// run, probes flushed); returns the files it wrote, relative to the folder, which the
/// summary lists. `sph-op step` draws its pictures here.
pub type RunFinisher =
    std::sync::Arc<dyn Fn(&Simulation, &Path) -> Result<Vec<String>> + Send + Sync>;

/// How to run.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Override of the scene's step count.
    pub steps: Option<usize>,
    /// Folder for outputs (probes, energy, snapshots, summary); none: nothing written.
    pub out_dir: Option<PathBuf>,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Files the run reads (scene, operator file); none may lie inside `out_dir`.
    pub inputs: Vec<PathBuf>,
    /// Last outputs of a completed run with an output folder (none: nothing more).
    pub finish: Option<RunFinisher>,
}

impl std::fmt::Debug for RunOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("steps", &self.steps)
            .field("out_dir", &self.out_dir)
            .field("progress", &self.progress)
            .field("inputs", &self.inputs)
            .field("finish", &self.finish.as_ref().map(|_| "Fn"))
            .finish()
    }
}
