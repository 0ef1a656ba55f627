//! `sph-op build` refuses scenes with objects (operator files do not store the
//! material map), with one line naming the key and nothing written.

use std::process::Command;

#[test]
fn build_refuses_scenes_with_objects() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("cyl.toml");
    std::fs::copy("data/scenes/cylinder_tmz_dielectric.toml", &scene).unwrap();
    let out = dir.path().join("ops.sphop");
    let run = Command::new(env!("CARGO_BIN_EXE_sph-op"))
        .args(["build"])
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("`object`"), "{err}");
    assert!(!out.exists(), "nothing written");
}
