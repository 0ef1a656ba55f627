//! Write-then-rename, so that a failed write never leaves a half-written file.
//! Only regular files are written ([`super::check_output_file`]).

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same folder, then renames
/// it into place. On error the destination is untouched and the temporary removed.
/// A destination that exists and is not a regular file (a symbolic link, a device, a
/// FIFO, a folder) is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], with the content produced by `fill` into a buffered writer.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::bad_file(path, "not a file name"))?
        .to_string_lossy()
        .into_owned();
    super::check_output_file(path)?;
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        // A leftover of an earlier process with the same id goes first; create_new
        // never follows a link planted at the temporary name.
        let _ = std::fs::remove_file(&tmp);
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

/// Fills a new folder `dir` as a whole: `fill` writes into a temporary sibling folder,
/// which is renamed to `dir` only when `fill` succeeded, so a failed export leaves no
/// half-written folder. `dir` must not exist or be an empty folder; `flag` (e.g.
/// `-o`) names it in errors.
pub fn write_dir_atomic<T>(
    dir: &Path,
    flag: &str,
    fill: impl FnOnce(&Path) -> Result<T>,
) -> Result<T> {
    let bad = |reason: String| Error::arg(flag, format!("{}: {reason}", dir.display()));
    match std::fs::read_dir(dir) {
        Ok(mut entries) => {
            if entries.next().is_some() {
                return Err(bad("exists and is not empty; choose a new folder".into()));
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(_) if dir.exists() && !dir.is_dir() => {
            return Err(bad("exists and is not a folder".into()));
        }
        Err(e) => return Err(bad(e.to_string())),
    }
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = dir
        .file_name()
        .ok_or_else(|| bad("not a folder name".into()))?
        .to_string_lossy()
        .into_owned();
    let tmp = parent.join(format!(".{name}.tmp{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| bad(format!("cannot create a folder: {e}")))?;
    let result = fill(&tmp).and_then(|v| {
        std::fs::rename(&tmp, dir).map_err(|e| bad(format!("cannot rename into place: {e}")))?;
        Ok(v)
    });
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}
