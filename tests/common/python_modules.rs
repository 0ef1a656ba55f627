//! Whether `python3` can import the modules a cross-check needs. Without them the
//! check is skipped with a note, so a bare `cargo test` works without Python; with
//! `SPH_OP_REQUIRE_SCIPY` (or the variable a check names, e.g.
//! `SPH_OP_REQUIRE_MESHIO`) set, as `.ci/run` does, a missing module fails the test
//! instead. Included by each test binary with `#[path]`.

use std::process::Command;

/// True when `python3 -c "import <modules>"` succeeds. When it does not: panics if
/// `SPH_OP_REQUIRE_SCIPY` is set, otherwise prints that `check` is skipped and
/// returns false.
#[allow(dead_code)] // not every test binary including this file uses both functions
pub fn python_can_import(modules: &str, check: &str) -> bool {
    python_can_import_or_fail(modules, check, "SPH_OP_REQUIRE_SCIPY")
}

/// Like [`python_can_import`], failing instead of skipping when the environment
/// variable `require` is set (e.g. `SPH_OP_REQUIRE_MESHIO` for the VTK read-back).
#[allow(dead_code)]
pub fn python_can_import_or_fail(modules: &str, check: &str, require: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var_os(require).is_none(),
            "{require} is set but python3 cannot import {modules} (needed by {check})"
        );
        eprintln!("note: python3 cannot import {modules}; skipping {check}");
    }
    ok
}
