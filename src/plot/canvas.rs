//! The in-memory RGB canvas every figure is drawn on, and its atomic PNG encoding.

use crate::error::{Error, Result};
use plotters::prelude::{BitMapBackend, DrawingBackend};
use std::fmt::Display;
use std::path::Path;

/// Largest accepted width or height in pixels.
const MAX_SIDE: u32 = 16_384;

/// A white RGB buffer of `width × height` pixels, after checking the size.
pub(crate) fn blank_canvas(width: u32, height: u32) -> Result<Vec<u8>> {
    if !(64..=MAX_SIDE).contains(&width) || !(64..=MAX_SIDE).contains(&height) {
        return Err(Error::arg(
            "size",
            format!("image size {width}×{height} px is outside 64…{MAX_SIDE} px per side"),
        ));
    }
    Ok(vec![255u8; 3 * width as usize * height as usize])
}

/// Converts a plotters drawing error into the crate's error.
pub(crate) fn draw_error(e: impl Display) -> Error {
    Error::arg("plot", format!("rendering failed: {e}"))
}

/// Encodes an RGB buffer as PNG at `path`, through a temporary file in the same folder
/// renamed into place (the destination is untouched on failure).
///
/// The PNG encoder is the one plotters' bitmap backend uses (its `bitmap_encoder`
/// feature); it writes to a path, hence the temporary file rather than
/// [`crate::io::write_atomic`], which this mirrors.
pub(crate) fn write_png(path: &Path, rgb: &[u8], width: u32, height: u32) -> Result<()> {
    assert_eq!(
        rgb.len(),
        3 * width as usize * height as usize,
        "RGB buffer size does not match {width}×{height}"
    );
    if !super::is_png_path(path) {
        return Err(Error::bad_file(
            path,
            "figures are written as PNG images; the file name must end in .png",
        ));
    }
    crate::io::check_output_file(path)?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::bad_file(path, "not a file name"))?
        .to_string_lossy()
        .into_owned();
    // The encoder picks the format from the extension: keep `.png` last.
    let tmp = dir.join(format!(".{name}.tmp{}.png", std::process::id()));
    let result = (|| -> Result<()> {
        // Creating the file first gives a proper I/O error (missing folder, permissions).
        let _ = std::fs::remove_file(&tmp);
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| Error::io(path, e))?;
        {
            let mut backend = BitMapBackend::new(&tmp, (width, height));
            backend
                .blit_bitmap((0, 0), (width, height), rgb)
                .map_err(|e| Error::bad_file(path, format!("PNG encoding failed: {e}")))?;
            backend
                .present()
                .map_err(|e| Error::bad_file(path, format!("PNG encoding failed: {e}")))?;
        }
        std::fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| Error::io(path, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
