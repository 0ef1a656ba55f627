//! The in-memory RGB canvas every figure is drawn on, and its atomic PNG encoding.

use crate::error::{Error, Result};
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

/// Encodes an RGB buffer (row-major, 3 bytes per pixel, 8-bit) as PNG at `path` with
/// the `png` crate, written atomically ([`crate::io::write_atomic`]: the destination
/// is untouched on failure).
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
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder
            .write_header()
            .and_then(|mut w| w.write_image_data(rgb).and_then(|()| w.finish()))
            .map_err(|e| Error::bad_file(path, format!("PNG encoding failed: {e}")))?;
    }
    crate::io::write_atomic(path, &bytes)
}
