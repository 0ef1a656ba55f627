//! `sph-op export --format petsc` → `MatLoad` → leapfrog under `mpiexec -n 1` and
//! `-n 2` (`python/sph_op_petsc/step.py`) agrees with `sph-op step` on the same
//! operators to 1e-12 relative, probes and final fields; and hostile exports give one
//! `error:` line.
//!
//! Needs `mpiexec` and petsc4py for `/usr/bin/python3` (or `SPH_OP_PETSC_PYTHON`):
//! Debian's `openmpi-bin` and `python3-petsc4py` (`python3-petsc4py-64-real` too for
//! the 64-bit run). `.ci/run` installs them and sets `SPH_OP_REQUIRE_PETSC`, which
//! turns a missing PETSc into a failure; elsewhere the test prints why it did not run
//! and passes.

use sph_op::io::read_npy_f64;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The line-current validation scene (`data/scenes/validation_2d_line_current_tmz.toml`)
/// reduced to 4 m × 4 m and 80 steps, plus a magnetic current (an H drive) and a
/// prescribed field over a region for 3 steps (an imposed drive), with a nearest and
/// an interpolating probe.
const SCENE: &str = r#"
name = "petsc_crosscheck"
[domain]
polarization = "tmz"
layout = "yee"
size = [4.0, 4.0]
dx = 0.1
[kernel]
name = "cubic"
b = "auto"
[time]
steps = 80
[[source]]
component = "Ez"
type = "current"
position = [2.0, 2.0]
profile = { kind = "ricker", frequency = 6e8 }
[[source]]
component = "Hx"
type = "current"
position = [1.2, 2.6]
profile = { kind = "gaussian", width = 1e-9 }
[[source]]
component = "Ez"
type = "region"
position = [2.8, 1.3]
radius_max = 0.25
steps = 3
profile = { kind = "sine", frequency = 2e8, phase = 1.0 }
[[probe]]
component = "Ez"
position = [2.5, 2.0]
[[probe]]
component = "Hy"
position = [1.63, 2.31]
interpolate = true
[output]
probe_every = 2
"#;

fn python() -> String {
    std::env::var("SPH_OP_PETSC_PYTHON").unwrap_or_else(|_| "/usr/bin/python3".into())
}

fn script_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("python/sph_op_petsc")
}

/// Why PETSc runs are impossible here, if they are.
fn petsc_missing(bits: u32) -> Option<String> {
    let mpi = Command::new("mpiexec").arg("--version").output();
    if !mpi.map(|o| o.status.success()).unwrap_or(false) {
        return Some("mpiexec is not on PATH (Debian: openmpi-bin)".into());
    }
    let code = format!(
        "import sys; sys.path.insert(0, {:?}); from petsc_import import import_petsc; import_petsc({bits})",
        script_dir().display().to_string()
    );
    match Command::new(python()).args(["-c", &code]).output() {
        Ok(o) if o.status.success() => None,
        Ok(o) => Some(
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or("")
                .to_string(),
        ),
        Err(e) => Some(format!("{}: {e}", python())),
    }
}

fn sph_op(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph-op"))
        .args(args)
        .output()
        .expect("run sph-op")
}

