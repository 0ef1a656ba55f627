//! Maxwell's curl equations in SPH form: the curl terms of each polarization and the
//! assembled update operators.

mod assembly;
mod chunk_consistency;
mod correction;
mod correction_objective;
mod curl_operators;
mod curl_terms;
mod given_order;
mod global_correction;
mod gradient_memo;
mod lattice_offsets;
mod row_shift;
mod skew;
mod streamed_assembly;
mod term_blocks;

pub use assembly::{assemble_curl, axis_name, AssemblyReport, Medium, TermConsistency};
pub use correction::{correct_curl, Correction, CorrectionStats};
pub use correction_objective::{CorrectionObjective, COMPACT_ALPHA, COMPACT_FLOOR, COMPACT_GAMMA};
pub use curl_operators::{ComponentBlock, CurlOperators, CurlRows};
pub use curl_terms::{e_terms, h_terms, CurlTerm};
pub use given_order::{given_vector_order, vector_in_given_order};
pub use global_correction::{
    correct_curl_global, monomials, GlobalCorrectionReport, MAX_DEGREE as MAX_CORRECTION_DEGREE,
};
pub use lattice_offsets::{snap_lattice_offset, LATTICE_OFFSET_TOLERANCE};
pub use skew::{negative_adjoint, pair_operators, Pairing};
pub use streamed_assembly::{assemble_curl_streamed, RowBlock, StreamedCurl};
pub use term_blocks::{
    all_terms, entry_moments, row_moments, term_gradient, term_residual_stats,
    term_residual_stats_periodic,
};
