//! Magic, version and the header of the operator file.

use crate::maxwell::ComponentBlock;
use crate::particles::{Component, Layout, Polarization};
use serde::{Deserialize, Serialize};

/// First 8 bytes of every operator file.
pub const MAGIC: [u8; 8] = *b"SPHOP\0\r\n";

/// Newest format version this build reads and writes; files with a larger version
/// are refused. Version 2 adds, after the matrices, per particle set the order its
/// particles were given in (`Arrangement::file_order`: a u64 array of the set's size,
/// or empty when the set is in that order). A model whose sets are all in the order
/// given is written as version 1, byte for byte as before, so older builds read it.
pub const FORMAT_VERSION: u32 = 2;

/// The version of a file without the given-order section.
pub const FORMAT_VERSION_WITHOUT_ORDER: u32 = 1;

/// Sizes of one stored matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MatrixInfo {
    /// `C_EH` or `C_HE`.
    pub name: String,
    /// Rows.
    pub rows: u64,
    /// Columns.
    pub cols: u64,
    /// Nonzeros.
    pub nnz: u64,
}

/// Everything about the operators except the arrays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OperatorHeader {
    /// Version of sph-op that wrote the file.
    pub crate_version: String,
    /// The kernel's name ([`crate::kernel::KERNEL_NAMES`]).
    pub kernel: String,
    /// Gaussian truncation radius (units of b); 0 for the other kernels.
    pub sigma: f64,
    /// Smoothing length b (m).
    pub b: f64,
    /// b/Δx.
    pub b_over_dx: f64,
    /// Arrangement (None: particles from a file).
    pub layout: Option<Layout>,
    /// Components.
    pub polarization: Polarization,
    /// Spatial dimension.
    pub dim: u32,
    /// Nominal spacing Δx (m).
    pub dx: f64,
    /// Time step folded into the operators (s).
    pub dt: f64,
    /// Largest stable time step (s).
    pub dt_max: f64,
    /// ε (F/m).
    pub eps: f64,
    /// μ (H/m).
    pub mu: f64,
    /// Component → particle set.
    pub component_set: Vec<(Component, u64)>,
    /// E vector layout.
    pub e_blocks: Vec<ComponentBlock>,
    /// H vector layout.
    pub h_blocks: Vec<ComponentBlock>,
    /// Particles per set.
    pub set_sizes: Vec<u64>,
    /// The two matrices, C_EH then C_HE.
    pub matrices: Vec<MatrixInfo>,
    /// Worst interior residual of (9) at assembly, per curl term.
    pub consistency: Vec<(String, f64)>,
    /// The scene the operators were built from (TOML), so `step --ops` can rerun it.
    pub scene: String,
}
