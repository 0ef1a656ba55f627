//! Particle sets (structure of arrays) and the generators of the standard arrangements.

mod arrangement;
mod body_fitted;
mod component;
mod grading;
mod jitter;
mod layout;
mod morton;
mod particle_set;
mod periodicity;
mod support_ball;
mod volumes;

pub use arrangement::Arrangement;
pub use body_fitted::BodyFitted;
pub use component::{Component, Polarization};
pub use grading::Grading;
pub use jitter::jitter;
pub use layout::Layout;
pub use morton::{inverse_permutation, morton_order};
pub use particle_set::ParticleSet;
pub use periodicity::Periodicity;
pub use support_ball::ball_inside;
pub use volumes::{voronoi_volumes, VolumeRule};
