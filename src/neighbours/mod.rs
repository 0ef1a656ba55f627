//! Fixed-radius neighbour search between a target set and a source set.

mod brute_force;
mod cell_list;
mod neighbour_source;
mod pairs;

pub use brute_force::{brute_force_pairs, brute_force_pairs_periodic};
pub use cell_list::CellList;
pub use neighbour_source::{LatticeNeighbours, NeighbourSource, SearchedSet};
pub use pairs::{neighbour_pairs, neighbour_pairs_periodic, NeighbourPairs};
