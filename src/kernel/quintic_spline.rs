//! Quintic B-spline kernel (Morris, Fox & Zhu 1997; Liu & Liu 2003).

use super::KernelKind;
use super::SmoothingKernel;
use std::f64::consts::PI;

/// Quintic B-spline, support 3b (J. P. Morris, P. J. Fox, Y. Zhu, J. Comput. Phys.
/// 136 (1997) 214; G. R. Liu, M. B. Liu, *Smoothed Particle Hydrodynamics*, World
/// Scientific 2003, eq. 3.23):
///
/// ```text
/// K(R) = (3 − R)⁵ − 6(2 − R)⁵ + 15(1 − R)⁵   0 ≤ R < 1
///        (3 − R)⁵ − 6(2 − R)⁵                1 ≤ R < 2
///        (3 − R)⁵                            2 ≤ R < 3
///        0                                   R ≥ 3
/// α_d b^d = 1/120, 7/(478π), 1/(120π)   for d = 1, 2, 3
/// ```
///
/// C⁴ (the fifth derivative jumps at the knots). Liu & Liu print 3/(359π) for the 3-D
/// constant; the integral `4π∫₀³ R² K dR = 120π` gives 1/(120π), which the moment
/// tests confirm.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct QuinticSpline;

/// x⁵ for x > 0, else 0 (the truncated power of the B-spline pieces).
fn plus5(x: f64) -> f64 {
    if x > 0.0 {
        let x2 = x * x;
        x2 * x2 * x
    } else {
        0.0
    }
}

/// x⁴ for x > 0, else 0.
fn plus4(x: f64) -> f64 {
    if x > 0.0 {
        let x2 = x * x;
        x2 * x2
    } else {
        0.0
    }
}

impl SmoothingKernel for QuinticSpline {
    fn kind(&self) -> Option<KernelKind> {
        Some(KernelKind::Quintic)
    }

    fn name(&self) -> &'static str {
        "quintic"
    }

    fn support(&self) -> f64 {
        3.0
    }

    fn shape(&self, r: f64) -> f64 {
        if r >= 3.0 {
            return 0.0;
        }
        plus5(3.0 - r) - 6.0 * plus5(2.0 - r) + 15.0 * plus5(1.0 - r)
    }

    /// dK/dR = −5 [(3 − R)⁴₊ − 6(2 − R)⁴₊ + 15(1 − R)⁴₊].
    fn shape_derivative(&self, r: f64) -> f64 {
        if r >= 3.0 {
            return 0.0;
        }
        -5.0 * (plus4(3.0 - r) - 6.0 * plus4(2.0 - r) + 15.0 * plus4(1.0 - r))
    }

    fn unit_normalisation(&self, dim: usize) -> f64 {
        match dim {
            1 => 1.0 / 120.0,
            2 => 7.0 / (478.0 * PI),
            3 => 1.0 / (120.0 * PI),
            _ => panic!("quintic spline: dimension {dim} not in 1..=3"),
        }
    }
}
