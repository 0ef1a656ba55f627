//! 1-D validation of the SPH leapfrog solver (Ex, Hy along z) against exact solutions.
//!
//! # Resolution
//! A Gaussian pulse `g(z) = exp(−(z/w)²)` has the spectrum `|ĝ(k)| ∝ exp(−k²w²/4)`,
//! which falls to 1/e of its peak at k = 2/w. We call `λ = 2π/(2/w) = π w` the pulse's
//! wavelength and define particles per wavelength as `ppw = π w / Δx`.
//!
//! # What second order predicts
//! With `b = "auto"` (the first root of the (9) residual) only nearest neighbours fall
//! in the kernel support on the staggered layout and the operator is the staggered
//! central difference, so the scheme is Yee's. Its dispersion relation
//! `sin(ωΔt/2)/(cΔt) = sin(kΔx/2)/Δx` gives, for kΔx ≪ 1, the phase-velocity error
//! `δv/c = −(kΔx)²(1 − S²)/24` (S = cΔt/Δx). After a distance D each Fourier mode is
//! shifted in phase by `φ(k) = D (1 − S²) Δx² k³ / 24`, and the relative L2 error of
//! the pulse is, to leading order,
//! ```text
//! ‖e‖/‖g‖ ≈ sqrt(∫ φ² |ĝ|² dk / ∫ |ĝ|² dk) = D (1 − S²) Δx² √15 / (24 w³)
//! ```
//! (|ĝ|² is a Gaussian in k of variance 1/w², whose sixth moment is 15/w⁶). Halving Δx
//! divides it by 4; the tests require at least 3.5.

use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, RunSummary, Simulation};
use sph_op::units::C0;
use std::f64::consts::PI;
use std::path::Path;

/// Pulse width w (m).
const W: f64 = 1.0;

fn simulation(text: &str) -> Simulation {
    let scene = parse_scene(text, "<test>", Path::new(".")).expect("scene parses");
    Simulation::new(scene).expect("simulation builds")
}

fn run(text: &str) -> (Simulation, RunSummary) {
    let mut sim = simulation(text);
    let summary = sim.run(&RunOptions::default()).expect("run succeeds");
    (sim, summary)
}

fn dx_of(ppw: f64) -> f64 {
    PI * W / ppw
}

/// A travelling pulse of width W starting at `center`, moving `direction`, on
/// [0, length], for `duration` seconds, compared with its exact translate.
fn pulse_scene(
    kernel: &str,
    b: &str,
    ppw: f64,
    length: f64,
    center: f64,
    direction: f64,
    duration: f64,
) -> String {
    format!(
        r#"
name = "pulse"
[domain]
polarization = "1d"
layout = "staggered"
size = [{length}]
dx = {dx}
[kernel]
name = "{kernel}"
b = {b}
[time]
duration = {duration:e}
courant = 0.9
[initial]
center = {center}
width = {W}
direction = {direction}
[reference]
kind = "pulse_1d"
"#,
        dx = dx_of(ppw)
    )
}

/// Distance travelled in the convergence runs, and the matching domain: 8 w of quiet
/// line on either side of the pulse (the tail there is e^{−64}).
const TRAVEL: f64 = 20.0 * W;

fn convergence_errors(kernel: &str, b: &str) -> Vec<(f64, RunSummary)> {
    [10.0, 20.0, 40.0]
        .into_iter()
        .map(|ppw| {
            let text = pulse_scene(kernel, b, ppw, TRAVEL + 16.0 * W, 8.0 * W, 1.0, TRAVEL / C0);
            let (_, s) = run(&text);
            (ppw, s)
        })
        .collect()
}

/// Leading-order dispersion error of the Yee scheme (module docs).
fn predicted_error(distance: f64, dx: f64, courant: f64) -> f64 {
    distance * (1.0 - courant * courant) * dx * dx * 15f64.sqrt() / (24.0 * W.powi(3))
}

/// The README's validation table, "1-D travelling pulse, b = auto": rel L2 at 10 / 20 /
/// 40 particles per wavelength, printed to 3 significant digits, the same for both
/// kernels (the automatic b is the nearest-neighbour stencil for either).
const README_AUTO_B_REL_L2: [(f64, &str); 3] =
    [(10.0, "6.34e-2"), (20.0, "1.53e-2"), (40.0, "3.79e-3")];

