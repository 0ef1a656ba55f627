//! Source time profiles s(t), kept apart from where a source is placed (as MEEP
//! separates `src_time` from the source volume).
//!
//! - [`TimeProfile`]: the profiles a scene can name (`kind = "..."` in TOML).
//! - [`Tabulated`]: samples from a CSV file, linearly interpolated.
//! - [`Signal`]: s(t) with its analytic derivative, the interface the exact solutions
//!   of [`crate::reference`] take; [`FnSignal`] wraps two closures.

mod profile;
mod signal;
mod tabulated;

pub use profile::{TimeProfile, NEGLIGIBLE};
pub use signal::{FnSignal, Signal};
pub use tabulated::Tabulated;
