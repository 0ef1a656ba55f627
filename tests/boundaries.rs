//! PEC/PMC walls, the convolutional PML, TF/SF plane waves and running DFTs.

use num_complex::Complex64;
use sph_op::error::Error;
use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
use sph_op::stepper::LossRows;
use std::path::Path;

const C0: f64 = 299_792_458.0;
/// 150 MHz: λ = 2 m, 20 particles per wavelength at dx = 0.1 m.
const F0: f64 = 149_896_229.0;

fn sim(text: &str) -> Simulation {
    let scene = parse_scene(text, "<test>", Path::new(".")).expect("scene parses");
    Simulation::new(scene).expect("simulation builds")
}

fn scene_error(text: &str) -> (String, String) {
    let err = parse_scene(text, "<test>", Path::new("."))
        .and_then(Simulation::new)
        .err()
        .expect("scene is refused");
    let shown = err.to_string();
    match err {
        Error::Scene { key, .. } => (key, shown),
        other => panic!("not a scene error: {other}"),
    }
}

/// Steps `sim` to the end and returns the traces of its probes.
fn traces(mut s: Simulation) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::new(); s.probes.len()];
    for _ in 0..s.steps {
        s.stepper.step().expect("finite");
        let (e, h) = (s.stepper.e(), s.stepper.h());
        for (p, t) in s.probes.iter().zip(out.iter_mut()) {
            t.push(p.read(e, h));
        }
    }
    out
}

/// A TMz line-current Ricker pulse 3 m from the inner face of the PML (or in a box
/// large enough that nothing returns in the window); probes 0.5 m before the face at
/// normal incidence and where the reflected ray meets the face at 60°.
fn pml_scene(layers: Option<f64>) -> String {
    let (size, src, boundary) = match layers {
        Some(n) => {
            let d = n * 0.1;
            (
                [2.0 * d + 6.0, 2.0 * d + 13.0],
                [d + 3.0, d + 3.0],
                format!("[boundary]\nx = \"pml\"\ny = \"pml\"\n[boundary.pml]\nlayers = {n}\n"),
            )
        }
        None => ([26.0, 30.0], [10.0, 10.0], String::new()),
    };
    format!(
        r#"
[domain]
polarization = "tmz"
layout = "yee"
size = [{sx}, {sy}]
dx = 0.1
[kernel]
b = "auto"
[time]
duration = 40e-9
dt = 2.1e-10
[[source]]
component = "Ez"
type = "current"
position = [{x}, {y}]
profile = {{ kind = "ricker", frequency = {F0:e} }}
[[probe]]
component = "Ez"
position = [{xn}, {y}]
[[probe]]
component = "Ez"
position = [{xn}, {yo}]
{boundary}"#,
        sx = size[0],
        sy = size[1],
        x = src[0],
        y = src[1],
        xn = src[0] + 2.5,
        yo = ((src[1] + 3.5 * 3f64.sqrt()) * 10.0).round() / 10.0,
    )
}

fn reflection_db(a: &[f64], reference: &[f64]) -> f64 {
    let diff = a
        .iter()
        .zip(reference)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let peak = reference.iter().map(|v| v.abs()).fold(0.0, f64::max);
    20.0 * (diff / peak).log10()
}

#[test]
fn pml_reflection_at_normal_and_60_degrees() {
    let reference = traces(sim(&pml_scene(None)));
    let mut previous = f64::INFINITY;
    for layers in [5.0, 10.0, 20.0] {
        let t = traces(sim(&pml_scene(Some(layers))));
        let normal = reflection_db(&t[0], &reference[0]);
        let oblique = reflection_db(&t[1], &reference[1]);
        println!("PML {layers} layers: normal {normal:.1} dB, 60 degrees {oblique:.1} dB");
        if layers == 10.0 {
            assert!(normal <= -60.0, "normal incidence {normal:.1} dB");
            assert!(oblique <= -40.0, "60 degrees {oblique:.1} dB");
        }
        assert!(normal < previous, "thicker layers reflect less");
        previous = normal;
    }
    // Without the layer the box edge reflects at order one.
    let cut = pml_scene(Some(10.0)).replace("\"pml\"", "\"none\"");
    let t = traces(sim(&cut));
    assert!(reflection_db(&t[0], &reference[0]) > -20.0);
}

