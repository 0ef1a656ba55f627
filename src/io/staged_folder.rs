//! A folder written as a whole: files go into a temporary sibling folder that is
//! renamed into place when everything is written, so a failure (a full disk, a
//! signal) leaves the previous folder, or none, but never a partial one.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// A folder being staged for `target`; dropped without [`StagedFolder::commit`], the
/// staging folder is removed.
#[derive(Debug)]
pub struct StagedFolder {
    target: PathBuf,
    stage: PathBuf,
    done: bool,
}

/// The file that marks a folder as one this kind of stage may replace.
pub const STAGE_MARKER: &str = "meta.json";

fn sibling(target: &Path, tag: &str) -> Result<PathBuf> {
    let name = target
        .file_name()
        .ok_or_else(|| Error::bad_file(target, "not a folder name"))?
        .to_string_lossy()
        .into_owned();
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok(parent.join(format!(".{name}.{tag}{}", std::process::id())))
}

impl StagedFolder {
    /// Prepares staging for `target`. An existing `target` must be a folder that is
    /// empty or holds [`STAGE_MARKER`] (an earlier export); anything else is refused.
    pub fn new(target: &Path) -> Result<StagedFolder> {
        match std::fs::symlink_metadata(target) {
            Ok(m) if m.is_dir() => {
                let mut entries = std::fs::read_dir(target).map_err(|e| Error::io(target, e))?;
                let empty = entries.next().is_none();
                if !empty && !target.join(STAGE_MARKER).is_file() {
                    return Err(Error::bad_file(
                        target,
                        format!(
                            "is a folder that is neither empty nor an earlier export (no \
                             {STAGE_MARKER}); it would be replaced as a whole: choose a new or \
                             empty folder"
                        ),
                    ));
                }
            }
            Ok(_) => {
                return Err(Error::bad_file(
                    target,
                    "exists and is not a folder (exports are folders)",
                ))
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(Error::io(target, e)),
        }
        let stage = sibling(target, "tmp")?;
        if let Some(parent) = stage.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        let _ = std::fs::remove_dir_all(&stage);
        std::fs::create_dir(&stage).map_err(|e| Error::io(&stage, e))?;
        Ok(StagedFolder {
            target: target.to_path_buf(),
            stage,
            done: false,
        })
    }

    /// Where to write the files.
    pub fn path(&self) -> &Path {
        &self.stage
    }

    /// Renames the staged folder into place (replacing an earlier export).
    pub fn commit(mut self) -> Result<()> {
        let old = sibling(&self.target, "old")?;
        let had_old = self.target.exists();
        if had_old {
            let _ = std::fs::remove_dir_all(&old);
            std::fs::rename(&self.target, &old).map_err(|e| Error::io(&self.target, e))?;
        }
        if let Err(e) = std::fs::rename(&self.stage, &self.target) {
            if had_old {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(Error::io(&self.target, e));
        }
        self.done = true;
        if had_old {
            let _ = std::fs::remove_dir_all(&old);
        }
        Ok(())
    }

    /// Removes the staging folder.
    pub fn discard(self) {
        drop(self);
    }
}

impl Drop for StagedFolder {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}
