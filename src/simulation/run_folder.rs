//! The output folder of a run: owned by one run at a time, emptied of an earlier
//! run's outputs before the new run writes.
//!
//! A run takes an exclusive lock (`flock`) on `DIR/.sph-op.lock` for its whole
//! duration; a second run on the same folder is refused while the first holds it, and
//! the kernel releases the lock when a run ends in any way (also SIGKILL). With the
//! lock held, the files an earlier run can have left are removed: `summary.json`,
//! `probes.csv`, `energy.csv`, `coords_*.npy`, `*.pvd`, `snapshots/*.npy`,
//! `snapshots/*.vtu`, `plots/*.png` and the temporary files of interrupted writes
//! (`.NAME.tmpPID`). Other files in the folder are left alone.

use crate::error::{Error, Result};
use std::fs::File;
use std::path::{Path, PathBuf};

/// The folder of a run's pictures inside its output folder.
pub const PLOTS_FOLDER: &str = "plots";

/// Name of the lock file inside the output folder.
pub const LOCK_FILE: &str = ".sph-op.lock";

/// A claimed output folder; the lock is released when this is dropped.
#[derive(Debug)]
pub struct RunFolder {
    path: PathBuf,
    _lock: File,
    /// Files of an earlier run that were removed.
    pub removed: usize,
}

fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.contains(".tmp")
}

fn is_stale_output(name: &str) -> bool {
    matches!(name, "summary.json" | "probes.csv" | "energy.csv")
        || (name.starts_with("coords_") && name.ends_with(".npy"))
        || name.ends_with(".pvd")
        || is_temporary(name)
}

#[cfg(unix)]
fn try_lock(file: &File) -> std::io::Result<bool> {
    use std::os::unix::io::AsRawFd;
    // SAFETY: flock on a file descriptor we own; no memory is shared with the call.
    let r = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if r == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    if e.raw_os_error() == Some(libc::EWOULDBLOCK) {
        Ok(false)
    } else {
        Err(e)
    }
}

#[cfg(not(unix))]
fn try_lock(_: &File) -> std::io::Result<bool> {
    Ok(true)
}

impl RunFolder {
    /// Creates `dir` (and `dir/snapshots`), takes the lock and removes an earlier
    /// run's outputs. `inputs` are the files the run reads: one inside the folder is
    /// refused, since the folder's contents belong to the run.
    pub fn claim(dir: &Path, inputs: &[PathBuf]) -> Result<RunFolder> {
        std::fs::create_dir_all(dir.join("snapshots")).map_err(|e| Error::io(dir, e))?;
        for i in inputs {
            if crate::io::is_inside(i, dir) {
                return Err(Error::arg(
                    "--out",
                    format!(
                        "{} holds an input of this run ({}); the output folder belongs to \
                         the run and is emptied of earlier outputs: choose another folder",
                        dir.display(),
                        i.display()
                    ),
                ));
            }
        }
        let lock_path = dir.join(LOCK_FILE);
        crate::io::check_output_file(&lock_path)?;
        let mut lock = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(|e| Error::io(&lock_path, e))?;
        if !try_lock(&lock).map_err(|e| Error::io(&lock_path, e))? {
            let mut holder = String::new();
            let _ = std::io::Read::read_to_string(&mut lock, &mut holder);
            let holder = holder.trim();
            return Err(Error::arg(
                "--out",
                format!(
                    "{} is in use by another run{} (lock {LOCK_FILE}); wait for it or \
                     choose another folder",
                    dir.display(),
                    if holder.is_empty() {
                        String::new()
                    } else {
                        format!(" (process {holder})")
                    }
                ),
            ));
        }
        {
            use std::io::{Seek, Write};
            let _ = lock.set_len(0);
            let _ = lock.seek(std::io::SeekFrom::Start(0));
            let _ = write!(lock, "{}", std::process::id());
        }
        let mut removed = 0;
        let mut clean = |folder: &Path, keep: &dyn Fn(&str) -> bool| -> Result<()> {
            let entries = std::fs::read_dir(folder).map_err(|e| Error::io(folder, e))?;
            for entry in entries.flatten() {
                let name = entry.file_name().to_string_lossy().into_owned();
                let is_file = entry.file_type().map(|t| !t.is_dir()).unwrap_or(false);
                if is_file && !keep(&name) {
                    let p = entry.path();
                    std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
                    removed += 1;
                }
            }
            Ok(())
        };
        clean(dir, &|n| !is_stale_output(n))?;
        clean(&dir.join("snapshots"), &|n| {
            !(n.ends_with(".npy") || n.ends_with(".vtu") || is_temporary(n))
        })?;
        let plots = dir.join(PLOTS_FOLDER);
        if plots.is_dir() {
            clean(&plots, &|n| !(n.ends_with(".png") || is_temporary(n)))?;
        }
        Ok(RunFolder {
            path: dir.to_path_buf(),
            _lock: lock,
            removed,
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
