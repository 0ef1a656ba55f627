//! Sparse SPH operators: assembly from neighbour pairs and the consistency row sums.

mod builder;
mod consistency;
mod row_entries;
mod sparse;
mod sph_volumes;

pub use builder::{AssemblyStats, GradientOperator, OperatorBuilder};
pub use consistency::{
    gradient_residuals, interior_rows, interpolation_residuals, GradientResiduals,
    ResidualAccumulator, ResidualStats,
};
pub use row_entries::{RowBuffer, RowEntries};
pub use sparse::{dense_to_sparse, sparse_to_dense, SparseMatrix};
pub use sph_volumes::{sph_volumes, sph_volumes_periodic};
