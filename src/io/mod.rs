//! Files: atomic writes, particle files, `.npy`/`.npz` arrays, operator files.

mod atomic;

pub use atomic::{write_atomic, write_atomic_with};
