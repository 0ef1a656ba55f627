//! Cubic B-spline kernel (paper eq. 6; Monaghan & Lattanzio 1985; Liu & Liu 2003).

use super::KernelKind;
use super::SmoothingKernel;
use std::f64::consts::PI;

/// Cubic B-spline, support 2b:
///
/// ```text
/// K(R) = 2/3 − R² + R³/2     0 ≤ R < 1
///        (2 − R)³ / 6        1 ≤ R < 2
///        0                   R ≥ 2
/// α_d  = 1/b, 15/(7π b²), 3/(2π b³)   for d = 1, 2, 3
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CubicSpline;

impl SmoothingKernel for CubicSpline {
    fn kind(&self) -> Option<KernelKind> {
        Some(KernelKind::Cubic)
    }

    fn name(&self) -> &'static str {
        "cubic"
    }

    fn support(&self) -> f64 {
        2.0
    }

    fn shape(&self, r: f64) -> f64 {
        if r < 1.0 {
            2.0 / 3.0 - r * r + 0.5 * r * r * r
        } else if r < 2.0 {
            let t = 2.0 - r;
            t * t * t / 6.0
        } else {
            0.0
        }
    }

    fn shape_derivative(&self, r: f64) -> f64 {
        if r < 1.0 {
            -2.0 * r + 1.5 * r * r
        } else if r < 2.0 {
            let t = 2.0 - r;
            -0.5 * t * t
        } else {
            0.0
        }
    }

    fn unit_normalisation(&self, dim: usize) -> f64 {
        match dim {
            1 => 1.0,
            2 => 15.0 / (7.0 * PI),
            3 => 3.0 / (2.0 * PI),
            _ => panic!("cubic spline: dimension {dim} not in 1..=3"),
        }
    }
}
