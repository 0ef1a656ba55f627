//! The global, skew-compatible correction (`kernel.correction = "global"`): both
//! directions consistent on interior rows, skew-adjoint by construction (energy
//! conserved, dt_max from Lanczos holds), convergence on jittered 1-D particles with
//! Voronoi volumes, and clear refusals of sets it cannot correct.

#[path = "common/energy_drift.rs"]
mod energy_drift;
#[path = "common/pulse_1d.rs"]
mod pulse_1d_scene;
use energy_drift::max_energy_drift;
use pulse_1d_scene::pulse_1d_scene;
#[path = "common/observed_order.rs"]
mod observed_order;
use observed_order::check_observed_order;
#[path = "common/interior_residuals.rs"]
mod interior_residuals;
use interior_residuals::worst_interior_residuals;
#[path = "common/tmz_patch.rs"]
mod tmz_patch;
use sph_op::scene::parse_scene;
use sph_op::simulation::{Model, RunOptions, RunSummary, Simulation};
use sph_op::units::C0;
use sph_op::Error;
use std::path::Path;
use tmz_patch::tmz_patch;

fn scene(text: &str) -> sph_op::scene::Scene {
    parse_scene(text, "<test>", Path::new(".")).expect("scene parses")
}

/// The 1-D travelling Gaussian pulse of `data/scenes/validation_1d_pulse.toml` (width
/// 1 m on a 60 m line, compared with the exact pulse after 100 ns) at spacing `dx`.
fn pulse_1d(dx: f64, jitter: f64, b: &str, volumes: &str, correction: &str) -> String {
    pulse_1d_scene(
        dx,
        &format!("jitter = {jitter}\nvolumes = \"{volumes}\""),
        &format!("name = \"cubic\"\nb = {b}\ncorrection = \"{correction}\""),
    )
}

fn run(text: &str) -> RunSummary {
    let mut sim = Simulation::new(scene(text)).expect("simulation builds");
    sim.run(&RunOptions::default()).expect("run succeeds")
}

/// A jittered TMz Yee patch, 24 × 24 cells of 0.1 m.
fn patch_2d(jitter: f64, b: &str) -> String {
    tmz_patch(jitter, b)
}

#[test]
fn both_directions_are_first_order_consistent_on_jittered_sets() {
    for (text, what) in [
        (
            pulse_1d(0.1, 0.2, "1.6", "voronoi", "global"),
            "1-D, 20 % jitter",
        ),
        (patch_2d(0.2, "1.0"), "TMz yee, 20 % jitter"),
        (patch_2d(0.3, "1.2"), "TMz yee, 30 % jitter"),
    ] {
        let plain = Model::build(&scene(&text.replace("\"global\"", "\"none\""))).expect("plain");
        let (p0, p1) = worst_interior_residuals(&plain);
        let model = Model::build(&scene(&text)).expect("corrected model builds");
        let (c0, c1) = worst_interior_residuals(&model);
        let report = model.global_correction.as_ref().expect("report");
        println!(
            "{what}: plain (8) {p0:.2e} (9) {p1:.2e}; corrected (8) {c0:.2e} (9) {c1:.2e}; \
             rows {} columns {} free {} multipliers {} in {:.3} s, change {:.3}, skew defect {:.1e}",
            report.constrained_rows,
            report.constrained_columns,
            report.free_rows,
            report.multipliers,
            report.seconds,
            report.relative_change,
            model.stability.skew_defect
        );
        assert!(
            p1 > 1e-2,
            "{what}: the plain SPH sums are inconsistent, (9) = {p1:e}"
        );
        assert!(c0 <= 1e-9 && c1 <= 1e-9, "{what}: (8) {c0:e}, (9) {c1:e}");
        assert!(report.row_residual <= 1e-9 && report.column_residual <= 1e-9);
        assert!(
            model.stability.skew_defect <= 1e-13,
            "{what}: skew defect {:e}",
            model.stability.skew_defect
        );
    }
}

