//! Smoothing kernels W(x, b) = α_d K(|x|/b) (paper eqs. 2, 5, 6), and the Wendland C2/C4
//! and quintic-spline kernels common in SPH codes.

mod concrete;
mod cubic_spline;
mod gaussian;
mod kind;
mod limits;
mod quintic_spline;
mod smoothing_kernel;
mod wendland;

pub use concrete::{with_concrete_kernel, KernelTask};
pub use cubic_spline::CubicSpline;
pub use gaussian::Gaussian;
pub use kind::{KernelKind, KERNEL_NAMES};
pub use limits::{check_b_flag, check_b_over_dx, check_sigma, MAX_B_OVER_DX, MAX_SIGMA};
pub use quintic_spline::QuinticSpline;
pub use smoothing_kernel::SmoothingKernel;
pub use wendland::{WendlandC2, WendlandC4};