fn check_second_order(kernel: &str) {
    let runs = convergence_errors(kernel, "\"auto\"");
    let mut previous: Option<f64> = None;
    for ((ppw, s), (readme_ppw, readme)) in runs.iter().zip(README_AUTO_B_REL_L2) {
        let e = s.error.expect("pulse_1d reference").rel_l2;
        assert_eq!(*ppw, readme_ppw);
        assert_eq!(
            format!("{e:.2e}"),
            readme,
            "{kernel}, ppw {ppw}: rel L2 {e:e} is not the README's {readme}"
        );
        let p = predicted_error(TRAVEL, dx_of(*ppw), s.courant);
        println!(
            "{kernel} auto b = {:.4} dx, ppw {ppw}: rel L2 {e:.4e} (leading-order Yee \
             dispersion {p:.4e}), dt/dt_max {:.3}",
            s.b_over_dx, s.courant
        );
        assert!(e.is_finite() && e > 0.0);
        if let Some(coarse) = previous {
            let ratio = coarse / e;
            println!("  ratio {ratio:.3}");
            assert!(
                ratio >= 3.5,
                "{kernel}: doubling ppw to {ppw} cut the error by only {ratio:.3} (need ≥ 3.5)"
            );
        }
        previous = Some(e);
    }
}

#[test]
fn pulse_error_is_second_order_with_auto_b_cubic() {
    check_second_order("cubic");
}

#[test]
fn pulse_error_is_second_order_with_auto_b_gaussian() {
    check_second_order("gaussian");
}

/// Finding, not a target: at the paper's b = 0.92 Δx, condition (9) does not hold on
/// the staggered layout, the operator is not a consistent first derivative, and the
/// error stops falling at second order under refinement.
#[test]
fn finding_paper_b_0_92_is_not_second_order_on_staggered_layout() {
    let runs = convergence_errors("cubic", "0.92");
    let errors: Vec<f64> = runs
        .iter()
        .map(|(_, s)| s.error.expect("reference").rel_l2)
        .collect();
    for ((ppw, s), e) in runs.iter().zip(&errors) {
        println!(
            "cubic b = 0.92 dx, ppw {ppw}: rel L2 {e:.4e}, worst interior (9) residual {:.3e}",
            s.consistency_grad1.unwrap_or(f64::NAN)
        );
        let g1 = s.consistency_grad1.expect("assembled here");
        assert!(
            g1 > 1e-6,
            "(9) residual {g1:e}: b = 0.92 dx was expected to violate (9)"
        );
    }
    let ratio = errors[1] / errors[2];
    println!("  ratio ppw 20 → 40: {ratio:.3}");
    assert!(
        ratio < 3.5,
        "b = 0.92 dx converged at second order after all (ratio {ratio:.3})"
    );
}

/// Centroid of Ex² over the E particles.
fn centroid(sim: &Simulation) -> f64 {
    let z = sim
        .arrangement
        .set(sph_op::particles::Component::Ex)
        .axis(0);
    let e = sim.stepper.e();
    let (num, den) = z
        .iter()
        .zip(e)
        .fold((0.0, 0.0), |(n, d), (z, e)| (n + z * e * e, d + e * e));
    num / den
}

fn check_direction_and_speed(direction: f64) {
    let ppw = 20.0;
    let length = 30.0 * W;
    let center = if direction > 0.0 {
        8.0 * W
    } else {
        length - 8.0 * W
    };
    // Two legs, 2 w and then 10 w more: 12 w in all. The pulse starts 8 w from one
    // end with 22 w of line ahead and ends 10 w from the far end: no reflection.
    let mut sim = simulation(&pulse_scene(
        "cubic",
        "\"auto\"",
        ppw,
        length,
        center,
        direction,
        12.0 * W / C0,
    ));
    let dt = sim.stepper.dt();
    let n1 = (2.0 * W / (C0 * dt)).round() as usize;
    let n2 = (10.0 * W / (C0 * dt)).round() as usize;
    sim.run(&RunOptions {
        steps: Some(n1),
        ..Default::default()
    })
    .expect("leg 1");
    let (z1, t1) = (centroid(&sim), sim.stepper.time_e());
    sim.run(&RunOptions {
        steps: Some(n2),
        ..Default::default()
    })
    .expect("leg 2");
    let (z2, t2) = (centroid(&sim), sim.stepper.time_e());
    let v = (z2 - z1) / (t2 - t1);
    println!(
        "direction {direction}: centroid speed {v:.6e} m/s = {:.5} c",
        v / C0
    );
    assert!(
        (v - direction * C0).abs() <= 0.01 * C0,
        "centroid speed {v:e} m/s, expected {:e} within 1%",
        direction * C0
    );
    // And the centroid at t sits where the exact pulse does (also within 1% of the path).
    let expected = center + direction * C0 * t2;
    assert!(
        (z2 - expected).abs() <= 0.01 * C0 * t2,
        "centroid at {z2} m, exact pulse at {expected} m"
    );
}

