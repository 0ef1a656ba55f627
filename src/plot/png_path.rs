//! The file name of a figure: it is a PNG image, so the name must end in `.png`.

use crate::error::{Error, Result};
use std::path::Path;

/// Whether `path` ends in `.png` (any case).
pub fn is_png_path(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// Refuses a figure path given as `flag` unless it ends in `.png` and may be written
/// (see [`crate::io::check_output_file`]).
pub fn check_png_path(path: &Path, flag: &str) -> Result<()> {
    if !is_png_path(path) {
        return Err(Error::arg(
            flag,
            format!(
                "{}: figures are written as PNG images; the file name must end in .png",
                path.display()
            ),
        ));
    }
    crate::io::check_output_file(path).map_err(|e| Error::arg(flag, e.to_string()))
}
