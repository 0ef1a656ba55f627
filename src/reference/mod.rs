//! Exact solutions used to validate the solver (vacuum, SI units, constants from
//! [`crate::units`]).
//!
//! - [`HardSource1d`]: 1-D Ex, Hy of an imposed E at a point (the paper's 1-D test).
//! - [`LineCurrent2d`]: 2-D TMz Ez, Hx, Hy of an electric line current.
//! - [`MagneticLineCurrent2d`]: 2-D TEz Hz, Ex, Ey of a magnetic line current (dual).
//!
//! Each takes its excitation as a [`Signal`](crate::source::Signal): a
//! [`TimeProfile`](crate::source::TimeProfile) or closures
//! ([`FnSignal`](crate::source::FnSignal)).

mod hard_source_1d;
mod line_current_2d;
mod magnetic_line_current_2d;
mod quadrature;
mod retarded;

pub use hard_source_1d::HardSource1d;
pub use line_current_2d::{LineCurrent2d, DEFAULT_REL_TOL};
pub use magnetic_line_current_2d::MagneticLineCurrent2d;
