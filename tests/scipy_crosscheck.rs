//! Export → scipy → 10 leapfrog steps in numpy agrees with `sph-op step` to 1e-12.
//!
//! Needs python3 with numpy and scipy (`.ci/run` installs them and sets
//! `SPH_OP_REQUIRE_SCIPY`, which turns a missing scipy into a failure); elsewhere the
//! test prints why and passes, so that a bare `cargo test` without Python works.

use std::path::Path;
use std::process::Command;

const SCENE: &str = r#"
name = "crosscheck"
[domain]
polarization = "tmz"
layout = "yee"
size = [3.0, 3.0]
dx = 0.1
[kernel]
name = "gaussian"
b = 0.6
[time]
steps = 11
[[source]]
component = "Ez"
type = "region"
position = [1.5, 1.5]
radius_max = 0.6
steps = 1
retarded = false
profile = { kind = "sine", frequency = 1e8, phase = 1.0 }
[output]
snapshot_steps = [1]
"#;

fn scipy_available() -> bool {
    Command::new("python3")
        .args(["-c", "import numpy, scipy.sparse"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

fn sph_op(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_sph-op"))
        .args(args)
        .output()
        .expect("run sph-op");
    assert!(
        out.status.success(),
        "sph-op {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn scipy_stepping_of_exported_operators_matches_sph_op() {
    if !scipy_available() {
        assert!(
            std::env::var_os("SPH_OP_REQUIRE_SCIPY").is_none(),
            "SPH_OP_REQUIRE_SCIPY is set but python3 cannot import numpy and scipy"
        );
        eprintln!("skipped: python3 with numpy and scipy is not available");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = d.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let ops = d.join("ops.sphop");
    sph_op(&["build", &s(&scene), "-o", &s(&ops)]);
    sph_op(&[
        "export",
        &s(&ops),
        "--format",
        "npz",
        "-o",
        &s(&d.join("npz")),
    ]);
    sph_op(&[
        "step",
        "--ops",
        &s(&ops),
        &s(&scene),
        "-o",
        &s(&d.join("run")),
        "-q",
    ]);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/crosscheck_scipy.py");
    let out = Command::new("python3")
        .arg(&script)
        .args([
            s(&d.join("npz")),
            s(&d.join("run/snapshots")),
            "1".into(),
            "11".into(),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    println!("{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "scipy cross-check failed: {text}");
}
