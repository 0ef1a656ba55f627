//! Planar geometry of the scene's objects: shapes that answer "is this point inside?",
//! "how far is the boundary?" and "which way does the boundary face?".
//!
//! Points are `[x, y]`; a 1-D scene puts its coordinate z in `x` and its shapes are
//! unbounded in `y` (a slab or a half-line). This module depends on nothing else in
//! the crate.

mod outline;
mod polygon;
mod shape;

pub use outline::outline;
pub use polygon::{polygon_area, polygon_problem};
pub use shape::Shape;
