//! Fixed-radius neighbour search between a target set and a source set.

mod brute_force;
mod cell_list;
mod pairs;

pub use brute_force::{brute_force_pairs, brute_force_pairs_periodic};
pub use cell_list::CellList;
pub use pairs::{neighbour_pairs, neighbour_pairs_periodic, NeighbourPairs};
