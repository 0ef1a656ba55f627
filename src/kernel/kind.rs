//! Kernel selection by name, as used by the CLI, scenes and operator files.

use super::{CubicSpline, Gaussian, QuinticSpline, SmoothingKernel, WendlandC2, WendlandC4};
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
    /// Wendland C2, support 2b ([`WendlandC2`]).
    #[serde(rename = "wendland-c2")]
    WendlandC2,
    /// Wendland C4, support 2b ([`WendlandC4`]).
    #[serde(rename = "wendland-c4")]
    WendlandC4,
    /// Quintic B-spline, support 3b ([`QuinticSpline`]).
    Quintic,
}

/// The names [`KernelKind::parse`] accepts, for error messages.
pub const KERNEL_NAMES: &str = "`cubic`, `gaussian`, `wendland-c2`, `wendland-c4` or `quintic`";

fn default_sigma() -> f64 {
    4.0
}

impl KernelKind {
    /// Parses a kernel name (σ = `sigma` for the Gaussian; see [`KERNEL_NAMES`]). `flag` names the source of the text in
    /// the error.
    pub fn parse(name: &str, sigma: f64, flag: &str) -> Result<Self> {
        let kind = match name {
            "cubic" | "cubic-spline" | "bspline" => KernelKind::Cubic,
            "gaussian" | "gauss" => KernelKind::Gaussian { sigma },
            "wendland-c2" | "wendland_c2" => KernelKind::WendlandC2,
            "wendland-c4" | "wendland_c4" => KernelKind::WendlandC4,
            "quintic" | "quintic-spline" => KernelKind::Quintic,
            other => {
                return Err(Error::arg(
                    flag,
                    format!("unknown kernel `{other}` (expected {KERNEL_NAMES})"),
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
            KernelKind::WendlandC2 => Box::new(WendlandC2),
            KernelKind::WendlandC4 => Box::new(WendlandC4),
            KernelKind::Quintic => Box::new(QuinticSpline),
        }
    }

    /// Short name.
    pub fn name(&self) -> &'static str {
        match self {
            KernelKind::Cubic => "cubic",
            KernelKind::Gaussian { .. } => "gaussian",
            KernelKind::WendlandC2 => "wendland-c2",
            KernelKind::WendlandC4 => "wendland-c4",
            KernelKind::Quintic => "quintic",
        }
    }
}
