//! The 3-D polarization (Ex, Ey, Ez, Hx, Hy, Hz): resonances of a PEC cavity from a
//! probe spectrum against the analytic and the discrete (Yee) values, and the errors a
//! 3-D scene gets for 2-D keys, a slice outside the box and a size that does not fit.

#[path = "common/python_modules.rs"]
mod python_modules;
use python_modules::python_can_import_or_fail;
use sph_op::analysis::resonances;
use sph_op::scene::parse_scene;
use sph_op::simulation::Simulation;
use sph_op::units::C0;
use sph_op::Error;
use std::f64::consts::PI;
use std::path::Path;

/// Cavity sides (m): a × b × d.
const SIDES: [f64; 3] = [1.0, 0.8, 0.6];

/// The modes (m, n, p) of the five lowest resonances of the `SIDES` cavity (TE111
/// and TM111 share one frequency): f = c/2 √((m/a)² + (n/b)² + (p/d)²).
const LOWEST: [[usize; 3]; 5] = [[1, 1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1], [2, 1, 0]];

fn analytic(m: [usize; 3]) -> f64 {
    0.5 * C0
        * (0..3)
            .map(|a| (m[a] as f64 / SIDES[a]).powi(2))
            .sum::<f64>()
            .sqrt()
}

/// The same mode of the Yee cavity with spacing `dx` and step `dt`:
/// `sin(π f dt)/(c dt) = √(Σ_a sin²(k_a Δx/2))/Δx`, k_a = m_a π/L_a (Taflove &
/// Hagness, 3rd ed., §4.6, on the standing-wave modes of the PEC box).
fn yee(m: [usize; 3], dx: f64, dt: f64) -> f64 {
    let s: f64 = (0..3)
        .map(|a| (m[a] as f64 * PI / SIDES[a] * dx / 2.0).sin().powi(2))
        .sum();
    (C0 * dt / dx * s.sqrt()).asin() / (PI * dt)
}

