//! What may be written: only regular files, never an input of the same command.
//!
//! An output path that exists and is a symbolic link, a device, a FIFO, a socket or a
//! folder is refused (writing through a temporary file and a rename would replace the
//! node itself — `/dev/null` by a regular file — and writing in place would follow the
//! link). A path that names the same file as an input is refused too.

use crate::error::{Error, Result};
use std::path::Path;

/// Refuses `path` unless it does not exist or is a regular file.
pub fn check_output_file(path: &Path) -> Result<()> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(Error::io(path, e)),
    };
    let ft = meta.file_type();
    if ft.is_file() {
        return Ok(());
    }
    let what = if ft.is_symlink() {
        "a symbolic link"
    } else if ft.is_dir() {
        "a folder"
    } else {
        special_kind(&ft)
    };
    Err(Error::bad_file(
        path,
        format!(
            "is {what}; outputs are written only as regular files (remove it or choose \
             another path)"
        ),
    ))
}

#[cfg(unix)]
fn special_kind(ft: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_char_device() || ft.is_block_device() {
        "a device"
    } else if ft.is_fifo() {
        "a FIFO"
    } else if ft.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> &'static str {
    "not a regular file"
}

/// Whether `a` and `b` name the same existing file (same device and inode).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => same_inode(&x, &y),
        _ => false,
    }
}

#[cfg(unix)]
fn same_inode(x: &std::fs::Metadata, y: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    x.dev() == y.dev() && x.ino() == y.ino()
}

#[cfg(not(unix))]
fn same_inode(_: &std::fs::Metadata, _: &std::fs::Metadata) -> bool {
    false
}

/// Refuses writing `output` (named by `flag`) when it is one of `inputs`.
pub fn check_not_input(output: &Path, inputs: &[&Path], flag: &str) -> Result<()> {
    for i in inputs {
        if same_file(output, i) {
            return Err(Error::arg(
                flag,
                format!(
                    "{} is also an input of this command ({}); it would be overwritten",
                    output.display(),
                    i.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Whether `inner` lies inside folder `outer` (both resolved; false if either does
/// not exist).
pub fn is_inside(inner: &Path, outer: &Path) -> bool {
    match (std::fs::canonicalize(inner), std::fs::canonicalize(outer)) {
        (Ok(i), Ok(o)) => i.starts_with(o),
        _ => false,
    }
}
