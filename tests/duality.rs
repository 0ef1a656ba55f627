//! TEz (Hz, Ex, Ey) is the dual of TMz (Ez, Hx, Hy), on the operators and on a run.
//!
//! # Operators
//! `Arrangement::lattice` puts Hz where Ez is, Ex where Hx is and Ey where Hy is, so
//! both polarizations assemble the same gradients G_a between the same two sets. With
//! the curl terms (signs from the PDEs)
//! ```text
//! TMz  C_EH = (1/ε) [ −G_y(Ez←Hx)   +G_x(Ez←Hy) ]     C_HE = (1/μ) [ −G_y(Hx←Ez) ; +G_x(Hy←Ez) ]
//! TEz  C_EH = (1/ε) [ +G_y(Ex←Hz) ; −G_x(Ey←Hz) ]     C_HE = (1/μ) [ +G_y(Hz←Ex)   −G_x(Hz←Ey) ]
//! ```
//! so `C_HE(TEz) = −(ε/μ) C_EH(TMz)` and `C_EH(TEz) = −(μ/ε) C_HE(TMz)` entry by entry.
//!
//! # Runs
//! Write A = C_EH(TMz), B = C_HE(TMz) (dt folded in). A TMz step n is
//! `Ez^{n+½} = Ez^{n−½} + A H^n + a_J J(n dt)`, `H^{n+1} = H^n + B Ez^{n+½}` with the
//! current-source weight `a_J = −dt/(ε V)` (electric currents act at t^n). A TEz step n
//! is `E'^{n+½} = E'^{n−½} − (μ/ε) B Hz^n`, `Hz^{n+1} = Hz^n − (ε/μ) A E'^{n+½} +
//! a_M M((n+½) dt)` with `a_M = −dt/(μ V)` (magnetic currents act at t^{n+½}).
//! Substituting `Hz^{n+1} = Ez^{n+½}` and `E'^{n+½} = −(μ/ε) H^n` turns the TEz step
//! into the TMz step exactly when `a_M M((n+½) dt) = a_J J(n dt)` for every n, i.e.
//! ```text
//! J(t) = (ε/μ) M(t + dt/2)        (equivalently M(t) = (μ/ε) J(t − dt/2)).
//! ```
//! Both start from zero fields, so after k steps `Hz^k = Ez^{k−½}` and
//! `E'^{k−½} = −(μ/ε) H^{k−1}`: the TEz state after k steps is the TMz state after
//! k steps (Hz) and k − 1 steps (E'), the step E runs first in the leapfrog.
//! With M a Ricker wavelet of delay t0, J is a Ricker of delay t0 − dt/2 and amplitude
//! ε/μ, which a scene expresses when dt is fixed (`time.dt`).

use sph_op::kernel::KernelKind;
use sph_op::maxwell::{assemble_curl, CurlOperators, Medium};
use sph_op::operator::SparseMatrix;
use sph_op::particles::{Arrangement, Layout, Polarization};
use sph_op::scene::parse_scene;
use sph_op::simulation::Simulation;
use sph_op::source::TimeProfile;
use sph_op::units::{C0, EPS0, MU0};
use std::path::Path;

/// Entry-wise `got == scale · want`, same sparsity, to a few ulps.
fn assert_scaled_equal(got: &SparseMatrix, want: &SparseMatrix, scale: f64, what: &str) {
    assert_eq!(got.shape(), want.shape(), "{what}: shape");
    assert_eq!(
        got.indptr().raw_storage(),
        want.indptr().raw_storage(),
        "{what}: row pointers"
    );
    assert_eq!(got.indices(), want.indices(), "{what}: column indices");
    assert!(got.nnz() > 0, "{what}: empty");
    let mut worst = 0.0_f64;
    for (a, b) in got.data().iter().zip(want.data()) {
        let expect = scale * b;
        assert!(expect != 0.0, "{what}: stored zero");
        worst = worst.max((a - expect).abs() / expect.abs());
    }
    println!(
        "{what}: {} entries, worst relative deviation {worst:.2e}",
        got.nnz()
    );
    // The two sides are g·(1/μ) and (ε/μ)·(g·(1/ε)): three roundings each.
    assert!(
        worst <= 4.0 * f64::EPSILON,
        "{what}: entries differ by {worst:e} relative"
    );
}

fn operators(
    pol: Polarization,
    layout: Layout,
    kernel: KernelKind,
    b: f64,
    m: Medium,
) -> CurlOperators {
    let arr = Arrangement::lattice(layout, pol, &[12, 9], 0.1, &[-0.3, 0.2]).expect("lattice");
    let k = kernel.kernel();
    assemble_curl(&arr, k.as_ref(), b * 0.1, m, 0.0).0
}

fn check_operator_duality(layout: Layout, kernel: KernelKind, b_over_dx: f64) {
    // A medium with ε/μ far from 1 in SI units and not a power of two.
    let m = Medium {
        eps: 2.5 * EPS0,
        mu: 1.3 * MU0,
    };
    let tm = operators(Polarization::TMz, layout, kernel, b_over_dx, m);
    let te = operators(Polarization::TEz, layout, kernel, b_over_dx, m);
    let name = format!("{} {} b = {b_over_dx} dx", layout.name(), kernel.name());
    assert_scaled_equal(
        &te.c_he,
        &tm.c_eh,
        -m.eps / m.mu,
        &format!("{name}: TEz C_HE vs −(ε/μ) TMz C_EH"),
    );
    assert_scaled_equal(
        &te.c_eh,
        &tm.c_he,
        -m.mu / m.eps,
        &format!("{name}: TEz C_EH vs −(μ/ε) TMz C_HE"),
    );
}