fn sph_op_ok(args: &[&str]) {
    let out = sph_op(args);
    assert!(
        out.status.success(),
        "sph-op {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

/// `mpiexec -n ranks python step.py export -o out`, as root too (OpenMPI refuses root
/// unless told, and more ranks than cores unless oversubscribed).
fn mpi_step(ranks: usize, export: &Path, out: &Path) {
    let script = script_dir().join("step.py");
    let o = Command::new("mpiexec")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
        .args(["-n", &ranks.to_string()])
        .arg(python())
        .arg(&script)
        .arg(export)
        .arg("-o")
        .arg(out)
        .output()
        .expect("run mpiexec");
    let text = String::from_utf8_lossy(&o.stdout);
    println!(
        "mpiexec -n {ranks}:\n{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "mpiexec -n {ranks} failed");
}

/// Columns of a probes.csv (after the header), parsed.
fn probe_columns(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for line in text.lines().skip(1) {
        for (k, cell) in line.split(',').enumerate() {
            if cols.len() <= k {
                cols.push(Vec::new());
            }
            cols[k].push(cell.parse().unwrap());
        }
    }
    cols
}

/// max |a − b| / max |a|.
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths");
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let d = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(scale > 0.0, "reference is all zero");
    d / scale
}

/// Largest relative difference of the probes and final fields of two runs.
fn compare(reference: &Path, other: &Path, steps: usize) -> f64 {
    let mut worst = 0.0f64;
    let (a, b) = (
        probe_columns(&reference.join("probes.csv")),
        probe_columns(&other.join("probes.csv")),
    );
    assert_eq!(a.len(), b.len(), "probe columns");
    assert_eq!(a[0], b[0], "probe steps");
    for (x, y) in a.iter().zip(&b).skip(1) {
        worst = worst.max(rel_diff(x, y));
    }
    for c in ["Ez", "Hx", "Hy"] {
        let name = format!("snapshots/{c}_{steps:06}.npy");
        let (_, x) = read_npy_f64(&reference.join(&name)).unwrap();
        let (_, y) = read_npy_f64(&other.join(&name)).unwrap();
        worst = worst.max(rel_diff(&x, &y));
    }
    worst
}

#[test]
fn petsc_stepping_on_one_and_two_ranks_matches_sph_op_step() {
    if let Some(why) = petsc_missing(32) {
        assert!(
            std::env::var_os("SPH_OP_REQUIRE_PETSC").is_none(),
            "SPH_OP_REQUIRE_PETSC is set but PETSc cannot run: {why}"
        );
        eprintln!("NOT RUN: PETSc cross-check needs mpiexec and petsc4py: {why}");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = d.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let ops = d.join("ops.sphop");
    sph_op_ok(&["build", &s(&scene), "-o", &s(&ops)]);
    let reference = d.join("run");
    sph_op_ok(&[
        "step",
        "--ops",
        &s(&ops),
        &s(&scene),
        "-o",
        &s(&reference),
        "-q",
    ]);
    let export = d.join("petsc32");
    sph_op_ok(&["export", &s(&ops), "--format", "petsc", "-o", &s(&export)]);
    for ranks in [1, 2] {
        let out = d.join(format!("mpi{ranks}"));
        mpi_step(ranks, &export, &out);
        let rel = compare(&reference, &out, 80);
        println!("mpiexec -n {ranks} vs sph-op step: max relative difference {rel:.3e}");
        assert!(rel <= 1e-12, "-n {ranks}: {rel:e}");
    }
    let ranks: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("mpi2/ranks.json")).unwrap()).unwrap();
    let per_rank = ranks["per_rank"].as_array().unwrap();
    assert_eq!(per_rank.len(), 2);
    assert!(per_rank
        .iter()
        .all(|r| r["halo_entries_per_step"].as_u64().unwrap() > 0));

    let export64 = d.join("petsc64");
    sph_op_ok(&[
        "export",
        &s(&ops),
        "--format",
        "petsc",
        "--petsc-index",
        "64",
        "-o",
        &s(&export64),
    ]);
    let v32 = std::fs::read(export.join("E0.petsc")).unwrap();
    let v64 = std::fs::read(export64.join("E0.petsc")).unwrap();
    assert_eq!(v64.len(), v32.len() + 8, "64-bit vector header");
    match petsc_missing(64) {
        Some(why) => eprintln!("64-bit run NOT RUN (layout checked by the unit tests): {why}"),
        None => {
            let out = d.join("mpi2_64");
            mpi_step(2, &export64, &out);
            let rel = compare(&reference, &out, 80);
            println!("64-bit indices, mpiexec -n 2 vs sph-op step: {rel:.3e}");
            assert!(rel <= 1e-12, "64-bit: {rel:e}");
        }
    }
}

fn one_line_error(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(needle), "{needle} in {err}");
}