#[test]
fn jittered_1d_pulse_converges_at_second_order_with_voronoi_volumes() {
    let mut previous: Option<f64> = None;
    for dx in [0.1, 0.05, 0.025] {
        let s = run(&pulse_1d(dx, 0.2, "1.6", "voronoi", "global"));
        let lattice = run(&pulse_1d(dx, 0.0, "1.6", "voronoi", "global"));
        let e = s.error.as_ref().expect("reference").rel_l2;
        let e_lattice = lattice.error.as_ref().expect("reference").rel_l2;
        let yee = run(&pulse_1d(dx, 0.0, "\"auto\"", "nominal", "none"));
        println!(
            "dx {dx}: Yee (b = auto, lattice) rel L2 {:.4e}",
            yee.error.as_ref().expect("reference").rel_l2
        );
        println!(
            "dx {dx}: 20 % jitter rel L2 {e:.4e} (same operator on the lattice {e_lattice:.4e}), \
             c dt_max/dx {:.4} (lattice {:.4}), nnz/unknown {:.2}",
            C0 * s.dt_max / dx,
            C0 * lattice.dt_max / dx,
            s.nnz as f64 / s.unknowns as f64
        );
        assert!(
            e <= 1.5 * e_lattice,
            "jittered error {e} vs lattice {e_lattice}"
        );
        assert!(
            s.dt_max >= 0.9 * lattice.dt_max,
            "dt_max collapsed under jitter: {} vs {}",
            s.dt_max,
            lattice.dt_max
        );
        previous = check_observed_order(previous, e, 1.8);
    }
}

/// The 1-D pulse with the degree-3 correction: Wendland C2 at b = 2.2 Δx, volumes from
/// the degree-5 quadrature, and a fixed step `c·dt/Δx = cfl` (the scene
/// `data/scenes/irregular_1d_pulse_global3.toml` at other spacings and steps).
fn pulse_1d_degree3(dx: f64, jitter: f64, cfl: f64) -> String {
    let dt = cfl * dx / C0;
    pulse_1d(dx, jitter, "2.2", "quadrature", "global")
        .replace("name = \"cubic\"", "name = \"wendland-c2\"")
        .replace(
            "correction = \"global\"",
            "correction = \"global\"\ncorrection_degree = 3",
        )
        .replace("courant = 0.9", &format!("dt = {dt:e}"))
}

/// Degree 3 with quadrature volumes: fourth order in space on 20 %-jittered particles,
/// the same error as on the lattice, and below Yee's at 20 ppw once the time step is
/// small enough for the spatial error to show (c·dt/Δx = 0.1).
#[test]
fn degree_three_is_fourth_order_in_space_on_jittered_particles() {
    let mut previous: Option<f64> = None;
    for dx in [0.1, 0.05, 0.025] {
        let s = run(&pulse_1d_degree3(dx, 0.2, 0.1));
        let lattice = run(&pulse_1d_degree3(dx, 0.0, 0.1));
        let yee = run(&pulse_1d(dx, 0.0, "\"auto\"", "nominal", "none"));
        let e = s.error.as_ref().expect("reference").rel_l2;
        let e_lattice = lattice.error.as_ref().expect("reference").rel_l2;
        let e_yee = yee.error.as_ref().expect("reference").rel_l2;
        let report = s
            .global_correction
            .as_ref()
            .expect("global correction report");
        println!(
            "dx {dx}: degree 3, 20 % jitter rel L2 {e:.4e} (lattice {e_lattice:.4e}; Yee at \
             Courant 0.9 {e_yee:.4e}), c dt_max/dx {:.4} (lattice {:.4}), nnz/unknown {:.2}, \
             residuals {:.1e} / {:.1e}, ridged blocks {}",
            C0 * s.dt_max / dx,
            C0 * lattice.dt_max / dx,
            s.nnz as f64 / s.unknowns as f64,
            report.row_residual,
            report.column_residual,
            report.ridged_blocks
        );
        assert!(e <= 1.2 * e_lattice, "jittered {e} vs lattice {e_lattice}");
        assert!(
            report.row_residual <= 1e-6 && report.column_residual <= 1e-6,
            "constraints not met: {} / {}",
            report.row_residual,
            report.column_residual
        );
        if dx <= 0.05 {
            assert!(e < e_yee, "degree 3 at 20 % jitter {e} vs Yee {e_yee}");
        }
        if dx == 0.05 {
            // The committed scene is this case.
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("data/scenes/irregular_1d_pulse_global3.toml");
            let committed = sph_op::scene::load_scene(&path).expect("committed scene loads");
            let mut sim = Simulation::new(committed).expect("simulation builds");
            let c = sim.run(&RunOptions::default()).expect("run succeeds");
            let e_committed = c.error.as_ref().expect("reference").rel_l2;
            assert!((e_committed - e).abs() <= 1e-9 * e, "{e_committed} vs {e}");
        }
        previous = check_observed_order(previous, e, 3.5);
    }
}