#[test]
fn pml_is_stable_over_1e5_steps_at_0_99_dt_max() {
    let mut s = sim(&format!(
        r#"
[domain]
polarization = "tmz"
layout = "yee"
size = [4.0, 4.0]
dx = 0.1
[kernel]
b = "auto"
[time]
steps = 100000
courant = 0.99
[boundary]
x = "pml"
y = "pml"
[[source]]
component = "Ez"
type = "current"
position = [2.0, 2.0]
profile = {{ kind = "ricker", frequency = {F0:e} }}
"#
    ));
    let mut peak: f64 = 0.0;
    let mut late: f64 = 0.0;
    for n in 0..s.steps {
        s.stepper.step().expect("finite fields");
        let m = s.stepper.e().iter().fold(0.0f64, |a, v| a.max(v.abs()));
        peak = peak.max(m);
        if n + 1000 >= s.steps {
            late = late.max(m);
        }
    }
    println!("max |Ez| {peak:.3e}; over the last 1000 of 1e5 steps {late:.3e}");
    assert!(
        late < 1e-8 * peak,
        "late field {late:e} against peak {peak:e}"
    );
}

fn pec_box(extra: &str) -> String {
    format!(
        r#"
[domain]
polarization = "tmz"
layout = "yee"
size = [3.0, 2.0]
dx = 0.1
[kernel]
b = "auto"
[time]
steps = 3000
courant = 0.99
[boundary]
x = "pec"
y = "pec"
[[source]]
component = "Ez"
type = "current"
position = [1.3, 0.7]
profile = {{ kind = "ricker", frequency = {F0:e} }}
{extra}"#
    )
}

#[test]
fn pec_cavity_conserves_energy_and_holds_the_walls() {
    let mut s = sim(&pec_box(""));
    let walls = s
        .stepper
        .operators()
        .c_eh
        .outer_iterator()
        .filter(|r| r.data().iter().all(|v| *v == 0.0))
        .count();
    // Ez sits on the nodes: 31 × 21 of them, 2·31 + 2·19 on the faces.
    assert_eq!(walls, 2 * 31 + 2 * 19);
    let summary = s.run(&RunOptions::default()).expect("run");
    let drift = summary.energy_drift.expect("energy after the source");
    println!("PEC cavity energy drift {drift:.2e}");
    assert!(drift.abs() <= 1e-12, "drift {drift:e}");
    let blk = s.stepper.operators().e_blocks[0];
    let set = &s.arrangement.sets[blk.set];
    for i in 0..set.len() {
        let p = set.position(i);
        let on_face = p[0].abs() < 1e-9
            || (p[0] - 3.0).abs() < 1e-9
            || p[1].abs() < 1e-9
            || (p[1] - 2.0).abs() < 1e-9;
        if on_face {
            assert_eq!(
                s.stepper.e()[blk.offset + i],
                0.0,
                "Ez on the wall at {p:?}"
            );
        }
    }
}

#[test]
fn conductive_loss_never_adds_energy() {
    let mut s = sim(&pec_box(""));
    let (ew, _) = s.stepper.energy_weights();
    let eps: Vec<f64> = ew.to_vec();
    // σ = 0.01 S/m on every E entry: the relaxation time ε0/σ ≈ 0.9 ns.
    let sigma = vec![0.01; eps.len()];
    let vol = 0.01;
    let eps_abs: Vec<f64> = eps.iter().map(|w| w / vol).collect();
    let dt = s.stepper.dt();
    s.stepper
        .set_loss(LossRows::new(&sigma, &eps_abs, dt), None);
    assert_eq!(s.stepper.lossy_rows().0, eps.len());
    let mut last = f64::INFINITY;
    let mut first = None;
    for n in 0..s.steps {
        let u = s.stepper.step_with_energy().expect("finite");
        if n as f64 * dt > 30e-9 {
            assert!(u <= last * (1.0 + 1e-12), "energy grew at step {n}");
            first.get_or_insert(u);
            last = u;
        }
    }
    let ratio = last / first.expect("samples");
    println!("energy ratio over the lossy window {ratio:.3e}");
    assert!(ratio < 1e-6);
}

fn plane_wave_scene(dx: f64) -> String {
    format!(
        r#"
[domain]
polarization = "tmz"
layout = "yee"
size = [12.0, 12.0]
dx = {dx}
[kernel]
b = "auto"
[time]
duration = 120e-9
courant = 0.9
[boundary]
x = "pml"
y = "pml"
[boundary.pml]
layers = {layers}
[[source]]
component = "Ez"
type = "plane_wave"
position = [6.0, 6.0]
angle = 30.0
total_field_box = [[3.0, 3.0], [9.0, 9.0]]
profile = {{ kind = "modulated_gaussian", frequency = {F0:e}, width = 6e-9 }}
[[dft]]
frequencies = [{F0:e}]
components = ["Ez"]
"#,
        layers = (1.0 / dx).round()
    )
}