/// A PEC box of `SIDES` at spacing `dx`, driven by three modulated-Gaussian current
/// elements (Ex, Ey, Ez at generic points, so every low mode is excited), probed on
/// all six components at a generic point; returns the probe sum sampled every
/// `every` steps after the sources are off, the sample spacing and dt.
fn cavity_record(dx: f64, every: usize, record: f64) -> (Vec<f64>, f64, f64) {
    let scene = format!(
        r#"
name = "cavity"
[domain]
polarization = "3d"
size = [{a}, {b}, {d}]
dx = {dx}
[kernel]
b = "auto"
[boundary]
x = "pec"
y = "pec"
z = "pec"
[time]
steps = 1
[[source]]
component = "Ex"
type = "current"
position = [0.31, 0.27, 0.19]
profile = {{ kind = "modulated_gaussian", frequency = 3.0e8, width = 4e-9 }}
[[source]]
component = "Ey"
type = "current"
position = [0.63, 0.21, 0.41]
profile = {{ kind = "modulated_gaussian", frequency = 3.0e8, width = 4e-9 }}
[[source]]
component = "Ez"
type = "current"
position = [0.22, 0.58, 0.33]
profile = {{ kind = "modulated_gaussian", frequency = 3.0e8, width = 4e-9 }}
{probes}
"#,
        a = SIDES[0],
        b = SIDES[1],
        d = SIDES[2],
        probes = ["Ex", "Ey", "Ez", "Hx", "Hy", "Hz"]
            .iter()
            .map(|c| format!("[[probe]]\ncomponent = \"{c}\"\nposition = [0.71, 0.47, 0.23]\n"))
            .collect::<String>()
    );
    let scene = parse_scene(&scene, "<cavity>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("cavity builds");
    let dt = sim.stepper.dt();
    let source_off = 40e-9;
    let quiet = (source_off / dt).ceil() as usize;
    let samples = (record / (dt * every as f64)).ceil() as usize;
    let mut y = Vec::with_capacity(samples);
    for n in 0..quiet + samples * every {
        sim.stepper.step().expect("stable cavity");
        if n >= quiet && (n - quiet).is_multiple_of(every) {
            let (e, h) = (sim.stepper.e(), sim.stepper.h());
            // E in V/m and H·η0 in V/m: comparable weights.
            let v: f64 = sim
                .probes
                .iter()
                .map(|p| {
                    let s = if p.component.is_electric() {
                        1.0
                    } else {
                        376.73
                    };
                    s * p.read(e, h)
                })
                .sum();
            y.push(v);
        }
    }
    (y, dt * every as f64, dt)
}

/// The measured frequencies nearest to each of the five lowest analytic ones, with
/// their relative errors against the analytic and the discrete Yee values.
fn lowest_five(dx: f64) -> Vec<(f64, f64, f64)> {
    let (y, ts, dt) = cavity_record(dx, 4, 100e-9);
    let modes = resonances(&y, ts, 60, 1e-10).expect("modes");
    let top = modes.iter().map(|m| m.amplitude).fold(0.0, f64::max);
    LOWEST
        .iter()
        .map(|&m| {
            let fa = analytic(m);
            let found = modes
                .iter()
                .filter(|r| r.amplitude > 1e-4 * top)
                .min_by(|p, q| {
                    (p.frequency - fa)
                        .abs()
                        .total_cmp(&(q.frequency - fa).abs())
                })
                .expect("a mode");
            let fy = yee(m, dx, dt);
            (
                found.frequency,
                (found.frequency - fa) / fa,
                (found.frequency - fy) / fy,
            )
        })
        .collect()
}

#[test]
fn pec_cavity_resonances_match_the_yee_cavity_and_converge_at_second_order() {
    let (h_coarse, h_fine) = (0.05, 0.04);
    let coarse = lowest_five(h_coarse);
    let fine = lowest_five(h_fine);
    for (k, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        let order = (c.1.abs() / f.1.abs()).ln() / (h_coarse / h_fine).ln();
        let ppw = C0 / analytic(LOWEST[k]) / h_fine;
        println!(
            "mode {:?}: f = {:.6e} Hz (analytic {:.6e}); rel. error Δx = 0.05: {:+.3e}, \
             Δx = 0.04 ({ppw:.1} ppw): {:+.3e} (order {order:.2}); against the discrete Yee \
             cavity {:+.1e} / {:+.1e}",
            LOWEST[k],
            f.0,
            analytic(LOWEST[k]),
            c.1,
            f.1,
            c.2,
            f.2
        );
        // The frequencies are those of the discrete operator (the probe spectrum
        // measures the scheme, not the estimator) ...
        assert!(c.2.abs() < 1e-6 && f.2.abs() < 1e-6, "{c:?} {f:?}");
        // ... which approach the analytic ones at second order, and are within 0.1 % at
        // Δx = 0.04 m (21.2 particles per wavelength for mode 210 to 31.2 for 110).
        assert!(order > 1.8, "mode {:?}: order {order}", LOWEST[k]);
        assert!(
            f.1.abs() < 1e-3,
            "mode {:?}: {:+e} at Δx = 0.04",
            LOWEST[k],
            f.1
        );
    }
}

/// A small valid 3-D scene with `extra` TOML appended (tables after the basic ones).
fn scene_3d(domain_extra: &str, extra: &str) -> String {
    format!(
        r#"
name = "bad3d"
[domain]
polarization = "3d"
size = [1.0, 1.0, 1.0]
dx = 0.1
{domain_extra}
[time]
steps = 2
{extra}
"#
    )
}

fn error_of(text: &str) -> Error {
    match parse_scene(text, "<test>", Path::new(".")).and_then(Simulation::new) {
        Ok(_) => panic!("scene was accepted:\n{text}"),
        Err(e) => e,
    }
}

fn assert_names(e: &Error, key: &str, words: &str) {
    let msg = e.to_string();
    assert!(
        msg.contains(key) && msg.contains(words),
        "error does not name `{key}` with `{words}`: {msg}"
    );
    assert!(!msg.contains('\n'), "not one line: {msg}");
}

#[test]
fn two_d_keys_on_a_3d_scene_are_refused() {
    let e = error_of(&scene_3d("", "").replace("[1.0, 1.0, 1.0]", "[1.0, 1.0]"));
    assert_names(&e, "domain.size", "expected 3 lengths");
    let e = error_of(&scene_3d("layout = \"collocated\"", ""));
    assert_names(&e, "domain.layout", "not available in 3-D");
    let e = error_of(&scene_3d(
        "",
        "[[source]]\ncomponent = \"Ez\"\ntype = \"current\"\nposition = [0.5, 0.5]\n\
         profile = { kind = \"ricker\", frequency = 3e8 }",
    ));
    assert_names(&e, "source[0].position", "expected 3 coordinates");
    let e = error_of(&scene_3d(
        "",
        "[[source]]\ncomponent = \"Ez\"\ntype = \"current\"\nposition = [0.5, 0.5, 0.5]\n\
         profile = { kind = \"ricker\", frequency = 3e8 }\n[reference]\nkind = \"line_current\"",
    ));
    assert_names(&e, "reference.kind", "2-D scene");
    let e = error_of(&scene_3d(
        "",
        "[[object]]\nshape = \"circle\"\ncenter = [0.5, 0.5]\nradius = 0.2\neps_r = 2.0",
    ));
    assert_names(&e, "object[0]", "not available in 3-D");
}

#[test]
fn three_d_keys_on_a_2d_scene_are_refused() {
    let two_d = |extra: &str| {
        format!(
            "name = \"bad2d\"\n[domain]\npolarization = \"tmz\"\nsize = [1.0, 1.0]\ndx = 0.1\n\
             [time]\nsteps = 2\n{extra}"
        )
    };
    let e = error_of(&two_d("").replace("[1.0, 1.0]", "[1.0, 1.0, 1.0]"));
    assert_names(&e, "domain.size", "expected 2 lengths");
    let e = error_of(&two_d("[boundary]\nz = \"pec\""));
    assert_names(&e, "boundary.z", "no z axis");
    let e = error_of(&two_d(
        "[[probe]]\ncomponent = \"Ex\"\nposition = [0.5, 0.5, 0.5]",
    ));
    assert_names(&e, "probe[0].component", "not part of polarization `tmz`");
    let e = error_of(&two_d("[output]\nslice = { axis = \"z\", position = 0.5 }"));
    assert_names(&e, "output.slice.axis", "not an axis");
}

#[test]
fn a_slice_outside_the_box_is_refused() {
    let e = error_of(&scene_3d(
        "",
        "[output]\nslice = { axis = \"z\", position = 1.5 }",
    ));
    assert_names(&e, "output.slice.position", "outside the domain");
    let e = error_of(&scene_3d(
        "",
        "[output]\nslice = { axis = \"w\", position = 0.5 }",
    ));
    assert_names(&e, "output.slice.axis", "not an axis");
}

#[test]
fn a_3d_size_above_the_memory_limit_is_refused_before_allocating() {
    // 294³ cells at 0.0034 m (153 M unknowns) against a 2 GB limit.
    sph_op::memory::set_memory_limit(2_000_000_000);
    let text = scene_3d("", "").replace("dx = 0.1", "dx = 0.0034");
    let e = error_of(&text);
    sph_op::memory::set_memory_limit(0);
    let msg = e.to_string();
    assert!(msg.contains("domain.dx") && msg.contains("GB"), "{msg}");
}

/// The Ricker peak frequency of the dipole scenes: λ = 2 m.
const F_DIPOLE: f64 = 149_896_229.0;

/// A Ricker current element on Ez (on the Ez particle next to the centre of a cube of
/// side `side`, z = side/2 + Δx/2) at `ppw` particles per wavelength of the peak,
/// stepped for `duration` seconds with the `extra` TOML tables (a `[boundary]`, say),
/// then compared with the exact Hertzian dipole on all of E over
/// `min_radius = λ/2 ≤ r ≤ max_radius`: the error report.
fn dipole_run(
    side: f64,
    ppw: f64,
    duration: f64,
    max_radius: Option<f64>,
    extra: &str,
) -> sph_op::metrics::ErrorReport {
    let dx = C0 / F_DIPOLE / ppw;
    let c = side / 2.0;
    let scene = format!(
        r#"
name = "dipole"
[domain]
polarization = "3d"
size = [{side}, {side}, {side}]
dx = {dx}
{extra}
[time]
duration = {duration:e}
[[source]]
component = "Ez"
type = "current"
position = [{c}, {c}, {z}]
profile = {{ kind = "ricker", frequency = {F_DIPOLE} }}
[reference]
kind = "dipole"
min_radius = 1.0
{max}
"#,
        z = c + dx / 2.0,
        max = max_radius.map_or(String::new(), |r| format!("max_radius = {r}"))
    );
    let scene = parse_scene(&scene, "<dipole>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("dipole builds");
    for _ in 0..sim.steps {
        sim.stepper.step().expect("stable");
    }
    let (err, name) = sim.error_now().expect("particles to compare");
    assert_eq!(name, "E");
    err
}

/// rel. L2 of E (r ≥ λ/2) in a 6 m cube (3 λ) at 17 ns, when the pulse peak is 1.35 m
/// out and its leading tail has not reached the walls, at `ppw`.
fn dipole_error(ppw: f64) -> f64 {
    dipole_run(6.0, ppw, 17e-9, None, "").rel_l2
}

#[test]
fn hertzian_dipole_converges_at_second_order() {
    let (coarse, fine) = (dipole_error(8.0), dipole_error(16.0));
    let order = (coarse / fine).log2();
    println!("dipole rel. L2 of E: 8 ppw {coarse:.4e}, 16 ppw {fine:.4e}, order {order:.2}");
    assert!(order >= 1.8, "order {order}");
    assert!(fine < 0.1, "16 ppw error {fine}");
}

fn sph_op() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_sph-op"))
}

/// `sph-op step` on a 3-D scene with `output.slice` (and without: the mid plane is
/// drawn), then `sph-op plot` and `sph-op resonances` on its folder; bad arguments give
/// one error line and exit 2.
#[test]
fn slice_plot_and_resonances_from_the_command_line() {
    let dir = std::env::temp_dir().join(format!("sph_op_three_d_cli_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("s.toml");
    std::fs::write(
        &scene,
        r#"
name = "s"
[domain]
polarization = "3d"
size = [1.0, 1.0, 1.0]
dx = 0.05
[time]
steps = 120
[[source]]
component = "Ez"
type = "current"
position = [0.5, 0.5, 0.525]
profile = { kind = "ricker", frequency = 6e8 }
[[probe]]
component = "Ez"
position = [0.7, 0.6, 0.525]
[output]
components = ["Ez"]
slice = { axis = "z", position = 0.5 }
format = ["npy", "vtk"]
"#,
    )
    .unwrap();
    let out = dir.join("run");
    let st = sph_op()
        .args(["step", "-q"])
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    // The slice holds the one Ez layer nearest to z = 0.5 (Ez sits at (k + ½) Δx):
    // 21 × 21 particles, all at z = 0.475.
    let (shape, xyz) = sph_op::io::read_npy_f64(&out.join("coords_Ez.npy")).unwrap();
    assert_eq!(shape, vec![441, 3]);
    assert!(xyz.chunks(3).all(|p| (p[2] - 0.475).abs() < 1e-12));
    let (s, _) = sph_op::io::read_npy_f64(&out.join("snapshots/Ez_000120.npy")).unwrap();
    assert_eq!(s, vec![441]);
    // The run leaves a map of the slice and the probe trace.
    for (png, size) in [
        ("plots/Ez.png", [900, 900]),
        ("plots/probes.png", [1000, 600]),
    ] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{png}");
        let be = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
        assert_eq!([be(16), be(20)], size, "{png}");
    }
    // The VTK slice holds the same 441 particles and values as the .npy one.
    if python_can_import_or_fail(
        "meshio, numpy",
        "the VTK read-back",
        "SPH_OP_REQUIRE_MESHIO",
    ) {
        let script = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/python/check_vtk_snapshots.py"
        );
        let o = std::process::Command::new("python3")
            .arg(script)
            .arg(&out)
            .output()
            .unwrap();
        let report = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{report}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_str(report.trim()).unwrap();
        assert_eq!(v["groups"]["Ez"]["steps"], serde_json::json!([120]), "{v}");
        assert_eq!(v["files"], 1, "{v}");
    }
    // Without `output.slice` the run draws the mid plane z = 0.5: the same layer of
    // 21 × 21 particles, so the same picture as the slice's.
    let whole = dir.join("whole.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(
        &whole,
        text.replace("slice = { axis = \"z\", position = 0.5 }\n", ""),
    )
    .unwrap();
    let out_whole = dir.join("run_whole");
    let st = sph_op()
        .args(["step", "-q"])
        .arg(&whole)
        .arg("-o")
        .arg(&out_whole)
        .status()
        .unwrap();
    assert!(st.success());
    let (shape, _) = sph_op::io::read_npy_f64(&out_whole.join("coords_Ez.npy")).unwrap();
    assert_eq!(
        shape,
        vec![21 * 21 * 20, 3],
        "every Ez particle in the snapshot"
    );
    assert_eq!(
        std::fs::read(out_whole.join("plots/Ez.png")).unwrap(),
        std::fs::read(out.join("plots/Ez.png")).unwrap(),
        "the mid-plane picture equals the slice's"
    );
    let png = dir.join("ez.png");
    let o = sph_op()
        .arg("plot")
        .arg(&out)
        .args(["--component", "Ez", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let o = sph_op()
        .arg("plot")
        .arg(&out)
        .args(["--component", "Hx"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--component") && err.trim().lines().count() == 1,
        "{err}"
    );
    // The probe header quotes its comma-holding default name; resonances reads it.
    let probes = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    assert!(probes.starts_with("step,\"t_Ez@[0.7, 0.6, 0.525]\",\"Ez@[0.7, 0.6, 0.525]\""));
    let o = sph_op()
        .arg("resonances")
        .arg(out.join("probes.csv"))
        .args(["--probe", "Ez@[0.7, 0.6, 0.525]", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["samples"], 120);
    let o = sph_op()
        .arg("resonances")
        .arg(out.join("probes.csv"))
        .args(["--probe", "Hz@nowhere"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--probe"));
    for (flag, value) in [("--max-order", "100000"), ("--every", "0")] {
        let o = sph_op()
            .arg("resonances")
            .arg(out.join("probes.csv"))
            .args([flag, value])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(flag));
    }
    let o = sph_op()
        .arg("plot")
        .arg(&out)
        .args(["--size", "100000"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "an image size out of range is refused"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The largest |E − E_exact| over the ball r ∈ [λ/2, 2.4 m] of an 8 m cube at 10 ppw
/// at 31 ns, with `boundary` faces: the outgoing pulse (peak 5.6 m out) has left the
/// ball, which a pulse reflected at the faces (4 m out) re-enters at about that time.
/// With 8 layers the PML is the outer 1.6 m, so the ball lies in the free interior.
fn dipole_after_the_faces(boundary: &str) -> f64 {
    dipole_run(8.0, 10.0, 31e-9, Some(2.4), boundary).max_abs
}

/// The CPML absorbs in 3-D: after the pulse has left the ball, the field the faces
/// return is 30× smaller with 8 PML layers than with bare (truncated) faces.
#[test]
fn three_d_pml_absorbs_what_bare_faces_reflect() {
    let bare = dipole_after_the_faces("");
    let pml = dipole_after_the_faces(
        "[boundary]\nx = \"pml\"\ny = \"pml\"\nz = \"pml\"\n[boundary.pml]\nlayers = 8",
    );
    println!(
        "dipole after the faces, max |E − E_exact| in 1 ≤ r ≤ 2.4 m at 31 ns: bare faces \
         {bare:.3e} V/m, 8-layer PML {pml:.3e} V/m"
    );
    assert!(pml * 30.0 < bare, "bare {bare:e}, pml {pml:e}");
}

/// The global skew-compatible correction on a jittered 3-D set: both directions exact
/// for constants and linear fields on the constrained rows and columns, the pair
/// skew-adjoint, the energy conserved after the source.
#[test]
fn global_correction_works_in_3d() {
    let text = r#"
name = "gc3d"
[domain]
polarization = "3d"
size = [1.0, 1.0, 1.0]
dx = 0.1
jitter = 0.1
[kernel]
b = 1.2
correction = "global"
[time]
steps = 200
[[source]]
component = "Ez"
type = "current"
position = [0.5, 0.5, 0.55]
profile = { kind = "ricker", frequency = 6e8 }
"#;
    let scene = parse_scene(text, "<gc3d>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("builds");
    let g = sim.global_correction.clone().expect("correction report");
    println!("3-D global correction: {g:?}");
    assert_eq!(g.blocks, 6, "six term pairs");
    assert!(g.constrained_rows > 0 && g.constrained_columns > 0);
    assert!(g.row_residual < 1e-10 && g.column_residual < 1e-10, "{g:?}");
    assert!(sim.stability.skew_defect < 1e-12);
    let summary = sim.run(&Default::default()).expect("runs");
    let drift = summary.energy_drift.expect("source-free steps");
    assert!(drift.abs() < 1e-12, "energy drift {drift:e}");
}
