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
    sim.run(&RunOptions::default()).expect("run succeeds")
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

#[test]
fn line_current_converges_at_second_order_cubic_collocated() {
    check_order("cubic", "collocated");
}

#[test]
fn zz_explore_collocated() {
    use sph_op::reference::LineCurrent2d;
    use sph_op::source::TimeProfile;
    for ppw in [10.0, 20.0, 40.0] {
        let dx = LAMBDA / ppw;
        let side = SIDE * LAMBDA;
        let f = C0 / LAMBDA;
        let t_end = 0.95 * (side / 2.0) / C0;
        let text = format!(
            r#"
[domain]
polarization = "tmz"
layout = "collocated"
size = [{side}, {side}]
dx = {dx}
[time]
duration = {t_end:e}
[[source]]
component = "Ez"
type = "current"
position = [{c}, {c}]
profile = {{ kind = "ricker", frequency = {f:e} }}
"#,
            c = side / 2.0
        );
        let scene = parse_scene(&text, "<test>", Path::new(".")).unwrap();
        let mut sim = Simulation::new(scene).unwrap();
        sim.run(&RunOptions::default()).unwrap();
        let set = sim.arrangement.set(sph_op::particles::Component::Ez);
        let n = (side / dx).round() as usize + 1;
        assert_eq!(set.len(), n * n);
        let t = sim.stepper.time_e();
        let lc = LineCurrent2d::new(side / 2.0, side / 2.0, TimeProfile::Ricker { frequency: f, delay: None, amplitude: 1.0 });
        let e = sim.stepper.e();
        let mut x = vec![0.0; n * n];
        for k in 0..n * n {
            let p = set.position(k);
            let r = ((p[0] - side / 2.0).powi(2) + (p[1] - side / 2.0).powi(2)).sqrt();
            x[k] = if r < 1e-9 { 0.0 } else { lc.ez(p[0], p[1], t) };
        }
        let filt = |v: &[f64], i: usize, j: usize| -> f64 {
            let w = [1.0, 2.0, 1.0];
            let mut s = 0.0;
            for a in 0..3 { for b in 0..3 { s += w[a] * w[b] * v[(j + b - 1) * n + i + a - 1]; } }
            s / 16.0
        };
        let (mut num, mut den, mut nr, mut dr, mut cb) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for j in 1..n - 1 { for i in 1..n - 1 {
            let p = set.position(j * n + i);
            let r = ((p[0] - side / 2.0).powi(2) + (p[1] - side / 2.0).powi(2)).sqrt();
            if r < 0.5 * LAMBDA { continue; }
            let d = filt(e, i, j) - filt(&x, i, j);
            num += d * d; den += filt(&x, i, j).powi(2);
            let raw = e[j * n + i] - x[j * n + i];
            nr += raw * raw; dr += x[j*n+i].powi(2);
            let sgn = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            cb += sgn * raw;
        }}
        println!("collocated ppw {ppw}: raw rel {:.4e}, filtered rel {:.4e}, checkerboard mean {:.3e}", (nr/dr).sqrt(), (num/den).sqrt(), cb);
    }
}
