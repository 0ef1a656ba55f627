//! Leapfrog time stepping by sparse matrix–vector products.

mod active_set;
mod fused_schedule;
mod fused_step;
mod lattice_spectrum;
mod loss;
mod operator_rows;
mod patch_bound;
mod run_length;
mod shared_field;
mod spmv;
mod stability;
mod state;
mod stencil;
mod stencil_builder;
mod streamed_stencils;
mod uniform_block;
mod value_store;

pub use active_set::{ActiveRows, ActiveSet};
pub use fused_schedule::{FusedSchedule, TILE_NNZ};
pub use lattice_spectrum::{lattice_lambda_max, lattice_lambda_max_of_rows};
pub use loss::LossRows;
pub use operator_rows::{pattern_within_transpose, OperatorRows, StoredRows};
pub use run_length::{EntryWeights, RunLengthWeights};
pub use spmv::{RowPartition, SpmvKernel};
pub use stability::{
    lambda_bounds, lattice_stable_dt, patch_lambda_lower, skew_defect, skew_defect_of_rows,
    stable_dt, whole_side_lambda_bounds, LambdaBounds, StabilityEstimate,
};
pub use state::{Drive, DriveMode, DriveSignal, Stepper};
pub use stencil::{StencilOperator, LANES, MIN_RUN};
pub use stencil_builder::StencilBuilder;
pub use streamed_stencils::{streamed_stencils, STREAM_BLOCK_ROWS};
pub use value_store::{csr_bytes, csr_matrix_bytes, OperatorStorage, ValueStore};