/// The 1-D pulse on a lattice graded 2× along z (`domain.grading`), Voronoi volumes,
/// cubic b = 1.6 Δx, global correction: both directions consistent, second order.
#[test]
fn graded_1d_pulse_converges_at_second_order() {
    let graded = |dx: f64| {
        pulse_1d(dx, 0.0, "1.6", "voronoi", "global").replace(
            "volumes = ",
            "grading = { axis = \"z\", ratio = 2.0 }\nvolumes = ",
        )
    };
    let model = Model::build(&scene(&graded(0.1))).expect("graded model builds");
    let x = model.arrangement.sets[0].axis(0);
    let (first, last) = (x[1] - x[0], x[x.len() - 1] - x[x.len() - 2]);
    assert!(
        (last / first - 2.0).abs() < 0.01,
        "spacing ratio {}",
        last / first
    );
    let (c0, c1) = worst_interior_residuals(&model);
    let plain = Model::build(&scene(&graded(0.1).replace("\"global\"", "\"none\""))).unwrap();
    let (p0, p1) = worst_interior_residuals(&plain);
    println!("graded 2x: plain (8) {p0:.2e} (9) {p1:.2e}; corrected (8) {c0:.2e} (9) {c1:.2e}");
    // Entries are O(10) m⁻¹ here (b = 0.16 m): 1e-8 is the solve's rounding, 1e-9
    // relative.
    assert!(c0 <= 1e-8 && c1 <= 1e-8, "graded: (8) {c0:e}, (9) {c1:e}");
    assert!(p1 > 1e3 * c1, "plain SPH on the graded set: (9) {p1:e}");
    let mut previous: Option<f64> = None;
    for dx in [0.1, 0.05, 0.025] {
        let s = run(&graded(dx));
        let e = s.error.as_ref().expect("reference").rel_l2;
        println!(
            "dx {dx}: graded 2x rel L2 {e:.4e}, c dt_max/dx {:.4}",
            C0 * s.dt_max / dx
        );
        previous = check_observed_order(previous, e, 1.8);
    }
}

/// The same graded set with the degree-3 correction and quadrature volumes, at a fixed
/// c·dt/Δx_min = 0.1 (Δx_min = 0.69 Δx): fourth order in space.
#[test]
fn graded_1d_pulse_is_fourth_order_with_degree_three() {
    let mut previous: Option<f64> = None;
    for dx in [0.1, 0.05, 0.025] {
        let text = pulse_1d_degree3(dx, 0.0, 0.069).replace(
            "jitter = 0",
            "jitter = 0\ngrading = { axis = \"z\", ratio = 2.0 }",
        );
        let s = run(&text);
        let e = s.error.as_ref().expect("reference").rel_l2;
        let report = s
            .global_correction
            .as_ref()
            .expect("global correction report");
        println!(
            "dx {dx}: graded 2x, degree 3, rel L2 {e:.4e}, c dt_max/dx {:.4}, residuals \
             {:.1e} / {:.1e}",
            C0 * s.dt_max / dx,
            report.row_residual,
            report.column_residual
        );
        previous = check_observed_order(previous, e, 3.5);
    }
}

