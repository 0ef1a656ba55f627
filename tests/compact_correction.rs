//! The global correction's compact objective (`kernel.correction_objective =
//! "compact"`): the Yee stencil on a lattice, Yee's accuracy on jittered particles,
//! energy conservation, and the refusal of the key without the global correction.

#[path = "common/energy_drift.rs"]
mod energy_drift;
use energy_drift::max_energy_drift;
#[path = "common/tmz_patch.rs"]
mod tmz_patch;
use sph_op::scene::parse_scene;
use sph_op::simulation::{Model, RunOptions, Simulation};
use sph_op::Error;
use std::path::Path;
use tmz_patch::tmz_patch;

fn scene(text: &str) -> sph_op::scene::Scene {
    parse_scene(text, "<test>", Path::new(".")).expect("scene parses")
}

/// The TMz Yee patch of the global-correction tests at b = 0.8 Δx with the compact
/// objective.
fn patch_2d(jitter: f64) -> String {
    tmz_patch(jitter, "0.8").replace(
        "correction = \"global\"\n",
        "correction = \"global\"\ncorrection_objective = \"compact\"\n",
    )
}

#[test]
fn compact_objective_gives_the_yee_stencil_on_interior_lattice_rows() {
    let compact = Model::build(&scene(&patch_2d(0.0))).expect("compact builds");
    let yee_text = patch_2d(0.0).replace("b = 0.8", "b = \"auto\"").replace(
        "correction = \"global\"\ncorrection_objective = \"compact\"\n",
        "",
    );
    let yee = Model::build(&scene(&yee_text)).expect("yee builds");
    let (c, y) = (&compact.operators.c_eh, &yee.operators.c_eh);
    let ez = compact.arrangement.set(sph_op::particles::Component::Ez);
    let scale = y.data().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    let mut rows = 0;
    for i in 0..ez.len() {
        let p = ez.position(i);
        // Rows whose support (1.6 Δx) and their columns' supports lie inside the box.
        if p[0].min(p[1]) < 0.45 || p[0].max(p[1]) > 1.95 {
            continue;
        }
        rows += 1;
        let (cr, yr) = (c.outer_view(i).expect("row"), y.outer_view(i).expect("row"));
        for (j, v) in cr.iter() {
            let reference = yr.get(j).copied().unwrap_or(0.0);
            worst = worst.max((v - reference).abs() / scale);
        }
        for (j, v) in yr.iter() {
            if cr.get(j).is_none() {
                worst = worst.max(v.abs() / scale);
            }
        }
    }
    println!("compact objective on the lattice: {rows} interior Ez rows, max |C − C_Yee| / max |C_Yee| = {worst:.2e}");
    assert!(rows > 100);
    assert!(
        worst <= 1e-4,
        "compact operator differs from Yee by {worst:e}"
    );
}

#[test]
fn compact_objective_conserves_energy_at_30_percent_jitter() {
    let text = patch_2d(0.3).replace("steps = 10", "steps = 100000\ncourant = 0.99");
    let mut sim = Simulation::new(scene(&text)).expect("builds");
    // A rough field everywhere: every mode of the pair is excited.
    for (i, v) in sim.stepper.e_mut().iter_mut().enumerate() {
        *v = (0.37 * i as f64).sin();
    }
    for (k, v) in sim.stepper.h_mut().iter_mut().enumerate() {
        *v = 2.6e-3 * (0.91 * k as f64).cos();
    }
    let worst = max_energy_drift(&mut sim.stepper, 100_000);
    println!(
        "compact objective, 30 % jitter, 0.99 dt_max: max |U − U0|/U0 over 1e5 steps = {worst:.3e}"
    );
    assert!(worst <= 1e-12, "energy drift {worst:e}");
}

#[test]
fn compact_objective_on_the_jittered_line_current_is_within_1_5_of_yee() {
    let jittered = std::fs::read_to_string("data/scenes/irregular_2d_line_current_compact.toml")
        .expect("scene file");
    let yee = std::fs::read_to_string("data/scenes/validation_2d_line_current_tmz.toml")
        .expect("scene file");
    let error = |text: &str| {
        let mut sim = Simulation::new(scene(text)).expect("builds");
        let summary = sim.run(&RunOptions::default()).expect("runs");
        summary.error.expect("reference").rel_l2
    };
    let (e_jit, e_yee) = (error(&jittered), error(&yee));
    println!(
        "TMz line current, 20 ppw: compact, 20 % jitter, hat volumes {e_jit:.4} against Yee {e_yee:.4} ({:.2}x)",
        e_jit / e_yee
    );
    assert!(e_jit <= 1.5 * e_yee, "{e_jit} > 1.5 x {e_yee}");
}

#[test]
fn compact_objective_without_the_global_correction_is_refused() {
    let text = patch_2d(0.1).replace("correction = \"global\"\n", "");
    match Model::build(&scene(&text)) {
        Err(Error::Scene { key, reason }) => {
            assert_eq!(key, "kernel.correction_objective");
            assert!(
                reason.contains("kernel.correction = \"global\""),
                "{reason}"
            );
        }
        other => panic!("expected a kernel.correction_objective error, got {other:?}"),
    }
}