#[test]
fn pulse_moves_in_positive_direction_at_c() {
    check_direction_and_speed(1.0);
}

#[test]
fn pulse_moves_in_negative_direction_at_c() {
    check_direction_and_speed(-1.0);
}

/// A Gaussian hard source at the centre of [0, L], L ≈ 40 w: the exact field is
/// `s(t − |z − z0|/c)` until the front (switched on at t = 0) reaches an end at
/// t = (L/2)/c ≈ 20 w/c. We compare at t = 17 w/c, when the pulse peak has travelled D = 12 w.
#[test]
fn hard_source_matches_retarded_signal_and_is_symmetric() {
    let ppw = 40.0;
    let dx = dx_of(ppw);
    // An even number of cells puts the middle E node at z0 = length/2.
    let length = 2.0 * (20.0 * W / dx).round() * dx;
    let width_t = W / C0;
    let delay = 5.0 * width_t;
    let t_end = 17.0 * W / C0;
    let text = format!(
        r#"
name = "hard"
[domain]
polarization = "1d"
size = [{length}]
dx = {dx}
[time]
duration = {t_end:e}
[[source]]
component = "Ex"
type = "hard"
position = [{z0}]
profile = {{ kind = "gaussian", width = {width_t:e}, delay = {delay:e} }}
[reference]
kind = "hard_source_1d"
"#,
        z0 = length / 2.0
    );
    let (sim, s) = run(&text);
    let t = sim.stepper.time_e();
    assert!(
        C0 * t < length / 2.0,
        "comparison after the front reached the ends"
    );
    let travelled = C0 * (t - delay);
    let e = s.error.expect("reference");
    let p = predicted_error(travelled, dx, s.courant);
    println!(
        "hard source ppw {ppw}: rel L2 {:.4e}, max abs {:.4e} (leading-order Yee \
         dispersion {p:.4e})",
        e.rel_l2, e.max_abs
    );
    // Each mode at distance r has the phase error of the formula with D = r; over the
    // pulse r ≈ D ± 5.5 w. The source itself adds no error in the Yee scheme beyond
    // this, so the error must be of the size of the dispersion estimate.
    let bound = p * (travelled + 5.5 * W) / travelled;
    assert!(
        e.rel_l2 <= bound,
        "hard source error {:.4e} above the dispersion estimate {bound:.4e}",
        e.rel_l2
    );

    // Symmetry: the lattice and the source are mirror-symmetric about z0.
    let z = sim
        .arrangement
        .set(sph_op::particles::Component::Ex)
        .axis(0);
    let ex = sim.stepper.e();
    let n = z.len();
    assert_eq!(n % 2, 1, "odd number of E nodes, source at the middle one");
    let mid = n / 2;
    assert!((z[mid] - length / 2.0).abs() < 1e-9 * length);
    let peak = ex.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let asym = (1..=mid)
        .map(|k| (ex[mid + k] - ex[mid - k]).abs())
        .fold(0.0, f64::max);
    println!("peak {peak:.4}, mirror asymmetry {asym:.3e}");
    assert!(peak > 0.5, "pulse peak {peak}");
    // Mirror images agree up to rounding: lattice coordinates carry an absolute
    // rounding of ε·L, which perturbs the kernel gradients (functions of x_i − x_j)
    // by ε·L/Δx relative, and the perturbation can accumulate once per step.
    let rounding = f64::EPSILON * (length / dx) * s.steps as f64;
    println!("mirror asymmetry bound {:.3e}", rounding * peak);
    assert!(
        asym <= rounding * peak,
        "left and right waves differ by {asym:e} (rounding bound {:e})",
        rounding * peak
    );
    // Both waves sit where the retarded signal puts them: the right-hand peak at
    // z0 + D (to a particle spacing).
    let right = (mid..n)
        .max_by(|&a, &b| ex[a].total_cmp(&ex[b]))
        .expect("nodes");
    assert!(
        (z[right] - (length / 2.0 + travelled)).abs() <= dx,
        "right peak at {}, expected {}",
        z[right],
        length / 2.0 + travelled
    );
}
