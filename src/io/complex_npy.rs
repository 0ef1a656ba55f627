//! Complex `.npy` arrays (`<c16`), written with the `npyz` crate.

use crate::error::Result;
use crate::io::write_atomic_with;
use npyz::WriterBuilder;
use num_complex::Complex64;
use std::path::Path;

/// Writes `data` as a 1-D complex128 `.npy` file, atomically.
pub fn write_npy_c128(path: &Path, data: &[Complex64]) -> Result<()> {
    write_atomic_with(path, |w| {
        let mut writer = npyz::WriteOptions::<Complex64>::new()
            .default_dtype()
            .shape(&[data.len() as u64])
            .writer(w)
            .begin_nd()?;
        writer.extend(data.iter().copied())?;
        writer.finish()
    })
}
