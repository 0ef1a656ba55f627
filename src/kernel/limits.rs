//! Upper bounds on the kernel parameters, with the reason for each.
//!
//! - b/Δx ≤ [`MAX_B_OVER_DX`]: every condition (7)–(9) that can be met is met below
//!   b/Δx = 2 (README, consistency scan); a wider support only adds neighbours — about
//!   (2 b/Δx)^d per row for the cubic spline — and therefore memory and time.
//! - Gaussian σ ≤ [`MAX_SIGMA`]: the kernel at R = σ is exp(−σ²) of its peak, below
//!   double-precision rounding (2.2e-16) from σ ≈ 6; a larger σ adds neighbours whose
//!   weights do not change a single bit of the sums.

use crate::error::{show_number, Error, Result};

/// Largest accepted b/Δx.
pub const MAX_B_OVER_DX: f64 = 4.0;

/// Largest accepted Gaussian truncation radius σ (units of b).
pub const MAX_SIGMA: f64 = 8.0;

/// Checks a b/Δx; the reason names the bounds.
pub fn check_b_over_dx(r: f64) -> std::result::Result<(), String> {
    if r.is_finite() && r > 0.0 && r <= MAX_B_OVER_DX {
        Ok(())
    } else {
        Err(format!(
            "b/dx must be in (0, {MAX_B_OVER_DX}], got {} (wider supports only add \
             neighbours: every consistency condition that can be met is met below 2)",
            show_number(r)
        ))
    }
}

/// Checks a b/Δx given as flag `flag`.
pub fn check_b_flag(r: f64, flag: &str) -> Result<()> {
    check_b_over_dx(r).map_err(|reason| Error::arg(flag, reason))
}

/// Checks a Gaussian σ; the reason names the bounds.
pub fn check_sigma(sigma: f64) -> std::result::Result<(), String> {
    if sigma.is_finite() && sigma > 0.0 && sigma <= MAX_SIGMA {
        Ok(())
    } else {
        Err(format!(
            "gaussian sigma must be a positive number ≤ {MAX_SIGMA}, got {} (beyond σ ≈ 6 the \
             kernel's tail exp(−σ²) is below double-precision rounding and only adds \
             neighbours)",
            show_number(sigma)
        ))
    }
}
