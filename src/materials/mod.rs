//! Per-particle materials: the `[[object]]` regions of a scene sampled on the particles
//! (with subpixel averaging) and folded into the assembled curl operators.

mod at_point;
mod cell_average;
mod material_map;
mod pec_surface;
mod region;
mod sampling;

pub use at_point::ON_INTERFACE_FRACTION;
pub use cell_average::{CellAverage, SUBPIXEL_SAMPLES};
pub use material_map::MaterialMap;
pub use region::{Material, Region};
