//! Smoothing kernels W(x, b) = α_d K(|x|/b) (paper eqs. 2, 5, 6).

mod cubic_spline;
mod gaussian;
mod kind;
mod limits;
mod smoothing_kernel;

pub use cubic_spline::CubicSpline;
pub use gaussian::Gaussian;
pub use kind::KernelKind;
pub use limits::{check_b_flag, check_b_over_dx, check_sigma, MAX_B_OVER_DX, MAX_SIGMA};
pub use smoothing_kernel::SmoothingKernel;
