//! Wendland kernels C2 and C4 (Wendland 1995; Dehnen & Aly 2012).

use super::KernelKind;
use super::SmoothingKernel;
use std::f64::consts::PI;

/// Wendland C2 kernel ψ_{3,1}, support 2b.
///
/// With q = R/2 (R = r/b), the compactly supported radial function of minimal degree
/// that is C² and positive definite in up to three dimensions (H. Wendland, Adv.
/// Comput. Math. 4 (1995) 389, table 1; the SPH normalisations of W. Dehnen and
/// H. Aly, MNRAS 425 (2012) 1068, table 1):
///
/// ```text
/// K(R) = (1 − q)⁴ (1 + 4q)      0 ≤ q < 1,  q = R/2
///        0                      q ≥ 1
/// α_d b^d = 3/4, 7/(4π), 21/(16π)   for d = 1, 2, 3
/// ```
///
/// The same function is used in 1-, 2- and 3-D (positive definite in ℝ³ implies
/// positive definite in ℝ¹ and ℝ²); only α_d changes, from ∫ W dV = 1:
/// `2∫₀¹ (1−q)⁴(1+4q) dq = 2/3`, `2π∫₀¹ q(…) dq = π/7`, `4π∫₀¹ q²(…) dq = 2π/21`,
/// each times 2^d for the support 2b.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WendlandC2;

impl SmoothingKernel for WendlandC2 {
    fn kind(&self) -> Option<KernelKind> {
        Some(KernelKind::WendlandC2)
    }

    fn name(&self) -> &'static str {
        "wendland-c2"
    }

    fn support(&self) -> f64 {
        2.0
    }

    fn shape(&self, r: f64) -> f64 {
        let q = 0.5 * r;
        if q < 1.0 {
            let t = 1.0 - q;
            let t2 = t * t;
            t2 * t2 * (1.0 + 4.0 * q)
        } else {
            0.0
        }
    }

    /// dK/dR = ½ d/dq [(1 − q)⁴(1 + 4q)] = ½ · (−20 q (1 − q)³).
    fn shape_derivative(&self, r: f64) -> f64 {
        let q = 0.5 * r;
        if q < 1.0 {
            let t = 1.0 - q;
            -10.0 * q * t * t * t
        } else {
            0.0
        }
    }

    fn unit_normalisation(&self, dim: usize) -> f64 {
        match dim {
            1 => 3.0 / 4.0,
            2 => 7.0 / (4.0 * PI),
            3 => 21.0 / (16.0 * PI),
            _ => panic!("Wendland C2: dimension {dim} not in 1..=3"),
        }
    }
}

/// Wendland C4 kernel ψ_{3,2}, support 2b.
///
/// With q = R/2 (same sources as [`WendlandC2`]):
///
/// ```text
/// K(R) = (1 − q)⁶ (1 + 6q + 35q²/3)   0 ≤ q < 1,  q = R/2
///        0                            q ≥ 1
/// α_d b^d = 27/32, 9/(4π), 495/(256π)   for d = 1, 2, 3
/// ```
///
/// C⁴, positive definite in up to three dimensions; α_d from `2∫₀¹ K dq = 16/27`,
/// `2π∫₀¹ qK dq = π/9`, `4π∫₀¹ q²K dq = 32π/495`, times 2^d.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WendlandC4;

impl SmoothingKernel for WendlandC4 {
    fn kind(&self) -> Option<KernelKind> {
        Some(KernelKind::WendlandC4)
    }

    fn name(&self) -> &'static str {
        "wendland-c4"
    }

    fn support(&self) -> f64 {
        2.0
    }

    fn shape(&self, r: f64) -> f64 {
        let q = 0.5 * r;
        if q < 1.0 {
            let t = 1.0 - q;
            let t3 = t * t * t;
            t3 * t3 * (1.0 + 6.0 * q + 35.0 / 3.0 * q * q)
        } else {
            0.0
        }
    }

    /// dK/dR = ½ d/dq [(1 − q)⁶(1 + 6q + 35q²/3)] = ½ · (−56/3) q (1 + 5q) (1 − q)⁵.
    fn shape_derivative(&self, r: f64) -> f64 {
        let q = 0.5 * r;
        if q < 1.0 {
            let t = 1.0 - q;
            let t2 = t * t;
            -28.0 / 3.0 * q * (1.0 + 5.0 * q) * t2 * t2 * t
        } else {
            0.0
        }
    }

    fn unit_normalisation(&self, dim: usize) -> f64 {
        match dim {
            1 => 27.0 / 32.0,
            2 => 9.0 / (4.0 * PI),
            3 => 495.0 / (256.0 * PI),
            _ => panic!("Wendland C4: dimension {dim} not in 1..=3"),
        }
    }
}
