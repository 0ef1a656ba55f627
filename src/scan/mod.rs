//! Sweeps of the smoothing length b against the consistency conditions, and the
//! choice of b.

mod patch;
mod smoothing_length;
mod sweep;

pub use patch::{patch_residuals, PatchResiduals};
pub use smoothing_length::SmoothingLength;
pub use sweep::{scan, Intervals, Roots, ScanConfig, ScanResult, ScanSample};
