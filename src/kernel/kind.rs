//! Kernel selection by name, as used by the CLI, scenes and operator files.

use super::{CubicSpline, Gaussian, SmoothingKernel};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// The kernels known by name.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", tag = "name")]
pub enum KernelKind {
    /// Cubic B-spline, eq. (6).
    Cubic,
    /// Gaussian truncated at R = `sigma`, eq. (5).
    Gaussian {
        /// Truncation radius in units of b.
        #[serde(default = "default_sigma")]
        sigma: f64,
    },
}

fn default_sigma() -> f64 {
    4.0
}

impl KernelKind {
    /// Parses `cubic` or `gaussian` (σ = `sigma`). `flag` names the source of the text in
    /// the error.
    pub fn parse(name: &str, sigma: f64, flag: &str) -> Result<Self> {
        let kind = match name {
            "cubic" | "cubic-spline" | "bspline" => KernelKind::Cubic,
            "gaussian" | "gauss" => KernelKind::Gaussian { sigma },
            other => {
                return Err(Error::arg(
                    flag,
                    format!("unknown kernel `{other}` (expected `cubic` or `gaussian`)"),
                ))
            }
        };
        kind.validate(flag)?;
        Ok(kind)
    }

    /// Checks the parameters (0 < σ ≤ [`super::MAX_SIGMA`]).
    pub fn validate(&self, flag: &str) -> Result<()> {
        if let KernelKind::Gaussian { sigma } = self {
            super::check_sigma(*sigma).map_err(|reason| Error::arg(flag, reason))?;
        }
        Ok(())
    }

    /// The kernel as a trait object.
    pub fn kernel(&self) -> Box<dyn SmoothingKernel> {
        match *self {
            KernelKind::Cubic => Box::new(CubicSpline),
            KernelKind::Gaussian { sigma } => Box::new(Gaussian { sigma }),
        }
    }

    /// Short name.
    pub fn name(&self) -> &'static str {
        match self {
            KernelKind::Cubic => "cubic",
            KernelKind::Gaussian { .. } => "gaussian",
        }
    }
}
