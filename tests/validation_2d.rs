//! 2-D TMz validation: a Ricker line current at the centre of a square domain against
//! the exact 2-D Green's function (`reference.kind = "line_current"`).
//!
//! Wavelength λ = c/f at the Ricker peak frequency f; particles per wavelength
//! ppw = λ/Δx. The Ricker wavelet (default delay t0 ≈ 1.87/f) is causal from t = 0,
//! so nothing can have been reflected while c·t is less than the distance from the
//! source to the nearest edge; we compare at t = 0.95 × that time. Particles closer
//! than half a wavelength to the source are left out: there the discrete point
//! source differs from the line singularity of the exact solution.
//!
//! A second-order scheme cuts the error by 4 per halving of Δx (order 2); the target
//! is an observed order ≥ 1.8 between successive resolutions.

use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, RunSummary, Simulation};
use sph_op::units::C0;
use std::path::Path;

/// λ (m).
const LAMBDA: f64 = 1.0;
/// Domain side in wavelengths.
const SIDE: f64 = 8.0;

fn line_current_run(kernel: &str, layout: &str, ppw: f64) -> RunSummary {
    line_current_sim(kernel, layout, ppw).1
}

fn line_current_sim(kernel: &str, layout: &str, ppw: f64) -> (Simulation, RunSummary) {
    let dx = LAMBDA / ppw;
    let side = SIDE * LAMBDA;
    let f = C0 / LAMBDA;
    let t_end = 0.95 * (side / 2.0) / C0;
    let text = format!(
        r#"
name = "line_current"
[domain]
polarization = "tmz"
layout = "{layout}"
size = [{side}, {side}]
dx = {dx}
[kernel]
name = "{kernel}"
b = "auto"
[time]
duration = {t_end:e}
courant = 0.9
[[source]]
component = "Ez"
type = "current"
position = [{c}, {c}]
profile = {{ kind = "ricker", frequency = {f:e} }}
[reference]
kind = "line_current"
min_radius = {rmin}
"#,
        c = side / 2.0,
        rmin = 0.5 * LAMBDA
    );
    let scene = parse_scene(&text, "<test>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("simulation builds");
    let t = (sim.steps as f64 - 0.5) * sim.stepper.dt();
    assert!(C0 * t < side / 2.0, "compared after the front met an edge");
    let summary = sim.run(&RunOptions::default()).expect("run succeeds");
    (sim, summary)
}

fn check_order(kernel: &str, layout: &str) {
    let mut previous: Option<f64> = None;
    for ppw in [10.0, 20.0, 40.0] {
        let s = line_current_run(kernel, layout, ppw);
        let e = s.error.expect("line_current reference");
        println!(
            "{kernel} {layout} b = {:.4} dx, ppw {ppw}: {} unknowns, {} steps, rel L2 {:.4e}, \
             max abs {:.4e} V/m",
            s.b_over_dx, s.unknowns, s.steps, e.rel_l2, e.max_abs
        );
        assert!(e.rel_l2.is_finite() && e.rel_l2 > 0.0);
        if let Some(coarse) = previous {
            let order = (coarse / e.rel_l2).log2();
            println!("  observed order {order:.3}");
            assert!(
                order >= 1.8,
                "{kernel} {layout}: order {order:.3} from ppw {} to {ppw} (need ≥ 1.8)",
                ppw / 2.0
            );
        }
        previous = Some(e.rel_l2);
    }
}

#[test]
fn line_current_converges_at_second_order_cubic_yee() {
    check_order("cubic", "yee");
}

#[test]
fn line_current_converges_at_second_order_gaussian_yee() {
    check_order("gaussian", "yee");
}

/// Finding, not a target. On the `collocated` layout (Ez at nodes, Hx and Hy at cell
/// centres, b = "auto": the four diagonal neighbours only) the derivative at a centre
/// is `[E(i+1,j) + E(i+1,j+1) − E(i,j) − E(i,j+1)]/(2Δx)`, whose symbol
/// `(2i/Δx) sin(kxΔx/2) cos(kyΔx/2)` vanishes with its y-partner at the checkerboard
/// wavenumber (π/Δx, π/Δx). Around it the discrete dispersion relation has a second
/// light cone, `ω ≈ c |k − (π, π)/Δx|`, so a point current source, which excites all
/// wavenumbers alike, radiates a checkerboard-modulated ghost copy of the cylindrical
/// wave at speed c. Its amplitude is comparable to the physical wave at every
/// resolution: the raw error stays of order 1. Removing the checkerboard content with
/// the filter `[1 2 1] ⊗ [1 2 1] / 16` (zero response at kxΔx = π or kyΔx = π),
/// applied to the computed and to the exact field alike, leaves an error that falls
/// at second order: the smooth part of the scheme is consistent.
#[test]
fn finding_collocated_point_source_radiates_a_checkerboard_ghost_wave() {
    use sph_op::particles::Component;
    use sph_op::reference::LineCurrent2d;
    use sph_op::source::TimeProfile;
    let side = SIDE * LAMBDA;
    let centre = side / 2.0;
    let f = C0 / LAMBDA;
    let mut raw = Vec::new();
    let mut filtered = Vec::new();
    for ppw in [10.0, 20.0, 40.0] {
        let (sim, s) = line_current_sim("cubic", "collocated", ppw);
        let e_raw = s.error.expect("reference").rel_l2;
        let dx = LAMBDA / ppw;
        let n = (side / dx).round() as usize + 1;
        let set = sim.arrangement.set(Component::Ez);
        assert_eq!(set.len(), n * n, "Ez nodes in row-major order");
        let t = sim.stepper.time_e();
        let profile = TimeProfile::Ricker {
            frequency: f,
            delay: None,
            amplitude: 1.0,
        };
        let exact = LineCurrent2d::new(centre, centre, profile);
        let radius = |k: usize| {
            let p = set.position(k);
            (p[0] - centre).hypot(p[1] - centre)
        };
        let x: Vec<f64> = (0..n * n)
            .map(|k| {
                let r = radius(k);
                if r < 0.25 * LAMBDA {
                    0.0 // never used: inside the excluded disc (filter reach 1 node)
                } else {
                    let p = set.position(k);
                    exact.ez(p[0], p[1], t)
                }
            })
            .collect();
        let e = sim.stepper.e();
        let filter = |v: &[f64], i: usize, j: usize| -> f64 {
            let w = [1.0, 2.0, 1.0];
            let mut acc = 0.0;
            for (a, wa) in w.iter().enumerate() {
                for (b, wb) in w.iter().enumerate() {
                    acc += wa * wb * v[(j + b - 1) * n + i + a - 1];
                }
            }
            acc / 16.0
        };
        let (mut num, mut den) = (0.0, 0.0);
        for j in 1..n - 1 {
            for i in 1..n - 1 {
                if radius(j * n + i) < 0.5 * LAMBDA {
                    continue;
                }
                let fx = filter(&x, i, j);
                num += (filter(e, i, j) - fx).powi(2);
                den += fx * fx;
            }
        }
        let e_filtered = (num / den).sqrt();
        println!(
            "collocated b = {:.4} dx, ppw {ppw}: rel L2 {e_raw:.4e}, checkerboard-filtered rel L2 {e_filtered:.4e}",
            s.b_over_dx
        );
        raw.push(e_raw);
        filtered.push(e_filtered);
    }
    for k in 1..raw.len() {
        let raw_order = (raw[k - 1] / raw[k]).log2();
        let filtered_order = (filtered[k - 1] / filtered[k]).log2();
        println!("  raw order {raw_order:.3}, filtered order {filtered_order:.3}");
        assert!(
            raw_order < 1.0 && raw[k] > 0.5,
            "the collocated raw error converges after all: {raw:?}"
        );
        assert!(
            filtered_order >= 1.8,
            "the checkerboard-filtered collocated error is not second order: {filtered:?}"
        );
    }
}
