//! Sparse SPH operators: assembly from neighbour pairs and the consistency row sums.

mod builder;
mod consistency;
mod sparse;

pub use builder::{AssemblyStats, GradientOperator, OperatorBuilder};
pub use consistency::{
    gradient_residuals, interior_rows, interpolation_residuals, GradientResiduals, ResidualStats,
};
pub use sparse::{dense_to_sparse, sparse_to_dense, SparseMatrix};
