//! Smoothing kernels W(x, b) = α_d K(|x|/b) (paper eqs. 2, 5, 6).

mod cubic_spline;
mod gaussian;
mod kind;
mod smoothing_kernel;

pub use cubic_spline::CubicSpline;
pub use gaussian::Gaussian;
pub use kind::KernelKind;
pub use smoothing_kernel::SmoothingKernel;
