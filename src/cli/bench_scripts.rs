//! Where the CLI finds the Python scripts of the source tree's `bench/` folder.

use std::path::{Path, PathBuf};

/// The environment variable naming a folder that holds the `bench/` scripts.
pub const BENCH_DIR_VAR: &str = "SPH_OP_BENCH_DIR";

/// A script of the `bench/` folder, looked up in this order: the folder named by
/// `SPH_OP_BENCH_DIR`; `bench/` next to the executable (an installed copy); `bench/`
/// two levels above it (a build in the source tree, `target/<profile>/sph-op`); the
/// folder the crate was built from. `None` if none holds it (callers name the variable
/// in their error).
pub fn script_path(name: &str) -> Option<PathBuf> {
    let mut candidates = Vec::new();
    if let Some(dir) = std::env::var_os(BENCH_DIR_VAR) {
        candidates.push(PathBuf::from(dir).join(name));
    }
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        candidates.push(dir.join("bench").join(name));
        if let Some(root) = dir.parent().and_then(Path::parent) {
            candidates.push(root.join("bench").join(name));
        }
    }
    candidates.push(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("bench")
            .join(name),
    );
    candidates.into_iter().find(|p| p.is_file())
}
