//! Reading a small text file (a scene, a tabulated profile) with a size bound, so a
//! device or a huge file is an error rather than an unbounded buffer.

use crate::error::{Error, Result};
use std::io::Read;
use std::path::Path;

/// Largest text input read whole (16 MiB).
pub const MAX_TEXT_BYTES: u64 = 16 << 20;

/// The UTF-8 text of `path`, refused when longer than [`MAX_TEXT_BYTES`].
pub fn read_text_file(path: &Path) -> Result<String> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut bytes = Vec::new();
    file.take(MAX_TEXT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > MAX_TEXT_BYTES {
        return Err(Error::bad_file(
            path,
            format!("longer than {MAX_TEXT_BYTES} bytes; not a text input of sph-op"),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        Error::bad_file(
            path,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}
