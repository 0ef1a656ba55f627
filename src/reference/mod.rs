//! Exact solutions used to validate the solver (vacuum, SI units, constants from
//! [`crate::units`]).
//!
//! - [`HardSource1d`]: 1-D Ex, Hy of an imposed E at a point (the paper's 1-D test).
//! - [`LineCurrent2d`]: 2-D TMz Ez, Hx, Hy of an electric line current.
//! - [`MagneticLineCurrent2d`]: 2-D TEz Hz, Ex, Ey of a magnetic line current (dual).
//! - [`HertzianDipole`]: 3-D E and H of an electric or magnetic point current element
//!   ([`DipoleKind`]) in a homogeneous medium, near, intermediate and far terms.
//! - [`MieCylinder`]: time-harmonic plane wave scattered by an infinite circular
//!   cylinder (dielectric or PEC), Ez (TMz) or Hz (TEz), as the Mie series.
//! - [`FresnelSlab`]: time-harmonic plane wave through a dielectric slab at normal
//!   incidence (r, t and the field everywhere).
//! - [`bessel`]: J_n, Y_n, their derivatives and H_n^(1) for integer n, real x > 0.
//!
//! The time-domain references take their excitation as a [`Signal`](crate::source::Signal): a
//! [`TimeProfile`](crate::source::TimeProfile) or closures
//! ([`FnSignal`](crate::source::FnSignal)).

pub mod bessel;
mod fresnel_slab;
mod hard_source_1d;
mod hertzian_dipole;
mod line_current_2d;
mod magnetic_line_current_2d;
mod mie_cylinder;
mod quadrature;
mod retarded;

pub use fresnel_slab::FresnelSlab;
pub use hard_source_1d::HardSource1d;
pub use hertzian_dipole::{DipoleKind, HertzianDipole};
pub use line_current_2d::{LineCurrent2d, DEFAULT_REL_TOL};
pub use magnetic_line_current_2d::MagneticLineCurrent2d;
pub use mie_cylinder::{MieCylinder, MiePolarization, MieRegion};