#[test]
fn hostile_petsc_exports_give_one_line_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = d.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let ops = d.join("ops.sphop");
    sph_op_ok(&["build", &s(&scene), "-o", &s(&ops)]);
    let out = d.join("x");
    let petsc = |extra: &[&str], target: &Path| {
        let mut args = vec![
            "export".to_string(),
            s(&ops),
            "--format".into(),
            "petsc".into(),
        ];
        args.extend(extra.iter().map(|a| a.to_string()));
        args.extend(["-o".into(), s(target)]);
        sph_op(&args.iter().map(String::as_str).collect::<Vec<_>>())
    };

    one_line_error(&petsc(&["--petsc-index", "16"], &out), "--petsc-index");
    assert!(!out.exists());
    let npz = sph_op(&[
        "export",
        &s(&ops),
        "--format",
        "npz",
        "--petsc-index",
        "64",
        "-o",
        &s(&out),
    ]);
    one_line_error(&npz, "only with --format petsc");

    // A non-empty target is never mixed with a new export.
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "x").unwrap();
    one_line_error(&petsc(&[], &out), "not empty");
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);

    // A read-only parent: nothing is created, not even the temporary folder. As root
    // permissions do not bind, so a folder under /sys (never writable) stands in.
    let ro = d.join("ro");
    std::fs::create_dir(&ro).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let binding = std::fs::write(ro.join("probe"), "x").is_err();
    let target = if binding {
        ro.join("out")
    } else {
        PathBuf::from("/sys/sph-op-petsc-export-test")
    };
    one_line_error(&petsc(&[], &target), "-o");
    assert!(!target.exists());
    if binding {
        assert_eq!(std::fs::read_dir(&ro).unwrap().count(), 0);
    }
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
}

/// A TMz plane wave (TF/SF at 30°, ramped sine) in a cut box: its corrections are
/// drives, exported like any source, so the distributed stepper reproduces
/// `sph-op step`. A PML face or a `[[dft]]` table needs a stage the distributed
/// stepper does not have: the export refuses them in one line naming the key.
const PLANE_WAVE_SCENE: &str = r#"
name = "petsc_plane_wave"
[domain]
polarization = "tmz"
layout = "yee"
size = [4.0, 4.0]
dx = 0.1
[kernel]
b = "auto"
[time]
steps = 80
[[source]]
component = "Ez"
type = "plane_wave"
position = [2.0, 2.0]
angle = 30.0
total_field_box = [[1.0, 1.0], [3.0, 3.0]]
profile = { kind = "ramped_sine", frequency = 3e8, ramp_periods = 2 }
[[probe]]
component = "Ez"
position = [2.5, 2.0]
[[probe]]
component = "Hy"
position = [1.6, 2.3]
"#;

#[test]
fn plane_waves_export_for_petsc_and_pml_or_dft_are_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = d.join("scene.toml");
    std::fs::write(&scene, PLANE_WAVE_SCENE).unwrap();
    let ops = d.join("ops.sphop");
    sph_op_ok(&["build", &s(&scene), "-o", &s(&ops)]);
    let refused = |extra: &str, name: &str| {
        let text = PLANE_WAVE_SCENE.replacen("[[probe]]", &format!("{extra}\n[[probe]]"), 1);
        let bad = d.join(format!("{name}.toml"));
        std::fs::write(&bad, text).unwrap();
        let target = d.join(name);
        let out = sph_op(&[
            "export",
            &s(&ops),
            "--format",
            "petsc",
            "--scene",
            &s(&bad),
            "-o",
            &s(&target),
        ]);
        assert!(!target.exists(), "{name}: nothing written");
        out
    };
    let pml = "[boundary]\nx = \"pml\"\ny = \"pml\"\n[boundary.pml]\nlayers = 5";
    one_line_error(&refused(pml, "pml"), "boundary.x");
    let dft = "[[dft]]\nfrequencies = [3e8]\ncomponents = [\"Ez\"]";
    one_line_error(&refused(dft, "dft"), "`dft`");

    if let Some(why) = petsc_missing(32) {
        assert!(
            std::env::var_os("SPH_OP_REQUIRE_PETSC").is_none(),
            "SPH_OP_REQUIRE_PETSC is set but PETSc cannot run: {why}"
        );
        eprintln!("NOT RUN: plane-wave PETSc cross-check needs mpiexec and petsc4py: {why}");
        return;
    }
    let reference = d.join("run");
    sph_op_ok(&[
        "step",
        "--ops",
        &s(&ops),
        &s(&scene),
        "-o",
        &s(&reference),
        "-q",
    ]);
    let export = d.join("petsc");
    sph_op_ok(&["export", &s(&ops), "--format", "petsc", "-o", &s(&export)]);
    let out = d.join("mpi1");
    mpi_step(1, &export, &out);
    let rel = compare(&reference, &out, 80);
    println!("plane wave, mpiexec -n 1 vs sph-op step: max relative difference {rel:.3e}");
    assert!(rel <= 1e-12, "{rel:e}");
}
