//! The committed cylinder scenes against the Mie series at Δx = 0.1 and 0.05 m: the
//! dielectric cylinder (10 and 20 particles per wavelength in the dielectric) and the
//! PEC cylinder, staircased and on body-fitted rings.

use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
use std::path::Path;

fn combined_error(dx: f64) -> f64 {
    scene_error("data/scenes/cylinder_tmz_dielectric.toml", dx)
}

fn scene_error(file: &str, dx: f64) -> f64 {
    let text = std::fs::read_to_string(file)
        .expect("committed scene")
        .replace("dx = 0.05", &format!("dx = {dx}"))
        .replace("layers = 20", &format!("layers = {}", (1.0 / dx).round()));
    let scene = parse_scene(&text, "<test>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("builds");
    let s = sim.run(&RunOptions::default()).expect("runs");
    let e = s.scattering_error.expect("mie_cylinder reference");
    println!(
        "dx {dx}: annulus {:.4e}, inside {:.4e}, combined {:.4e} ({} + {} particles)",
        e.annulus_rel_l2,
        e.inside_rel_l2.unwrap_or(f64::NAN),
        e.combined_rel_l2,
        e.annulus_particles,
        e.inside_particles
    );
    e.combined_rel_l2
}

#[test]
fn dielectric_cylinder_converges_to_the_mie_series_at_second_order() {
    let coarse = combined_error(0.1);
    let fine = combined_error(0.05);
    let order = (coarse / fine).log2();
    println!("order {order:.3}");
    assert!(fine < 0.03, "20 ppw: {fine:e}");
    assert!(order >= 1.8, "order {order:.3}");
}

/// The PEC cylinder is a staircase (E entries inside held at zero): first order, as
/// MEEP's is (bench/results/meep_cylinder_mie.json). Its plane wave's phase origin
/// lies inside the PEC, which is allowed (it is not an injection point).
#[test]
fn pec_cylinder_converges_at_first_order_on_the_staircase() {
    let coarse = scene_error("data/scenes/cylinder_tmz_pec.toml", 0.1);
    let fine = scene_error("data/scenes/cylinder_tmz_pec.toml", 0.05);
    let order = (coarse / fine).log2();
    println!("PEC order {order:.3}");
    assert!(fine < 0.06, "20 ppw: {fine:e}");
    assert!(order >= 0.8, "order {order:.3}");
}

/// The rings scene `rings` at Δx = 0.1 and 0.05 m against the staircase scene
/// `staircase` at 0.05 m: (observed order, rings' error at 0.05, staircase's error).
fn rings_against_the_staircase(rings: &str, staircase: &str) -> (f64, f64, f64) {
    let coarse = scene_error(rings, 0.1);
    let fine = scene_error(rings, 0.05);
    let stair = scene_error(staircase, 0.05);
    let order = (coarse / fine).log2();
    println!(
        "{rings}: order {order:.3}; at dx 0.05 {fine:.4e} against the staircase's \
         {stair:.4e} ({:.2}x)",
        fine / stair
    );
    (order, fine, stair)
}

/// The PEC cylinder on body-fitted rings whose Ez ring lies on the surface (held at
/// zero there: tangential E = 0 on the circle itself), with the compact objective:
/// second order, and below the staircase's error at the same Δx.
#[test]
fn pec_cylinder_on_body_fitted_rings_is_second_order_and_beats_the_staircase() {
    let (order, fine, staircase) = rings_against_the_staircase(
        "data/scenes/cylinder_tmz_pec_body_fitted_compact.toml",
        "data/scenes/cylinder_tmz_pec.toml",
    );
    assert!(order >= 1.8, "order {order:.3}");
    assert!(fine <= 0.5 * staircase, "{fine:e} against {staircase:e}");
}

/// TEz on a PEC cylinder fitted by rings whose E particles lie on the surface
/// (`on_circle = "e"`: only E·t held at zero there, `tests/pec_surface.rs`): well
/// below the staircase's error at the same Δx, and converging faster than it.
#[test]
fn tez_pec_cylinder_on_body_fitted_rings_beats_the_staircase() {
    let (order, fine, staircase) = rings_against_the_staircase(
        "data/scenes/cylinder_tez_pec_body_fitted_compact.toml",
        "data/scenes/cylinder_tez_pec.toml",
    );
    assert!(order >= 1.5, "order {order:.3}");
    assert!(fine <= 0.5 * staircase, "{fine:e} against {staircase:e}");
}
