//! Source time profiles s(t), kept apart from where a source is placed (as MEEP
//! separates `src_time` from the source volume).
//!
//! - [`TimeProfile`]: the profiles a scene can name (`kind = "..."` in TOML); the type
//!   and its tags (`profile.rs`), its formulas (`profile_formulas.rs`), its time
//!   support (`profile_support.rs`) and its parameter checks (`profile_checks.rs`).
//! - [`Tabulated`]: samples from a CSV file, linearly interpolated.
//! - [`Signal`]: s(t) with its analytic derivative, the interface the exact solutions
//!   of [`crate::reference`] take; [`FnSignal`] wraps two closures.

mod profile;
mod profile_checks;
mod profile_formulas;
mod profile_support;
mod signal;
mod tabulated;

pub use profile::TimeProfile;
pub use profile_support::NEGLIGIBLE;
pub use signal::{FnSignal, Signal};
pub use tabulated::Tabulated;
