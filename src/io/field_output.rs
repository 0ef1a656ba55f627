//! Field snapshots as `.npy` files, with the particle coordinates beside them.
//!
//! `write_field_npy(dir, "ez_000100", &ez)` writes `dir/ez_000100.npy`, a 1-D `<f8`
//! array; `write_coordinates_npy(dir, "ez_xy", &set)` writes `dir/ez_xy.npy`, an
//! `N × dim` `<f8` array whose row `i` is the position of particle `i`, so that
//! `numpy.load` of both gives a scatter plot directly. The folder is created if
//! needed; files are written atomically.

use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use crate::io::npy::{write_elements, write_npy_f64};
use crate::io::npy_header::{npy_header, NpyDtype};
use crate::particles::ParticleSet;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `dir/name.npy` (`.npy` not repeated), after checking that `name` is a plain file
/// name, and with `dir` created.
fn target(dir: &Path, name: &str) -> Result<PathBuf> {
    let plain = !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\'])
        && !name.contains('\0');
    if !plain {
        return Err(Error::arg(
            "name",
            format!("'{name}' is not a plain file name (no folders, not empty)"),
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let file = if name.ends_with(".npy") {
        name.to_string()
    } else {
        format!("{name}.npy")
    };
    Ok(dir.join(file))
}

/// Writes `values` as the 1-D `<f8` array `dir/name.npy`; returns the path written.
pub fn write_field_npy(dir: &Path, name: &str, values: &[f64]) -> Result<PathBuf> {
    let path = target(dir, name)?;
    write_npy_f64(&path, &[values.len()], values)?;
    Ok(path)
}

/// Writes the positions of `set` as the `N × dim` `<f8` array `dir/name.npy`
/// (row `i` = particle `i`); returns the path written.
pub fn write_coordinates_npy(dir: &Path, name: &str, set: &ParticleSet) -> Result<PathBuf> {
    let path = target(dir, name)?;
    let (n, d) = (set.len(), set.dim());
    let header = npy_header(NpyDtype::F64, &[n, d]);
    write_atomic_with(&path, |w| {
        w.write_all(&header)?;
        write_elements(
            w,
            (0..n).flat_map(|i| (0..d).map(move |a| set.axis(a)[i].to_le_bytes())),
        )
    })?;
    Ok(path)
}
