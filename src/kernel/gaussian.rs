//! Truncated Gaussian kernel (paper eq. 5 and Section 2.3, σ = 4).

use super::KernelKind;
use super::SmoothingKernel;
use std::f64::consts::PI;

/// Gaussian `K(R) = exp(−R²)`, treated as zero for R ≥ σ (paper: σ = 4), with
/// `α_d = 1/(√π b), 1/(π b²), 1/(π^{3/2} b³)` for d = 1, 2, 3.
///
/// The normalisation is the untruncated one, as in the paper; at σ = 4 the missing
/// mass is 1.5·10⁻⁸, 1.1·10⁻⁷ and 5.2·10⁻⁷ for d = 1, 2, 3. Because the truncation
/// is a jump, the first gradient moment `∫ y_a ∂_a W dV` misses −1 by more:
/// 5.2·10⁻⁷, 1.9·10⁻⁶ and 5.9·10⁻⁶ (the jump adds `(S_d/d) σ^d α_d e^{−σ²}`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian {
    /// Truncation radius in units of b.
    pub sigma: f64,
}

impl Default for Gaussian {
    fn default() -> Self {
        Gaussian { sigma: 4.0 }
    }
}

impl SmoothingKernel for Gaussian {
    fn kind(&self) -> Option<KernelKind> {
        Some(KernelKind::Gaussian { sigma: self.sigma })
    }

    fn name(&self) -> &'static str {
        "gaussian"
    }

    fn support(&self) -> f64 {
        self.sigma
    }

    fn shape(&self, r: f64) -> f64 {
        if r < self.sigma {
            (-r * r).exp()
        } else {
            0.0
        }
    }

    fn shape_derivative(&self, r: f64) -> f64 {
        if r < self.sigma {
            -2.0 * r * (-r * r).exp()
        } else {
            0.0
        }
    }

    fn unit_normalisation(&self, dim: usize) -> f64 {
        match dim {
            1 => 1.0 / PI.sqrt(),
            2 => 1.0 / PI,
            3 => 1.0 / PI.powf(1.5),
            _ => panic!("gaussian: dimension {dim} not in 1..=3"),
        }
    }
}