/// (rel L2 inside the box against e^{ik·(x − x0)}, max |F| outside the box, away
/// from the PML).
fn plane_wave_errors(dx: f64) -> (f64, f64) {
    let mut s = sim(&plane_wave_scene(dx));
    s.run(&RunOptions::default()).expect("run");
    let f = s
        .dft
        .values(sph_op::particles::Component::Ez, 0)
        .expect("dft");
    let blk = s.stepper.operators().e_blocks[0];
    let set = &s.arrangement.sets[blk.set];
    let k = 2.0 * std::f64::consts::PI * F0 / C0;
    let (kx, ky) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let (mut num, mut den, mut leak) = (0.0, 0.0, 0.0f64);
    assert_eq!(f.len(), set.len());
    for (i, fi) in f.iter().enumerate() {
        let p = set.position(i);
        let inside = (3.0..=9.0).contains(&p[0]) && (3.0..=9.0).contains(&p[1]);
        if inside {
            let exact = Complex64::from_polar(1.0, k * ((p[0] - 6.0) * kx + (p[1] - 6.0) * ky));
            num += (fi - exact).norm_sqr();
            den += exact.norm_sqr();
        } else if (1.2..=10.8).contains(&p[0]) && (1.2..=10.8).contains(&p[1]) {
            leak = leak.max(fi.norm());
        }
    }
    ((num / den).sqrt(), leak)
}

#[test]
fn plane_wave_fills_the_box_and_converges() {
    let (e1, l1) = plane_wave_errors(0.1);
    let (e2, l2) = plane_wave_errors(0.05);
    println!("20 ppw: rel L2 {e1:.3e}, leakage {l1:.3e}; 40 ppw: {e2:.3e}, {l2:.3e}");
    assert!(e1 < 2e-2 && l1 < 5e-2);
    assert!(e1 / e2 > 3.0, "second order inside: {:.2}", e1 / e2);
    assert!(
        l1 / l2 > 3.0,
        "leakage is the dispersion mismatch: {:.2}",
        l1 / l2
    );
}

#[test]
fn bad_boundaries_plane_waves_and_dfts_name_their_key() {
    let base = pec_box("");
    let cases: Vec<(String, &str)> = vec![
        (
            base.replace(
                "x = \"pec\"\ny = \"pec\"",
                "x = \"pml\"\ny = \"pec\"\n[boundary.pml]\nlayers = 20",
            ),
            "boundary.pml.layers",
        ),
        (
            base.replace("x = \"pec\"", "x = [\"periodic\", \"pml\"]"),
            "boundary.x",
        ),
        (base.replace("x = \"pec\"", "z = \"pec\""), "boundary.z"),
        (
            base.replace(
                "x = \"pec\"\ny = \"pec\"",
                "x = \"pml\"\ny = \"pec\"\n[boundary.pml]\nreflection = 2.0",
            ),
            "boundary.pml.reflection",
        ),
        (
            plane_wave_scene(0.1).replace("component = \"Ez\"\ntype", "component = \"Hx\"\ntype"),
            "source[0].component",
        ),
        (
            plane_wave_scene(0.1).replace("[[3.0, 3.0], [9.0, 9.0]]", "[[0.5, 3.0], [9.0, 9.0]]"),
            "source[0].total_field_box",
        ),
        (
            plane_wave_scene(0.1).replace("[[3.0, 3.0], [9.0, 9.0]]", "[[-1.0, 3.0], [13.0, 9.0]]"),
            "source[0].total_field_box",
        ),
        (
            plane_wave_scene(0.1).replace("total_field_box = [[3.0, 3.0], [9.0, 9.0]]", ""),
            "source[0].total_field_box",
        ),
        (
            plane_wave_scene(0.1).replace("frequencies = [", "frequencies = [-1.0, "),
            "dft[0].frequencies[0]",
        ),
        (
            plane_wave_scene(0.1).replace("components = [\"Ez\"]", "components = [\"Hz\"]"),
            "dft[0].components[0]",
        ),
    ];
    for (text, key) in cases {
        let (k, shown) = scene_error(&text);
        println!("{key}: {shown}");
        assert_eq!(k, key, "{shown}");
        assert!(!shown.contains('\n'), "one line: {shown}");
    }
}

/// A 2 m × 1.6 m TMz box on the Yee lattice with the given `[boundary]` section.
fn yee_box(boundary: &str) -> String {
    format!(
        r#"
[domain]
polarization = "tmz"
layout = "yee"
size = [2.0, 1.6]
dx = 0.1
{boundary}
[kernel]
b = "auto"
[time]
steps = 1
"#
    )
}