#[test]
fn plain_sph_on_the_same_jittered_particles_does_not_converge() {
    let coarse = run(&pulse_1d(0.1, 0.2, "1.6", "voronoi", "none"));
    let fine = run(&pulse_1d(0.05, 0.2, "1.6", "voronoi", "none"));
    let (a, b) = (
        coarse.error.expect("reference").rel_l2,
        fine.error.expect("reference").rel_l2,
    );
    println!("plain SPH, 20 % jitter: rel L2 {a:.4e} -> {b:.4e}");
    assert!(
        a / b < 2.0,
        "plain SPH improved by {} under refinement",
        a / b
    );
}

#[test]
fn corrected_pair_conserves_energy_for_1e5_steps_and_stops_above_dt_max() {
    // A closed line: 200 cells, 20 % jitter, Voronoi volumes, a pulse at the centre.
    let text = |courant: f64| {
        format!(
            r#"
[domain]
polarization = "1d"
size = [10.0]
dx = 0.05
jitter = 0.2
volumes = "voronoi"
[kernel]
b = 1.6
correction = "global"
[time]
steps = 100000
courant = {courant}
allow_unstable = true
[initial]
center = 5.0
width = 0.5
"#
        )
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut sim = Simulation::new(scene(&text(0.99))).expect("builds");
        assert_eq!(sim.stability.method, "lanczos");
        let worst = max_energy_drift(&mut sim.stepper, 100_000);
        println!("global correction, 20 % jitter, 0.99 dt_max: max |U − U0|/U0 over 1e5 steps = {worst:.3e}");
        assert!(worst <= 1e-12, "energy drift {worst:e}");
        let mut sim = Simulation::new(scene(&text(1.02))).expect("builds");
        let mut failure = None;
        for _ in 0..100_000 {
            if let Err(e) = sim.stepper.step() {
                failure = Some(e);
                break;
            }
        }
        match failure {
            Some(Error::NonFinite(msg)) => assert!(msg.contains("dt/dt_max = 1.0200"), "{msg}"),
            other => panic!("expected a non-finite stop at 1.02 dt_max, got {other:?}"),
        }
    });
}

#[test]
fn degree_three_pair_conserves_energy_for_1e5_steps() {
    // A closed line: 200 cells, 30 % jitter, quadrature volumes, Wendland C2 b = 2.2 Δx.
    let text = r#"
[domain]
polarization = "1d"
size = [10.0]
dx = 0.05
jitter = 0.3
volumes = "quadrature"
[kernel]
name = "wendland-c2"
b = 2.2
correction = "global"
correction_degree = 3
[time]
steps = 100000
courant = 0.99
[initial]
center = 5.0
width = 0.5
"#;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut sim = Simulation::new(scene(text)).expect("builds");
        assert_eq!(sim.stability.method, "lanczos");
        let worst = max_energy_drift(&mut sim.stepper, 100_000);
        println!(
            "degree-3 global correction, 30 % jitter, 0.99 dt_max: max |U − U0|/U0 over 1e5 \
             steps = {worst:.3e}"
        );
        assert!(worst <= 1e-12, "energy drift {worst:e}");
    });
}

