//! The one error type of the crate.
//!
//! Contract violations inside the library (a shape mismatch between an operator and a
//! vector) panic with a message; everything a user can get wrong (flags, scene keys,
//! files) comes back as an [`Error`] that names the flag, key or file and the reason.

use std::path::Path;

/// Errors from user input, files and numerical guards.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A command-line flag or API argument is out of its domain.
    #[error("{name}: {reason}")]
    InvalidArgument {
        /// The flag or argument, e.g. `--from`.
        name: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A scene file key is missing, mistyped or out of range.
    #[error("scene key `{key}`: {reason}")]
    Scene {
        /// Dotted TOML key path, e.g. `grid.dx`.
        key: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A file exists but its content is malformed.
    #[error("{path}: {reason}")]
    BadFile {
        /// The file.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An operating-system I/O failure on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The time step is above the stability limit of the assembled operators.
    #[error("{0}")]
    Unstable(String),
    /// The fields became NaN or infinite.
    #[error("{0}")]
    NonFinite(String),
    /// The run was stopped by SIGINT or SIGTERM.
    #[error("{0}")]
    Interrupted(String),
}

/// A number for a message: plain when it is short, in exponent form when it is very
/// large or very small (`1e-200`, not two hundred zeros).
pub fn show_number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An invalid flag or argument.
    pub fn arg(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidArgument {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// An invalid scene key.
    pub fn scene(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Scene {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// A malformed file.
    pub fn bad_file(path: &Path, reason: impl Into<String>) -> Self {
        Error::BadFile {
            path: path.display().to_string(),
            reason: reason.into(),
        }
    }

    /// An I/O error on a file.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
