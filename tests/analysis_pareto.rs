//! The run-time-against-error sweep: Pareto front, CSV, a sweep point, the work
//! prediction, and the statement behind the comparison with MEEP — sph-op with the
//! automatic b on the 1-D staggered line *is* Yee's FDTD scheme.

use sph_op::analysis::{
    pareto_front, parse_sweep_csv, predicted_work, run_point, sweep_csv, BSpec, SweepConfig,
    SweepPoint, ValidationScene,
};
use sph_op::kernel::KernelKind;
use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
use sph_op::units::{EPS0, MU0};
use std::path::Path;

#[test]
fn pareto_front_keeps_exactly_the_non_dominated_points() {
    let pts = [
        (1.0, 0.5),
        (2.0, 0.1),
        (3.0, 0.1), // dominated by (2, 0.1)
        (0.5, 0.9),
        (2.5, 0.05),
        (1.5, 0.6), // dominated by (1, 0.5)
        (f64::NAN, 0.0),
        (4.0, f64::INFINITY),
        (2.0, 0.1), // duplicate: neither strictly better, both kept
    ];
    let f = pareto_front(&pts);
    assert_eq!(
        f,
        vec![true, true, false, true, true, false, false, false, true]
    );
}

fn point(kernel: &str, ppw: f64, err: f64) -> SweepPoint {
    SweepPoint {
        scene: "1d".into(),
        solver: "sph-op".into(),
        kernel: kernel.into(),
        b: "auto".into(),
        b_over_dx: 0.324423,
        ppw,
        dx: 0.1,
        courant: 0.9,
        unknowns: 1201,
        nnz: 2400,
        steps: 227,
        rel_l2: err,
        step_s: 1.5e-3,
        build_s: f64::NAN,
        repeats: 3,
        active_set: true,
        note: "a, note; with commas".into(),
    }
}

#[test]
fn sweep_csv_round_trips() {
    let pts = vec![point("cubic", 10.0, 0.1), point("gaussian", 20.0, 0.05)];
    let text = sweep_csv(&pts);
    let back = parse_sweep_csv(Path::new("sweep.csv"), &text).unwrap();
    assert_eq!(back.len(), 2);
    assert_eq!(back[1].kernel, "gaussian");
    assert_eq!(back[1].ppw, 20.0);
    assert!((back[0].rel_l2 - 0.1).abs() < 1e-12);
    assert!(back[0].build_s.is_nan());
    assert!(back[0].active_set);
    // The note's commas survive: the field is quoted, not rewritten.
    assert!(text.contains(",\"a, note; with commas\"\n"), "{text}");
    assert_eq!(back[0].note, "a, note; with commas");
    let err = parse_sweep_csv(Path::new("other.csv"), "nonsense\n1,2").unwrap_err();
    assert!(
        err.to_string().contains("other.csv") && err.to_string().contains("not a sweep CSV"),
        "{err}"
    );
    // A row whose number does not parse is refused with its line and column.
    let bad = text.replacen(",1201,", ",many,", 1);
    let err = parse_sweep_csv(Path::new("bad.csv"), &bad).unwrap_err();
    assert!(
        err.to_string().contains("bad.csv") && err.to_string().contains("line 2: column 9"),
        "{err}"
    );
}

/// A hand-written Yee FDTD loop on the same line: E nodes i Δx (i = 0..N), H at
/// (i + ½) Δx, fields outside the line zero. `E_i −= dt/(ε Δx) (H_{i+½} − H_{i−½})`,
/// `H_{i+½} −= dt/(μ Δx) (E_{i+1} − E_i)`.
fn yee_1d(e: &mut [f64], h: &mut [f64], dt: f64, dx: f64, steps: usize) {
    let (ce, ch) = (dt / (EPS0 * dx), dt / (MU0 * dx));
    for _ in 0..steps {
        for i in 0..e.len() {
            let right = if i < h.len() { h[i] } else { 0.0 };
            let left = if i > 0 { h[i - 1] } else { 0.0 };
            e[i] -= ce * (right - left);
        }
        for i in 0..h.len() {
            h[i] -= ch * (e[i + 1] - e[i]);
        }
    }
}

