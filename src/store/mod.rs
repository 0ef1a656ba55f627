//! The native operator file: assembled operators, particles and metadata on disk.
//!
//! ```text
//! offset  size  content
//! 0       8     magic  b"SPHOP\0\r\n"
//! 8       4     format version, u32 little-endian
//! 12      8     header length H, u64 little-endian
//! 20      H     header (OperatorHeader) in the bincode wire format
//! 20+H    …     payload: per particle set its coordinate arrays then its volumes;
//!               then per matrix (C_EH, C_HE) indptr (u64), indices (u32), data (f64).
//!               Version 2 only: per particle set the order its particles were
//!               given in (u64; empty when the set is stepped in that order).
//!               Each array is a bincode Vec: u64 length, then the elements, LE.
//! end−4   4     CRC-32 of bytes 8 … end−4 (version, header and payload), u32 LE
//! ```
//! Everything is validated on load, lengths against the file size before any
//! allocation, so a damaged or hostile file gives an error naming the file and the
//! problem, never a panic or an allocation bomb.

mod format;
mod read;
mod wire;
mod write;

pub use format::{OperatorHeader, FORMAT_VERSION, FORMAT_VERSION_WITHOUT_ORDER, MAGIC};
pub use read::{read_operator_file, LoadedOperators};
pub use write::write_operator_file;