/// Moment-fitted volumes on a 20 %-jittered TMz patch: both sets integrate linear
/// functions exactly over the box, and the corrected pair allows a larger dt_max than
/// with nominal volumes (the first-moment conflict the correction spreads is gone).
#[test]
fn moment_fitted_volumes_integrate_linear_functions_and_raise_dt_max() {
    let nominal = Model::build(&scene(&patch_2d(0.2, "0.8"))).expect("nominal builds");
    let text = patch_2d(0.2, "0.8").replace("seed = 7", "seed = 7\nvolumes = \"moments\"");
    let moments = Model::build(&scene(&text)).expect("moments build");
    for set in &moments.arrangement.sets {
        let v = set.volumes();
        let area: f64 = v.iter().sum();
        let mx: f64 = (0..set.len()).map(|i| v[i] * set.position(i)[0]).sum();
        let my: f64 = (0..set.len()).map(|i| v[i] * set.position(i)[1]).sum();
        // The box is [0, 2.4]²: area 5.76, first moments 5.76 · 1.2.
        assert!((area - 5.76).abs() < 1e-12, "area {area}");
        assert!(
            (mx - 6.912).abs() < 1e-11 && (my - 6.912).abs() < 1e-11,
            "{mx} {my}"
        );
        assert!(v.iter().all(|&x| x > 0.0));
    }
    let (c0, c1) = worst_interior_residuals(&moments);
    let (dn, dm) = (nominal.stability.dt_max, moments.stability.dt_max);
    println!(
        "TMz patch, 20 % jitter, b = 0.8: c dt_max/dx nominal {:.4}, moments {:.4}; \
         residuals (8) {c0:.1e} (9) {c1:.1e}",
        C0 * dn / 0.1,
        C0 * dm / 0.1
    );
    assert!(c0 <= 1e-9 && c1 <= 1e-9, "(8) {c0:e}, (9) {c1:e}");
    assert!(
        dm > 1.2 * dn,
        "dt_max with moments {dm:e} vs nominal {dn:e}"
    );
}

#[test]
fn too_narrow_a_support_is_refused_naming_the_particle() {
    // b = 0.6 Δx on a 30 %-jittered Yee patch: the support holds about one H particle
    // per E row, too few for three conditions.
    match Model::build(&scene(&patch_2d(0.3, "0.6"))) {
        Err(Error::Scene { key, reason }) => {
            assert_eq!(key, "kernel.b");
            assert!(reason.contains("infeasible at"), "{reason}");
            assert!(reason.contains("particle"), "{reason}");
            assert!(reason.contains("neighbours"), "{reason}");
        }
        other => panic!("expected a kernel.b error, got {other:?}"),
    }
}

#[test]
fn a_system_the_factorisation_refuses_is_named_by_its_first_failing_particle() {
    // Wendland C2, b = 1.6 Δx, 20 % jitter at Δx = w/40: the weights of entries at
    // the edge of the support are tiny and the system loses positive definiteness in
    // floating point (README, the 1-D kernel table).
    let text = pulse_1d(0.025, 0.2, "1.6", "voronoi", "global")
        .replace("name = \"cubic\"", "name = \"wendland-c2\"");
    match Model::build(&scene(&text)) {
        Err(Error::Scene { key, reason }) => {
            assert_eq!(key, "kernel.correction");
            assert!(reason.contains("could not be factored"), "{reason}");
            // "the conditions of the Hy particle at (x, 0.000000, 0.000000) (index k
            // in the order stepped)"
            let at = reason.find("particle at (").expect("a particle is named");
            let x: f64 = reason[at + "particle at (".len()..]
                .split(',')
                .next()
                .and_then(|v| v.trim().parse().ok())
                .expect("its x coordinate");
            assert!((0.0..=60.0).contains(&x), "{reason}");
            assert!(reason.contains("in the order stepped"), "{reason}");
            assert!(reason.contains("kernel.b"), "{reason}");
        }
        other => panic!("expected a kernel.correction error, got {other:?}"),
    }
}

#[test]
fn voronoi_and_quadrature_volumes_are_refused_in_2d_and_a_bad_degree_names_its_key() {
    for rule in ["voronoi", "quadrature"] {
        let text =
            patch_2d(0.1, "1.0").replace("seed = 7", &format!("seed = 7\nvolumes = \"{rule}\""));
        match Model::build(&scene(&text)) {
            Err(Error::Scene { key, reason }) => {
                assert_eq!(key, "domain.volumes");
                assert!(reason.contains("1-D only"), "{reason}");
            }
            other => panic!("expected a domain.volumes error for {rule}, got {other:?}"),
        }
    }
    let text = patch_2d(0.1, "1.0").replace(
        "correction = \"global\"",
        "correction = \"global\"\ncorrection_degree = 7",
    );
    match Model::build(&scene(&text)) {
        Err(Error::Scene { key, .. }) => assert_eq!(key, "kernel.correction_degree"),
        other => panic!("expected a kernel.correction_degree error, got {other:?}"),
    }
}
