//! The least-squares objective of the global correction (scene key
//! `kernel.correction_objective`): which operator the corrected one is kept close to,
//! and the weight ω of every entry in that distance.
//!
//! The global correction ([`super::correct_curl_global`]) takes, among all E←H
//! gradients G that meet its polynomial conditions, the one minimising
//!
//! ```text
//! Σ_ik (G_ik − G⁰_ik)² / ω_ik.
//! ```
//!
//! The solution is `G = G⁰ + Ω Cᵀ λ`: an entry moves in proportion to its ω, so ω
//! decides which neighbours carry the correction.
//!
//! - [`CorrectionObjective::Sph`]: G⁰ is the SPH sum and `ω = W(r, b)/W(0, b)`, the
//!   kernel itself, so the change fades out at the edge of the support. The corrected
//!   operator keeps the SPH operator's width: on a lattice it is the SPH stencil, whose
//!   error is about twice Yee's in 2-D (README, *Irregular particles*).
//! - [`CorrectionObjective::Compact`]: G⁰ = 0 and, with the offset `d = (y_k − x_i)/Δx`
//!   split into its component `d_a` along the derivative's axis and the rest `d_⊥`,
//!
//!   ```text
//!   ω = exp(−α (d_a² + γ |d_⊥|²)) + ω_min,    α = 6, γ = 2, ω_min = 1e-10.
//!   ```
//!
//!   The minimum-weighted-norm solution of the conditions: the moving-least-squares
//!   derivative (Belytschko, Krongauz, Organ, Fleming, Krysl, CMAME 139 (1996) 3,
//!   §3) with a steep weight, made skew-compatible by the column conditions. The weight
//!   favours the nearest neighbours on the derivative's own axis, which are the Yee
//!   stencil's: on a lattice the operator tends to the Yee difference as α grows, and
//!   at α = 6 the entries one row across ((½, 1)Δx) weigh e^{−αγ} = e^{−12} of the
//!   nearest ones ((½, 0)Δx). Larger α gives a still more compact operator but leaves far entries with
//!   weights near rounding, so that the constraint system of a jittered set can no
//!   longer be factored (α = 8 fails at 20 % jitter); smaller α widens the operator
//!   towards the SPH one. α and γ were chosen on the 20 %-jittered TMz line-current
//!   scene (README, *Irregular particles*, the table of α and γ). The floor ω_min
//!   keeps every entry of the pattern in the problem: at 30 % jitter and 40 ppw a row
//!   whose near neighbours cannot meet the conditions alone leaves, without it, only
//!   entries of weight ~e^{−30} to do so, and the constraint system cannot be
//!   factored. At 20 % jitter the floor changes the error in the fourth digit.
//!   Δx is the arrangement's nominal spacing, so on a graded set the weight does not
//!   follow the local spacing.

use crate::kernel::SmoothingKernel;
use serde::{Deserialize, Serialize};

/// α of [`CorrectionObjective::Compact`].
pub const COMPACT_ALPHA: f64 = 6.0;
/// γ of [`CorrectionObjective::Compact`].
pub const COMPACT_GAMMA: f64 = 2.0;
/// ω_min of [`CorrectionObjective::Compact`].
pub const COMPACT_FLOOR: f64 = 1e-10;

/// Which operator the global correction stays close to (`kernel.correction_objective`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CorrectionObjective {
    /// Closest to the SPH sums, weighted by the kernel (default).
    #[default]
    Sph,
    /// The smallest operator in the steep, axis-aligned weight norm (Yee on a lattice).
    Compact,
}

impl CorrectionObjective {
    /// Name as written in scenes.
    pub fn name(self) -> &'static str {
        match self {
            CorrectionObjective::Sph => "sph",
            CorrectionObjective::Compact => "compact",
        }
    }

    /// Whether the corrected operator is measured from the SPH sums (true) or from
    /// zero (false).
    pub fn starts_from_sph(self) -> bool {
        self == CorrectionObjective::Sph
    }

    /// The weight ω of an entry with offset `d` in units of Δx (`r` its length in
    /// metres) for the derivative along `axis`; `w0 = W(0, b)`.
    #[allow(clippy::too_many_arguments)]
    pub fn weight(
        self,
        kernel: &dyn SmoothingKernel,
        r: f64,
        b: f64,
        dim: usize,
        w0: f64,
        d: [f64; 3],
        axis: usize,
    ) -> f64 {
        match self {
            CorrectionObjective::Sph => kernel.value(r, b, dim) / w0,
            CorrectionObjective::Compact => {
                let along = d[axis] * d[axis];
                let across = d.iter().map(|x| x * x).sum::<f64>() - along;
                (-COMPACT_ALPHA * (along + COMPACT_GAMMA * across)).exp() + COMPACT_FLOOR
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;

    #[test]
    fn compact_weight_prefers_the_nearest_neighbour_on_the_derivative_axis() {
        let k = CubicSpline;
        let w =
            |d: [f64; 3], axis| CorrectionObjective::Compact.weight(&k, 0.0, 1.0, 2, 1.0, d, axis);
        let yee = w([0.5, 0.0, 0.0], 0);
        let across = w([0.5, 1.0, 0.0], 0);
        assert!((yee - (-1.5f64).exp() - COMPACT_FLOOR).abs() < 1e-15);
        assert!((across - (-13.5f64).exp() - COMPACT_FLOOR).abs() < 1e-15);
        assert!(across / yee < 1e-5);
        // The same offset is "across" for the other axis.
        assert!(w([0.5, 0.0, 0.0], 1) < yee);
    }

    #[test]
    fn sph_weight_is_the_normalised_kernel() {
        let k = CubicSpline;
        let w0 = k.value(0.0, 0.1, 2);
        let w = CorrectionObjective::Sph.weight(&k, 0.05, 0.1, 2, w0, [0.5, 0.0, 0.0], 0);
        assert!((w - k.value(0.05, 0.1, 2) / w0).abs() < 1e-15);
    }
}
