//! Particle sets (structure of arrays) and the generators of the standard arrangements.

mod arrangement;
mod body_fitted;
mod component;
mod dual;
mod grading;
mod integer_parts;
mod jitter;
mod lattice_sites;
mod layout;
mod moment_volumes;
mod morton;
mod particle_set;
mod periodicity;
mod quadrature_volumes;
mod scanline_order;
mod site_grid;
mod support_ball;
mod volumes;

pub use arrangement::Arrangement;
pub use body_fitted::BodyFitted;
pub use component::{Component, Polarization};
pub use dual::DualRule;
pub use grading::Grading;
pub(crate) use integer_parts::nearest_integer;
pub use jitter::jitter;
pub use lattice_sites::{interior_term_entries, LatticeArrangement, LatticeSet};
pub use layout::Layout;
pub use moment_volumes::{moment_fitted_volumes, MOMENT_CELL_DX};
pub use morton::{inverse_permutation, morton_order};
pub use particle_set::ParticleSet;
pub use periodicity::Periodicity;
pub use quadrature_volumes::quadrature_volumes;
pub use scanline_order::scanline_order;
pub use site_grid::SiteGrid;
pub use support_ball::{ball_inside, inside_along};
pub use volumes::{voronoi_volumes, VolumeRule};