/// Periodic faces: every row whose support crosses a face is wrapped (an interior
/// row, its (8)/(9) residuals at the interior level, round-off for these nearest-
/// neighbour operators); the cut box has boundary rows with order-one residuals.
#[test]
fn periodic_face_rows_are_interior_and_cut_faces_are_not() {
    let ring = sim(&yee_box("[boundary]\nx = \"periodic\"\ny = \"periodic\""));
    let r = ring.boundary_residuals.clone().expect("reported");
    let interior = ring.report.as_ref().expect("report").worst_interior_grad1();
    println!(
        "periodic: {} wrapped rows, (8) max {:.2e}, (9) max {:.2e} (interior (9) {:.2e}); {} boundary rows",
        r.wrapped.rows, r.wrapped.grad0_max, r.wrapped.grad1_max, interior, r.open.rows
    );
    assert_eq!(r.open.rows, 0);
    assert_eq!(r.with_walls.rows, 0);
    assert!(r.wrapped.rows > 0);
    // The wrapped rows are interior rows: the same residuals as the interior ones (b =
    // "auto" is the root of (9), found to ~1e-12; G entries are ±1/Δx = ±10).
    let interior0 = ring
        .report
        .as_ref()
        .expect("report")
        .terms
        .iter()
        .map(|t| t.grad0.interior_max)
        .fold(0.0, f64::max);
    assert!(
        r.wrapped.grad0_max <= interior0 + 1e-13,
        "{:e}",
        r.wrapped.grad0_max
    );
    assert!(
        r.wrapped.grad1_max <= interior + 1e-13,
        "{:e}",
        r.wrapped.grad1_max
    );
    assert!(r.wrapped.grad0_max <= 1e-10 && r.wrapped.grad1_max <= 1e-10);

    let cut = sim(&yee_box(""));
    let c = cut.boundary_residuals.clone().expect("reported");
    println!(
        "cut box: {} boundary rows, (8) max {:.2e}, (9) max {:.2e}",
        c.open.rows, c.open.grad0_max, c.open.grad1_max
    );
    assert_eq!(c.wrapped.rows, 0);
    assert!(c.open.rows > 0);
    assert!(
        c.open.grad1_max > 0.1,
        "truncated sums: {:e}",
        c.open.grad1_max
    );
    // No walls: nothing excluded, the same rows and values after them.
    assert_eq!(c.with_walls, c.open);
    assert_eq!(c.held_excluded.term_rows, 0);
}

/// PEC faces: the held Ez rows (on the faces) are the rows left out after the walls,
/// two curl terms each; the counts match the rows the walls zeroed.
#[test]
fn pec_held_rows_are_excluded_from_the_walled_residuals() {
    let s = sim(&pec_box(""));
    let r = s.boundary_residuals.clone().expect("reported");
    println!(
        "PEC box: open {} rows, (8) max {:.2e}, (9) max {:.2e}; with walls {} rows, (8) max {:.2e}, (9) max {:.2e}; held {:?}",
        r.open.rows,
        r.open.grad0_max,
        r.open.grad1_max,
        r.with_walls.rows,
        r.with_walls.grad0_max,
        r.with_walls.grad1_max,
        r.held_excluded
    );
    // Ez on the nodes: 2·31 + 2·19 of them on the faces, held at zero.
    let zero_rows = s
        .stepper
        .operators()
        .c_eh
        .outer_iterator()
        .filter(|row| row.data().iter().all(|v| *v == 0.0))
        .count();
    assert_eq!(r.held_excluded.e, 2 * 31 + 2 * 19);
    assert_eq!(r.held_excluded.e, zero_rows);
    assert_eq!(r.held_excluded.h, 0);
    // Ez has two curl terms (∂Hy/∂x, ∂Hx/∂y).
    assert_eq!(r.held_excluded.term_rows, 2 * r.held_excluded.e);
    assert_eq!(r.open.rows - r.with_walls.rows, r.held_excluded.term_rows);
    assert_eq!(r.wrapped.rows, 0);
    // The summary carries the report.
    let mut s = s;
    let summary = s
        .run(&RunOptions {
            steps: Some(1),
            ..RunOptions::default()
        })
        .expect("run");
    let json = serde_json::to_value(&summary).expect("serialises");
    let b = &json["boundary_residuals"];
    assert_eq!(b["held_excluded"]["e"], 2 * 31 + 2 * 19);
    assert!(b["open"]["grad1_max"].as_f64().expect("number") > 0.0);
    assert!(b["with_walls"]["rows"].as_u64().expect("number") > 0);
}

/// The committed scenes of the PML, slab and PEC-cylinder cases load (their runs are
/// in `bench/pml_reflection.py`, `bench/fresnel_slab.py`, `bench/sph_cylinder_mie.py`).
#[test]
fn committed_boundary_scenes_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes");
    for name in [
        "pml_reflection_tmz.toml",
        "pml_reflection_tmz_reference.toml",
        "fresnel_slab_1d.toml",
        "cylinder_tez_pec.toml",
    ] {
        let scene =
            sph_op::scene::load_scene(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!scene.sources.is_empty(), "{name}");
    }
}
