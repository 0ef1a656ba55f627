//! Geometry of the scene's objects: shapes that answer "is this point inside?",
//! "how far is the boundary?" and "which way does the boundary face?".
//!
//! Points are `[x, y, z]`; a 2-D scene puts its points at z = 0 and its shapes (the
//! plane ones) ignore z; a 1-D scene puts its coordinate z in `x` and its shapes are
//! unbounded in `y` (a slab or a half-line). 3-D scenes use the solids (sphere, box)
//! and half-spaces. This module depends on nothing else in the crate.

mod outline;
mod polygon;
mod section;
mod shape;

pub use outline::outline;
pub use polygon::{polygon_area, polygon_problem};
pub use section::section;
pub use shape::{Point, Shape};