#[test]
fn automatic_b_on_the_staggered_line_is_yee_fdtd() {
    for kernel in ["cubic", "gaussian"] {
        let text = format!(
            r#"
[domain]
polarization = "1d"
size = [20.0]
dx = 0.1
[kernel]
name = "{kernel}"
b = "auto"
[time]
steps = 300
courant = 0.95
active_set = false
[initial]
center = 8.0
width = 1.0
"#
        );
        let scene = parse_scene(&text, "<test>", Path::new(".")).unwrap();
        let mut sim = Simulation::new(scene).unwrap();
        let mut e = sim.stepper.e().to_vec();
        let mut h = sim.stepper.h().to_vec();
        let dt = sim.stepper.dt();
        sim.run(&RunOptions::default()).unwrap();
        yee_1d(&mut e, &mut h, dt, 0.1, 300);
        let scale = e.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let diff = sim
            .stepper
            .e()
            .iter()
            .zip(&e)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // The (9) root is found to 1e-12 in b/Δx; the stencil matches Yee to ~1e-11.
        assert!(
            diff < 1e-8 * scale,
            "{kernel}: max |E_sph − E_yee| = {diff:e}"
        );
    }
}

#[test]
fn a_sweep_point_reports_its_error_time_and_work() {
    let config = SweepConfig {
        scene: ValidationScene::Pulse1d,
        kernels: vec![KernelKind::Cubic],
        b: vec![BSpec::Root(1)],
        ppw: vec![10.0],
        courant: vec![0.9],
        repeats: 2,
        max_work: 1e12,
        active_set: false,
    };
    let p = run_point(&config, KernelKind::Cubic, BSpec::Root(1), 10.0, 0.9).unwrap();
    assert_eq!(p.repeats, 2);
    // The error is the committed sweep's (data/figures/pareto.csv, which the README's
    // Pareto figure plots): same scene, kernel, b, resolution and Courant number; the
    // CSV keeps 7 significant digits, the run is deterministic.
    let committed_csv = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/figures/pareto.csv");
    let committed = parse_sweep_csv(
        &committed_csv,
        &std::fs::read_to_string(&committed_csv).unwrap(),
    )
    .unwrap()
    .into_iter()
    .find(|q| {
        (
            q.scene.as_str(),
            q.solver.as_str(),
            q.kernel.as_str(),
            q.b.as_str(),
        ) == ("1d", "sph-op", "cubic", "auto")
            && q.ppw == 10.0
            && q.courant == 0.9
    })
    .expect("pareto.csv has the 1d sph-op cubic auto 10 ppw Courant 0.9 row");
    assert!(
        (p.rel_l2 / committed.rel_l2 - 1.0).abs() < 1e-6,
        "rel L2 {:e} differs from the committed {:e}",
        p.rel_l2,
        committed.rel_l2
    );
    assert_eq!((p.steps, p.nnz), (committed.steps, committed.nnz));
    assert!(p.step_s > 0.0 && p.build_s > 0.0);
    assert!((p.dx - std::f64::consts::PI / 10.0).abs() < 1e-12);
    // The prediction (lattice nonzeros × (steps + build)) is close to the run's count.
    let actual = p.nnz as f64 * (p.steps as f64 + sph_op::analysis::BUILD_STEP_EQUIVALENTS);
    let pred = predicted_work(
        ValidationScene::Pulse1d,
        KernelKind::Cubic,
        p.b_over_dx,
        10.0,
        0.9,
    );
    assert!((pred / actual - 1.0).abs() < 0.05, "{pred} vs {actual}");
    // Over the budget: skipped, with the reason.
    let tight = SweepConfig {
        max_work: 1.0,
        ..config
    };
    let s = run_point(&tight, KernelKind::Cubic, BSpec::Root(1), 10.0, 0.9).unwrap();
    assert!(s.note.starts_with("skipped"), "{}", s.note);
    assert!(s.rel_l2.is_nan());
}
