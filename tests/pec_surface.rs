//! A PEC circle resolved by body-fitted rings in TEz (`on_circle = "e"`): on the ring
//! particles on the surface only the tangential E is held at zero, the pair stays
//! skew-adjoint (energy conserved), and the normal E is free.

#[path = "common/energy_drift.rs"]
mod energy_drift;
use energy_drift::max_energy_drift;
use sph_op::scene::parse_scene;
use sph_op::simulation::{Model, Simulation};
use std::path::Path;

/// A 3 m TEz Yee patch (dx 0.1 m) with a PEC circle of radius 0.6 m fitted by rings
/// whose E particles lie on it, the compact global correction, `steps` steps at
/// Courant 0.99.
fn patch(steps: usize) -> String {
    format!(
        r#"
[domain]
polarization = "tez"
layout = "yee"
size = [3.0, 3.0]
dx = 0.1
volumes = "moments"
body_fitted = {{ center = [1.5, 1.5], radius = 0.6, rings = 2, on_circle = "e" }}
[kernel]
name = "cubic"
b = 0.8
correction = "global"
correction_objective = "compact"
[time]
steps = {steps}
courant = 0.99
[[object]]
shape = "circle"
center = [1.5, 1.5]
radius = 0.6
pec = true
"#
    )
}

fn scene(text: &str) -> sph_op::scene::Scene {
    parse_scene(text, "<test>", Path::new(".")).expect("scene parses")
}

#[test]
fn only_the_tangential_e_is_held_at_zero_on_the_surface() {
    let model = Model::build(&scene(&patch(10))).expect("builds");
    let pairs = model
        .materials
        .as_ref()
        .expect("materials")
        .pec_surface
        .clone();
    // round(2π·0.6/0.1) = 38 particles on the ring r = a.
    assert_eq!(pairs.len(), 38, "surface particles");
    let mut sim = Simulation::new(scene(&patch(10))).expect("builds");
    for (k, v) in sim.stepper.h_mut().iter_mut().enumerate() {
        *v = 2.6e-3 * (0.91 * k as f64).cos();
    }
    for _ in 0..500 {
        sim.stepper.step().expect("stable step");
    }
    let e = sim.stepper.e();
    let largest = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (mut tangential, mut normal) = (0.0f64, 0.0f64);
    for &(ix, iy, n) in &pairs {
        tangential = tangential.max((-n[1] * e[ix] + n[0] * e[iy]).abs());
        normal = normal.max((n[0] * e[ix] + n[1] * e[iy]).abs());
    }
    println!(
        "PEC surface, 500 steps: max |E.t| {:.2e}, max |E.n| {:.2e} of max |E|",
        tangential / largest,
        normal / largest
    );
    assert!(tangential <= 1e-12 * largest, "E.t = {tangential:e}");
    assert!(
        normal >= 1e-2 * largest,
        "E.n = {normal:e}: the normal part is not free"
    );
}

#[test]
fn the_pair_with_the_pec_surface_conserves_energy_for_1e5_steps() {
    let mut sim = Simulation::new(scene(&patch(100_000))).expect("builds");
    for (i, v) in sim.stepper.e_mut().iter_mut().enumerate() {
        *v = (0.37 * i as f64).sin();
    }
    for (k, v) in sim.stepper.h_mut().iter_mut().enumerate() {
        *v = 2.6e-3 * (0.91 * k as f64).cos();
    }
    let worst = max_energy_drift(&mut sim.stepper, 100_000);
    println!("PEC surface in TEz, 0.99 dt_max: max |U − U0|/U0 over 1e5 steps = {worst:.3e}");
    assert!(worst <= 1e-12, "energy drift {worst:e}");
}