#[test]
fn tez_operators_are_dual_to_tmz_on_yee() {
    check_operator_duality(Layout::Yee, KernelKind::Cubic, 0.2882);
    check_operator_duality(Layout::Yee, KernelKind::Cubic, 1.3);
    check_operator_duality(Layout::Yee, KernelKind::Gaussian { sigma: 4.0 }, 0.6);
}

#[test]
fn tez_operators_are_dual_to_tmz_on_collocated() {
    check_operator_duality(Layout::Collocated, KernelKind::Cubic, 0.453);
    check_operator_duality(Layout::Collocated, KernelKind::Gaussian { sigma: 4.0 }, 0.7);
}

const EPS_R: f64 = 2.5;
const MU_R: f64 = 1.3;

/// Particle spacing (m) of the runs.
const DX: f64 = 0.05;
/// Steps of the runs: long enough for the wave to cross the 3 m × 2.4 m domain and
/// reflect several times.
const STEPS: usize = 600;

/// Speed of light in the medium.
fn c() -> f64 {
    C0 / (EPS_R * MU_R).sqrt()
}

/// The fixed time step, half the 1-D Yee limit (below dt_max ≈ Δx/(c√2)).
fn fixed_dt() -> f64 {
    0.5 * DX / c()
}

/// Ricker peak frequency: 10 particles per wavelength.
fn frequency() -> f64 {
    c() / (10.0 * DX)
}

/// A yee scene with a Ricker current of the given delay and amplitude on `component`.
fn scene(pol: &str, component: &str, delay: f64, amplitude: f64, b: &str) -> Simulation {
    let (dx, dt, steps, f) = (DX, fixed_dt(), STEPS, frequency());
    let text = format!(
        r#"
[domain]
polarization = "{pol}"
layout = "yee"
size = [3.0, 2.4]
dx = {dx}
[kernel]
b = {b}
[medium]
eps_r = {EPS_R}
mu_r = {MU_R}
[time]
dt = {dt:e}
steps = {steps}
[[source]]
component = "{component}"
type = "current"
position = [1.3, 1.1]
profile = {{ kind = "ricker", frequency = {f:e}, delay = {delay:e}, amplitude = {amplitude:e} }}
"#
    );
    let scene = parse_scene(&text, "<test>", Path::new(".")).expect("scene parses");
    Simulation::new(scene).expect("simulation builds")
}

fn check_run_duality(b: &str) {
    let (dt, steps, f) = (fixed_dt(), STEPS, frequency());
    let t0 = 2.0 / f;
    let eps_over_mu = (EPS_R * EPS0) / (MU_R * MU0);
    let mut te = scene("tez", "Hz", t0, 1.0, b);
    let mut tm = scene("tmz", "Ez", t0 - 0.5 * dt, eps_over_mu, b);
    // The drives switch off at their active_until; no stage time may lie within
    // rounding of it, or one run could apply one more source step than the other.
    let until = TimeProfile::Ricker {
        frequency: f,
        delay: Some(t0),
        amplitude: 1.0,
    }
    .active_until();
    for n in 0..steps {
        let gap = ((n as f64 + 0.5) * dt - until).abs();
        assert!(gap > 1e-6 * dt, "stage time {n} at the switch-off");
    }
    assert_eq!(te.stepper.dt(), tm.stepper.dt());
    let mu_over_eps = 1.0 / eps_over_mu;
    let (mut worst_hz, mut worst_e, mut scale_ez, mut scale_h) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut h_prev = tm.stepper.h().to_vec();
    for _ in 0..steps {
        te.stepper.step().expect("TEz step");
        tm.stepper.step().expect("TMz step");
        // Hz^k vs Ez^{k−½}.
        for (hz, ez) in te.stepper.h().iter().zip(tm.stepper.e()) {
            worst_hz = worst_hz.max((hz - ez).abs());
            scale_ez = scale_ez.max(ez.abs());
        }
        // E'^{k−½} vs −(μ/ε) H^{k−1}.
        for (e, h) in te.stepper.e().iter().zip(&h_prev) {
            worst_e = worst_e.max((e + mu_over_eps * h).abs());
            scale_h = scale_h.max((mu_over_eps * h).abs());
        }
        h_prev.copy_from_slice(tm.stepper.h());
    }
    let (rel_hz, rel_e) = (worst_hz / scale_ez, worst_e / scale_h);
    println!("b = {b}: {steps} steps, max |Hz − Ez| / max |Ez| = {rel_hz:.2e}, max |E' + (μ/ε) H| / max |(μ/ε) H| = {rel_e:.2e}");
    assert!(scale_ez > 0.0 && scale_h > 0.0, "no field");
    // Rounding: each step adds a few ulps of relative difference per entry (the
    // operators agree to 4 ε, the source time arguments to an ulp); the leapfrog
    // neither amplifies nor damps it, so it grows at most linearly.
    let tol = 16.0 * f64::EPSILON * steps as f64;
    assert!(
        rel_hz <= tol,
        "Hz and Ez histories differ: {rel_hz:e} > {tol:e}"
    );
    assert!(
        rel_e <= tol,
        "E' and −(μ/ε)H histories differ: {rel_e:e} > {tol:e}"
    );
}

#[test]
fn tez_run_with_magnetic_current_is_dual_of_tmz_run_nearest_neighbour() {
    check_run_duality("\"auto\"");
}

#[test]
fn tez_run_with_magnetic_current_is_dual_of_tmz_run_wide_kernel() {
    check_run_duality("1.3");
}
