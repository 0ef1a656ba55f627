//! How a scene chooses its smoothing length.

use super::patch::patch_residuals;
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::particles::Layout;
use serde::{Deserialize, Serialize};

/// The smoothing length b of a scene.
///
/// - `Ratio(r)`: b = r · Δx.
/// - `Auto`: the smallest b/Δx in `AUTO_RANGE` (0.2 to 2) where the first-order condition (9)
///   holds exactly on interior rows of the scene's layout (the first root of the signed
///   (9) residual, to 1e-6). On uniform lattices this is the narrowest consistent
///   kernel, the cheapest per step; with nearest neighbours only it reproduces the
///   staggered central difference. An error if no root exists in the range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SmoothingLength {
    /// b = ratio · Δx.
    Ratio(f64),
    /// First root of the (9) residual.
    Auto,
}

/// Bisection resolution of [`SmoothingLength::Auto`] in b/Δx (finer than the scan's
/// 1e-6 so that the chosen b satisfies (9) to rounding-level accuracy).
pub const AUTO_RESOLUTION: f64 = 1e-12;

/// Range searched by [`SmoothingLength::Auto`], in b/Δx.
pub const AUTO_RANGE: (f64, f64) = (0.2, 2.0);

impl SmoothingLength {
    /// b/Δx for the given kernel, layout and dimension.
    pub fn ratio(&self, kernel: KernelKind, layout: Layout, dim: usize) -> Result<f64> {
        match *self {
            SmoothingLength::Ratio(r) => {
                if r.is_finite() && r > 0.0 {
                    Ok(r)
                } else {
                    Err(Error::arg("b", format!("b/Δx must be positive, got {r}")))
                }
            }
            SmoothingLength::Auto => {
                let f = |r: f64| patch_residuals(kernel, layout, dim, r).map(|p| p.diagonal);
                let step = 0.005;
                let mut a = AUTO_RANGE.0;
                let mut fa = f(a)?;
                while a < AUTO_RANGE.1 {
                    let b = a + step;
                    let fb = f(b)?;
                    if fa == 0.0 {
                        return Ok(a);
                    }
                    if fa.signum() != fb.signum() {
                        let (mut lo, mut hi, mut flo) = (a, b, fa);
                        while hi - lo > AUTO_RESOLUTION {
                            let m = 0.5 * (lo + hi);
                            let fm = f(m)?;
                            if fm.signum() == flo.signum() {
                                lo = m;
                                flo = fm;
                            } else {
                                hi = m;
                            }
                        }
                        return Ok(0.5 * (lo + hi));
                    }
                    a = b;
                    fa = fb;
                }
                Err(Error::arg(
                    "b",
                    format!(
                        "automatic b: no root of the (9) residual for kernel {} and layout {} \
                         in b/Δx ∈ [{}, {}]",
                        kernel.name(),
                        layout.name(),
                        AUTO_RANGE.0,
                        AUTO_RANGE.1
                    ),
                ))
            }
        }
    }
}
