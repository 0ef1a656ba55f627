//! The 3-D polarization (Ex, Ey, Ez, Hx, Hy, Hz): resonances of a PEC cavity from a
//! probe spectrum against the analytic and the discrete (Yee) values, of the cavity
//! filled with a dielectric or magnetic `box` and loaded with a dielectric slab against
//! their exact values, subpixel averages of a cut cube and PEC solids, and the errors a
//! 3-D scene gets for 2-D keys and shapes, a slice outside the box and a size that does
//! not fit.

#[path = "common/python_modules.rs"]
mod python_modules;
use python_modules::python_can_import_or_fail;
use sph_op::analysis::resonances;
use sph_op::materials::MaterialMap;
use sph_op::maxwell::ComponentBlock;
use sph_op::particles::{Arrangement, Component, Layout, Polarization};
use sph_op::scene::{parse_scene, ObjectSpec};
use sph_op::simulation::{Model, Simulation};
use sph_op::units::C0;
use sph_op::Error;
use std::f64::consts::PI;
use std::path::Path;

/// Cavity sides (m): a × b × d.
const SIDES: [f64; 3] = [1.0, 0.8, 0.6];

/// The modes (m, n, p) of the five lowest resonances of the `SIDES` cavity (TE111
/// and TM111 share one frequency): f = c/2 √((m/a)² + (n/b)² + (p/d)²).
const LOWEST: [[usize; 3]; 5] = [[1, 1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1], [2, 1, 0]];

fn analytic(m: [usize; 3]) -> f64 {
    0.5 * C0
        * (0..3)
            .map(|a| (m[a] as f64 / SIDES[a]).powi(2))
            .sum::<f64>()
            .sqrt()
}

/// The same mode of the Yee cavity with spacing `dx` and step `dt`:
/// `sin(π f dt)/(c dt) = √(Σ_a sin²(k_a Δx/2))/Δx`, k_a = m_a π/L_a (Taflove &
/// Hagness, 3rd ed., §4.6, on the standing-wave modes of the PEC box).
fn yee(m: [usize; 3], dx: f64, dt: f64) -> f64 {
    let s: f64 = (0..3)
        .map(|a| (m[a] as f64 * PI / SIDES[a] * dx / 2.0).sin().powi(2))
        .sum();
    (C0 * dt / dx * s.sqrt()).asin() / (PI * dt)
}

/// A PEC box of `SIDES` at spacing `dx`, driven by three modulated-Gaussian current
/// elements (Ex, Ey, Ez at generic points, so every low mode is excited), probed on
/// all six components at a generic point; returns the probe sum sampled every
/// `every` steps after the sources are off, the sample spacing and dt.
fn cavity_record(dx: f64, every: usize, record: f64) -> (Vec<f64>, f64, f64) {
    cavity_record_with(&CavityRun {
        dx,
        every,
        record,
        ..CavityRun::default()
    })
}

/// A run of the `SIDES` cavity of [`cavity_record`] with objects in it.
struct CavityRun<'a> {
    /// Spacing (m).
    dx: f64,
    /// Steps per sample.
    every: usize,
    /// Recorded time after the sources are off (s, before `slow`).
    record: f64,
    /// `[[object]]` tables.
    objects: &'a str,
    /// Time scale: the source frequency is divided by it, its width, the quiet time
    /// and the record are multiplied by it (with dt × slow too, every sample sees the
    /// same source values as at slow = 1).
    slow: f64,
    /// Fixed time step (s), or 0.99 dt_max.
    dt: Option<f64>,
    /// Carrier of the modulated Gaussians (Hz, before `slow`).
    frequency: f64,
    /// Record the E probes only (else E + η0 H).
    electric_only: bool,
}

impl Default for CavityRun<'_> {
    fn default() -> Self {
        CavityRun {
            dx: 0.05,
            every: 4,
            record: 100e-9,
            objects: "",
            slow: 1.0,
            dt: None,
            frequency: 3.0e8,
            electric_only: false,
        }
    }
}

/// [`cavity_record`] of `run`.
fn cavity_record_with(run: &CavityRun) -> (Vec<f64>, f64, f64) {
    let (dx, every, slow) = (run.dx, run.every, run.slow);
    let profile = format!(
        "profile = {{ kind = \"modulated_gaussian\", frequency = {:e}, width = {:e} }}",
        run.frequency / slow,
        4e-9 * slow
    );
    let scene = format!(
        r#"
name = "cavity"
[domain]
polarization = "3d"
size = [{a}, {b}, {d}]
dx = {dx}
[kernel]
b = "auto"
[boundary]
x = "pec"
y = "pec"
z = "pec"
[time]
steps = 1
{dt}
[[source]]
component = "Ex"
type = "current"
position = [0.31, 0.27, 0.19]
{profile}
[[source]]
component = "Ey"
type = "current"
position = [0.63, 0.21, 0.41]
{profile}
[[source]]
component = "Ez"
type = "current"
position = [0.22, 0.58, 0.33]
{profile}
{probes}
{objects}
"#,
        dt = run.dt.map_or(String::new(), |dt| format!("dt = {dt:e}")),
        objects = run.objects,
        a = SIDES[0],
        b = SIDES[1],
        d = SIDES[2],
        probes = ["Ex", "Ey", "Ez", "Hx", "Hy", "Hz"][..if run.electric_only { 3 } else { 6 }]
            .iter()
            .map(|c| format!("[[probe]]\ncomponent = \"{c}\"\nposition = [0.71, 0.47, 0.23]\n"))
            .collect::<String>()
    );
    let scene = parse_scene(&scene, "<cavity>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("cavity builds");
    let dt = sim.stepper.dt();
    let source_off = 40e-9 * slow;
    let quiet = (source_off / dt).ceil() as usize;
    let samples = (run.record * slow / (dt * every as f64)).ceil() as usize;
    let mut y = Vec::with_capacity(samples);
    for n in 0..quiet + samples * every {
        sim.stepper.step().expect("stable cavity");
        if n >= quiet && (n - quiet).is_multiple_of(every) {
            let (e, h) = (sim.stepper.e(), sim.stepper.h());
            // E in V/m and H·η0 in V/m: comparable weights.
            let v: f64 = sim
                .probes
                .iter()
                .map(|p| {
                    let s = if p.component.is_electric() {
                        1.0
                    } else {
                        376.73
                    };
                    s * p.read(e, h)
                })
                .sum();
            y.push(v);
        }
    }
    (y, dt * every as f64, dt)
}

/// The measured frequencies nearest to each of the five lowest analytic ones, with
/// their relative errors against the analytic and the discrete Yee values.
fn lowest_five(dx: f64) -> Vec<(f64, f64, f64)> {
    let (y, ts, dt) = cavity_record(dx, 4, 100e-9);
    let modes = resonances(&y, ts, 60, 1e-10).expect("modes");
    LOWEST
        .iter()
        .map(|&m| {
            let fa = analytic(m);
            let found = nearest_mode(&modes, fa);
            let fy = yee(m, dx, dt);
            (found, (found - fa) / fa, (found - fy) / fy)
        })
        .collect()
}

/// The frequency of the mode nearest to `f` among those of `modes` with at least 1e-4
/// of the largest amplitude.
fn nearest_mode(modes: &[sph_op::analysis::Resonance], f: f64) -> f64 {
    let top = modes.iter().map(|m| m.amplitude).fold(0.0, f64::max);
    modes
        .iter()
        .filter(|r| r.amplitude > 1e-4 * top)
        .min_by(|p, q| (p.frequency - f).abs().total_cmp(&(q.frequency - f).abs()))
        .expect("a mode")
        .frequency
}

#[test]
fn pec_cavity_resonances_match_the_yee_cavity_and_converge_at_second_order() {
    let (h_coarse, h_fine) = (0.05, 0.04);
    let coarse = lowest_five(h_coarse);
    let fine = lowest_five(h_fine);
    for (k, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        let order = (c.1.abs() / f.1.abs()).ln() / (h_coarse / h_fine).ln();
        let ppw = C0 / analytic(LOWEST[k]) / h_fine;
        println!(
            "mode {:?}: f = {:.6e} Hz (analytic {:.6e}); rel. error Δx = 0.05: {:+.3e}, \
             Δx = 0.04 ({ppw:.1} ppw): {:+.3e} (order {order:.2}); against the discrete Yee \
             cavity {:+.1e} / {:+.1e}",
            LOWEST[k],
            f.0,
            analytic(LOWEST[k]),
            c.1,
            f.1,
            c.2,
            f.2
        );
        // The frequencies are those of the discrete operator (the probe spectrum
        // measures the scheme, not the estimator) ...
        assert!(c.2.abs() < 1e-6 && f.2.abs() < 1e-6, "{c:?} {f:?}");
        // ... which approach the analytic ones at second order, and are within 0.1 % at
        // Δx = 0.04 m (21.2 particles per wavelength for mode 210 to 31.2 for 110).
        assert!(order > 1.8, "mode {:?}: order {order}", LOWEST[k]);
        assert!(
            f.1.abs() < 1e-3,
            "mode {:?}: {:+e} at Δx = 0.04",
            LOWEST[k],
            f.1
        );
    }
}

/// The lowest resonances of the `SIDES` cavity at Δx = 0.05 m with `objects` in it,
/// stepped at `slow` × a fixed dt (and the sources `slow` times slower), from the E
/// probes: the frequencies nearest to the discrete Yee ones of [`LOWEST`] divided by
/// `slow`.
fn lowest_five_filled(objects: &str, slow: f64) -> Vec<f64> {
    let dx = 0.05;
    // Below dt_max of the Yee box, which is at least Δx/(c√3).
    let dt = 0.95 * dx / (C0 * 3f64.sqrt());
    let (y, ts, _) = cavity_record_with(&CavityRun {
        dx,
        objects,
        slow,
        dt: Some(slow * dt),
        electric_only: true,
        ..CavityRun::default()
    });
    let modes = resonances(&y, ts, 60, 1e-10).expect("modes");
    LOWEST
        .iter()
        .map(|&m| nearest_mode(&modes, yee(m, dx, dt) / slow))
        .collect()
}

/// A cavity filled with ε_r (μ_r) rings at the vacuum frequencies over n = √(ε_r μ_r),
/// exactly on the discrete level: with the box `box` larger than the domain every
/// cell is uniform, C_EH ← C_EH/ε_r, C_HE ← C_HE/μ_r, and with dt' = n dt and the
/// sources n times slower, E' = a E and H' = (a n/μ_r) H solve the filled leapfrog
/// sample by sample (the amplification factors per step are the vacuum ones), so the
/// E probe record is the vacuum one times a constant and every frequency is the vacuum
/// one over n up to rounding. (With the same dt it would be `sin(π f' dt) =
/// sin(π f dt)/n` instead, not f/n.)
#[test]
fn a_uniformly_filled_cavity_rings_at_the_vacuum_frequencies_over_the_index() {
    let vacuum = lowest_five_filled("", 1.0);
    for (eps, mu) in [(4.0f64, 1.0f64), (1.0, 2.25)] {
        let n = (eps * mu).sqrt();
        let objects = format!(
            "[[object]]\nshape = \"box\"\ncenter = [0.5, 0.4, 0.3]\nsize = [2.0, 2.0, 2.0]\n\
             eps_r = {eps:?}\nmu_r = {mu:?}\n"
        );
        let filled = lowest_five_filled(&objects, n);
        for (k, (f, v)) in filled.iter().zip(&vacuum).enumerate() {
            let rel = (f * n - v) / v;
            println!(
                "filled ε_r = {eps}, μ_r = {mu}: mode {:?} f = {f:.9e} Hz, n f / f_vacuum − 1 = \
                 {rel:+.2e}",
                LOWEST[k]
            );
            assert!(rel.abs() < 1e-12, "mode {:?}: {rel:e}", LOWEST[k]);
        }
    }
}

/// Relative permittivity and thickness (m, along x from the x = 0 wall) of the slab in
/// the `SIDES` cavity of [`slab_loaded_cavity_converges_to_the_exact_lse_lsm_modes`].
const SLAB: (f64, f64) = (4.0, 0.4);

/// `cos(βL)` and `sin(βL)/β` as functions of β² (cosh, sinh/α for β² = −α² < 0: the
/// field is evanescent in that layer).
fn cos_sinc(beta2: f64, len: f64) -> (f64, f64) {
    if beta2 > 0.0 {
        let b = beta2.sqrt();
        ((b * len).cos(), (b * len).sin() / b)
    } else if beta2 < 0.0 {
        let a = (-beta2).sqrt();
        ((a * len).cosh(), (a * len).sinh() / a)
    } else {
        (1.0, len)
    }
}

/// Characteristic function of the modes of the PEC box `SIDES` with the slab ε_r over
/// 0 ≤ x ≤ t (vacuum over t ≤ x ≤ a), for the transverse wavenumber
/// k_c² = (nπ/b)² + (pπ/d)² and β_1² = ε_r k0² − k_c², β_2² = k0² − k_c². By the
/// transverse resonance along x (Harrington, *Time-Harmonic Electromagnetic Fields*,
/// §4.7; Collin, *Field Theory of Guided Waves*, §6.4), two shorted line sections meet
/// at x = t: `Z_1 tan(β_1 t) + Z_2 tan(β_2 (a − t)) = 0` with Z = ωμ/β for the modes
/// TE to x (LSE, Ex = 0; (n, p) ≠ (0, 0)) and Z = β/(ωε) for TM to x (LSM, Hx = 0;
/// n, p ≥ 1). Multiplied by cos·cos so that it has no poles:
/// ```text
/// LSE: S_1 C_2 + C_1 S_2 = 0,   LSM: (β_1²/ε_r) S_1 C_2 + β_2² C_1 S_2 = 0,
/// ```
/// C_i = cos(β_i L_i), S_i = sin(β_i L_i)/β_i (L_1 = t, L_2 = a − t). At ε_r = 1 these
/// are sin(βa)/β and β sin(βa): the empty box.
fn slab_characteristic(lsm: bool, k0: f64, kc2: f64) -> f64 {
    let (eps, t) = SLAB;
    let (b1, b2) = (eps * k0 * k0 - kc2, k0 * k0 - kc2);
    let (c1, s1) = cos_sinc(b1, t);
    let (c2, s2) = cos_sinc(b2, SIDES[0] - t);
    if lsm {
        b1 / eps * s1 * c2 + b2 * c1 * s2
    } else {
        s1 * c2 + c1 * s2
    }
}

/// The exact resonances (Hz) below `f_max` of the slab-loaded cavity, ascending: the
/// roots of [`slab_characteristic`] in k0 for n, p ≤ 3, bracketed on a grid of 20 000
/// points and bisected to machine precision.
fn slab_modes(f_max: f64) -> Vec<f64> {
    let k_max = 2.0 * PI * f_max / C0;
    let mut found = Vec::new();
    for n in 0..=3usize {
        for p in 0..=3usize {
            let kc2 = (n as f64 * PI / SIDES[1]).powi(2) + (p as f64 * PI / SIDES[2]).powi(2);
            for lsm in [false, true] {
                // LSE needs (n, p) ≠ (0, 0), LSM n, p ≥ 1.
                let exists = if lsm { n > 0 && p > 0 } else { n + p > 0 };
                if !exists {
                    continue;
                }
                let g = |k: f64| slab_characteristic(lsm, k, kc2);
                let grid = 20_000;
                let k_at = |i: usize| k_max * (i as f64 + 0.5) / grid as f64;
                for i in 0..grid - 1 {
                    let (mut lo, mut hi) = (k_at(i), k_at(i + 1));
                    if g(lo) * g(hi) > 0.0 {
                        continue;
                    }
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if mid <= lo || mid >= hi {
                            break;
                        }
                        if g(lo) * g(mid) <= 0.0 {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    found.push(0.5 * (lo + hi) * C0 / (2.0 * PI));
                }
            }
        }
    }
    found.sort_by(f64::total_cmp);
    found
}

/// The cavity of [`SIDES`] with a dielectric slab (ε_r = 4, 0 ≤ x ≤ 0.4 m, the whole
/// cross-section; a `box` reaching past the walls) against the exact LSE/LSM
/// resonances of [`slab_modes`]: the interface x = 0.4 m lies on the Ey, Ez (and Hx)
/// layer of both lattices, whose cells it halves (they get the arithmetic mean
/// ⟨ε⟩ = 2.5: E tangential), while the Ex cells lie on one side. The five lowest
/// modes converge to the exact ones at second order (measured 1.99–2.02; errors at
/// Δx = 0.04 m from −5.1e-4 to −2.19e-3).
#[test]
fn slab_loaded_cavity_converges_to_the_exact_lse_lsm_modes() {
    let exact = slab_modes(2.5e8);
    assert!(exact.len() >= 5, "{exact:?}");
    let objects = format!(
        "[[object]]\nshape = \"box\"\ncenter = [{cx}, 0.4, 0.3]\nsize = [{sx}, 2.0, 2.0]\n\
         eps_r = {eps:?}\n",
        eps = SLAB.0,
        cx = (SLAB.1 - 1.0) / 2.0,
        sx = SLAB.1 + 1.0
    );
    let errors = |dx: f64| -> Vec<f64> {
        let (y, ts, _) = cavity_record_with(&CavityRun {
            dx,
            objects: &objects,
            frequency: 2.0e8,
            ..CavityRun::default()
        });
        let modes = resonances(&y, ts, 60, 1e-10).expect("modes");
        exact[..5]
            .iter()
            .map(|&f| (nearest_mode(&modes, f) - f) / f)
            .collect()
    };
    let (h_coarse, h_fine) = (0.05, 0.04);
    let (coarse, fine) = (errors(h_coarse), errors(h_fine));
    for k in 0..5 {
        let order = (coarse[k].abs() / fine[k].abs()).ln() / (h_coarse / h_fine).ln();
        println!(
            "slab-loaded cavity mode {k}: exact {:.6e} Hz; rel. error Δx = 0.05: {:+.3e}, \
             Δx = 0.04: {:+.3e} (order {order:.2})",
            exact[k], coarse[k], fine[k]
        );
        assert!(fine[k].abs() < 3e-3, "mode {k}: {:+e}", fine[k]);
        assert!(order > 1.8, "mode {k}: order {order}");
    }
}

/// A small valid 3-D scene with `extra` TOML appended (tables after the basic ones).
fn scene_3d(domain_extra: &str, extra: &str) -> String {
    format!(
        r#"
name = "bad3d"
[domain]
polarization = "3d"
size = [1.0, 1.0, 1.0]
dx = 0.1
{domain_extra}
[time]
steps = 2
{extra}
"#
    )
}

fn error_of(text: &str) -> Error {
    match parse_scene(text, "<test>", Path::new(".")).and_then(Simulation::new) {
        Ok(_) => panic!("scene was accepted:\n{text}"),
        Err(e) => e,
    }
}

fn assert_names(e: &Error, key: &str, words: &str) {
    let msg = e.to_string();
    assert!(
        msg.contains(key) && msg.contains(words),
        "error does not name `{key}` with `{words}`: {msg}"
    );
    assert!(!msg.contains('\n'), "not one line: {msg}");
}

#[test]
fn two_d_keys_on_a_3d_scene_are_refused() {
    let e = error_of(&scene_3d("", "").replace("[1.0, 1.0, 1.0]", "[1.0, 1.0]"));
    assert_names(&e, "domain.size", "expected 3 lengths");
    let e = error_of(&scene_3d("layout = \"collocated\"", ""));
    assert_names(&e, "domain.layout", "not available in 3-D");
    let e = error_of(&scene_3d(
        "",
        "[[source]]\ncomponent = \"Ez\"\ntype = \"current\"\nposition = [0.5, 0.5]\n\
         profile = { kind = \"ricker\", frequency = 3e8 }",
    ));
    assert_names(&e, "source[0].position", "expected 3 coordinates");
    let e = error_of(&scene_3d(
        "",
        "[[source]]\ncomponent = \"Ez\"\ntype = \"current\"\nposition = [0.5, 0.5, 0.5]\n\
         profile = { kind = \"ricker\", frequency = 3e8 }\n[reference]\nkind = \"line_current\"",
    ));
    assert_names(&e, "reference.kind", "2-D scene");
}

/// The plane shapes on a 3-D scene: refused naming `object[k].shape`, with the 3-D
/// shape to use.
#[test]
fn plane_shapes_on_a_3d_scene_are_refused() {
    for (shape, keys, instead) in [
        ("circle", "center = [0.5, 0.5]\nradius = 0.2", "sphere"),
        ("rectangle", "center = [0.5, 0.5]\nsize = [0.2, 0.2]", "box"),
        (
            "polygon",
            "vertices = [[0.1, 0.1], [0.5, 0.1], [0.3, 0.4]]",
            "box",
        ),
    ] {
        let e = error_of(&scene_3d(
            "",
            &format!(
                "[[object]]\nshape = \"box\"\ncenter = [0.5, 0.5, 0.5]\nsize = [0.2, 0.2, 0.2]\n\
                 [[object]]\nshape = \"{shape}\"\n{keys}\neps_r = 2.0"
            ),
        ));
        assert_names(
            &e,
            "object[1].shape",
            "is a 2-D shape and this is a 3-D scene",
        );
        assert!(e.to_string().contains(instead), "{e}");
    }
}

/// The 3-D shapes on a 2-D (and a 1-D) scene: refused naming `object[k].shape`, with
/// the plane shape to use.
#[test]
fn solid_shapes_on_a_2d_scene_are_refused() {
    for (pol, size) in [("tmz", "[1.0, 1.0]"), ("1d", "[1.0]")] {
        for (shape, keys, instead) in [
            ("sphere", "center = [0.5, 0.5, 0.5]\nradius = 0.2", "circle"),
            (
                "box",
                "center = [0.5, 0.5, 0.5]\nsize = [0.2, 0.2, 0.2]",
                "rectangle",
            ),
        ] {
            let e = error_of(&format!(
                "name = \"bad\"\n[domain]\npolarization = \"{pol}\"\nsize = {size}\n\
                 dx = 0.1\n[time]\nsteps = 2\n[[object]]\nshape = \"{shape}\"\n{keys}\n\
                 eps_r = 2.0"
            ));
            assert_names(&e, "object[0].shape", "is a 3-D shape and this is a");
            let instead = if pol == "1d" { "rectangle" } else { instead };
            assert!(e.to_string().contains(instead), "{e}");
        }
    }
}

#[test]
fn three_d_keys_on_a_2d_scene_are_refused() {
    let two_d = |extra: &str| {
        format!(
            "name = \"bad2d\"\n[domain]\npolarization = \"tmz\"\nsize = [1.0, 1.0]\ndx = 0.1\n\
             [time]\nsteps = 2\n{extra}"
        )
    };
    let e = error_of(&two_d("").replace("[1.0, 1.0]", "[1.0, 1.0, 1.0]"));
    assert_names(&e, "domain.size", "expected 2 lengths");
    let e = error_of(&two_d("[boundary]\nz = \"pec\""));
    assert_names(&e, "boundary.z", "no z axis");
    let e = error_of(&two_d(
        "[[probe]]\ncomponent = \"Ex\"\nposition = [0.5, 0.5, 0.5]",
    ));
    assert_names(&e, "probe[0].component", "not part of polarization `tmz`");
    let e = error_of(&two_d("[output]\nslice = { axis = \"z\", position = 0.5 }"));
    assert_names(&e, "output.slice.axis", "not an axis");
}

#[test]
fn a_slice_outside_the_box_is_refused() {
    let e = error_of(&scene_3d(
        "",
        "[output]\nslice = { axis = \"z\", position = 1.5 }",
    ));
    assert_names(&e, "output.slice.position", "outside the domain");
    let e = error_of(&scene_3d(
        "",
        "[output]\nslice = { axis = \"w\", position = 0.5 }",
    ));
    assert_names(&e, "output.slice.axis", "not an axis");
}

#[test]
fn a_3d_size_above_the_memory_limit_is_refused_before_allocating() {
    // 294³ cells at 0.0034 m (153 M unknowns) against a 2 GB limit.
    sph_op::memory::set_memory_limit(2_000_000_000);
    let text = scene_3d("", "").replace("dx = 0.1", "dx = 0.0034");
    let e = error_of(&text);
    sph_op::memory::set_memory_limit(0);
    let msg = e.to_string();
    assert!(msg.contains("domain.dx") && msg.contains("GB"), "{msg}");
}

/// The Ricker peak frequency of the dipole scenes: λ = 2 m.
const F_DIPOLE: f64 = 149_896_229.0;

/// A Ricker current element on Ez (on the Ez particle next to the centre of a cube of
/// side `side`, z = side/2 + Δx/2) at `ppw` particles per wavelength of the peak,
/// stepped for `duration` seconds with the `extra` TOML tables (a `[boundary]`, say),
/// then compared with the exact Hertzian dipole on all of E over
/// `min_radius = λ/2 ≤ r ≤ max_radius`: the error report.
fn dipole_run(
    side: f64,
    ppw: f64,
    duration: f64,
    max_radius: Option<f64>,
    extra: &str,
) -> sph_op::metrics::ErrorReport {
    let dx = C0 / F_DIPOLE / ppw;
    let c = side / 2.0;
    let scene = format!(
        r#"
name = "dipole"
[domain]
polarization = "3d"
size = [{side}, {side}, {side}]
dx = {dx}
{extra}
[time]
duration = {duration:e}
[[source]]
component = "Ez"
type = "current"
position = [{c}, {c}, {z}]
profile = {{ kind = "ricker", frequency = {F_DIPOLE} }}
[reference]
kind = "dipole"
min_radius = 1.0
{max}
"#,
        z = c + dx / 2.0,
        max = max_radius.map_or(String::new(), |r| format!("max_radius = {r}"))
    );
    let scene = parse_scene(&scene, "<dipole>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("dipole builds");
    for _ in 0..sim.steps {
        sim.stepper.step().expect("stable");
    }
    let (err, name) = sim.error_now().expect("particles to compare");
    assert_eq!(name, "E");
    err
}

/// rel. L2 of E (r ≥ λ/2) in a 6 m cube (3 λ) at 17 ns, when the pulse peak is 1.35 m
/// out and its leading tail has not reached the walls, at `ppw`.
fn dipole_error(ppw: f64) -> f64 {
    dipole_run(6.0, ppw, 17e-9, None, "").rel_l2
}

#[test]
fn hertzian_dipole_converges_at_second_order() {
    let (coarse, fine) = (dipole_error(8.0), dipole_error(16.0));
    let order = (coarse / fine).log2();
    println!("dipole rel. L2 of E: 8 ppw {coarse:.4e}, 16 ppw {fine:.4e}, order {order:.2}");
    assert!(order >= 1.8, "order {order}");
    assert!(fine < 0.1, "16 ppw error {fine}");
}

fn sph_op() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_sph-op"))
}

/// `sph-op step` on a 3-D scene with `output.slice` (and without: the mid plane is
/// drawn), then `sph-op plot` and `sph-op resonances` on its folder; bad arguments give
/// one error line and exit 2.
#[test]
fn slice_plot_and_resonances_from_the_command_line() {
    let dir = std::env::temp_dir().join(format!("sph_op_three_d_cli_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("s.toml");
    std::fs::write(
        &scene,
        r#"
name = "s"
[domain]
polarization = "3d"
size = [1.0, 1.0, 1.0]
dx = 0.05
[time]
steps = 120
[[source]]
component = "Ez"
type = "current"
position = [0.5, 0.5, 0.525]
profile = { kind = "ricker", frequency = 6e8 }
[[probe]]
component = "Ez"
position = [0.7, 0.6, 0.525]
[output]
components = ["Ez"]
slice = { axis = "z", position = 0.5 }
format = ["npy", "vtk"]
"#,
    )
    .unwrap();
    let out = dir.join("run");
    let st = sph_op()
        .args(["step", "-q"])
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    // The slice holds the one Ez layer nearest to z = 0.5 (Ez sits at (k + ½) Δx):
    // 21 × 21 particles, all at z = 0.475.
    let (shape, xyz) = sph_op::io::read_npy_f64(&out.join("coords_Ez.npy")).unwrap();
    assert_eq!(shape, vec![441, 3]);
    assert!(xyz.chunks(3).all(|p| (p[2] - 0.475).abs() < 1e-12));
    let (s, _) = sph_op::io::read_npy_f64(&out.join("snapshots/Ez_000120.npy")).unwrap();
    assert_eq!(s, vec![441]);
    // The run leaves a map of the slice and the probe trace.
    for (png, size) in [
        ("plots/Ez.png", [900, 900]),
        ("plots/probes.png", [1000, 600]),
    ] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{png}");
        let be = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
        assert_eq!([be(16), be(20)], size, "{png}");
    }
    // The VTK slice holds the same 441 particles and values as the .npy one.
    if python_can_import_or_fail(
        "meshio, numpy",
        "the VTK read-back",
        "SPH_OP_REQUIRE_MESHIO",
    ) {
        let script = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/python/check_vtk_snapshots.py"
        );
        let o = std::process::Command::new("python3")
            .arg(script)
            .arg(&out)
            .output()
            .unwrap();
        let report = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{report}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_str(report.trim()).unwrap();
        assert_eq!(v["groups"]["Ez"]["steps"], serde_json::json!([120]), "{v}");
        assert_eq!(v["files"], 1, "{v}");
    }
    // Without `output.slice` the run draws the mid plane z = 0.5: the same layer of
    // 21 × 21 particles, so the same picture as the slice's.
    let whole = dir.join("whole.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(
        &whole,
        text.replace("slice = { axis = \"z\", position = 0.5 }\n", ""),
    )
    .unwrap();
    let out_whole = dir.join("run_whole");
    let st = sph_op()
        .args(["step", "-q"])
        .arg(&whole)
        .arg("-o")
        .arg(&out_whole)
        .status()
        .unwrap();
    assert!(st.success());
    let (shape, _) = sph_op::io::read_npy_f64(&out_whole.join("coords_Ez.npy")).unwrap();
    assert_eq!(
        shape,
        vec![21 * 21 * 20, 3],
        "every Ez particle in the snapshot"
    );
    assert_eq!(
        std::fs::read(out_whole.join("plots/Ez.png")).unwrap(),
        std::fs::read(out.join("plots/Ez.png")).unwrap(),
        "the mid-plane picture equals the slice's"
    );
    let png = dir.join("ez.png");
    let o = sph_op()
        .arg("plot")
        .arg(&out)
        .args(["--component", "Ez", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let o = sph_op()
        .arg("plot")
        .arg(&out)
        .args(["--component", "Hx"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--component") && err.trim().lines().count() == 1,
        "{err}"
    );
    // The probe header quotes its comma-holding default name; resonances reads it.
    let probes = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    assert!(probes.starts_with("step,\"t_Ez@[0.7, 0.6, 0.525]\",\"Ez@[0.7, 0.6, 0.525]\""));
    let o = sph_op()
        .arg("resonances")
        .arg(out.join("probes.csv"))
        .args(["--probe", "Ez@[0.7, 0.6, 0.525]", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["samples"], 120);
    let o = sph_op()
        .arg("resonances")
        .arg(out.join("probes.csv"))
        .args(["--probe", "Hz@nowhere"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--probe"));
    for (flag, value) in [("--max-order", "100000"), ("--every", "0")] {
        let o = sph_op()
            .arg("resonances")
            .arg(out.join("probes.csv"))
            .args([flag, value])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(flag));
    }
    let o = sph_op()
        .arg("plot")
        .arg(&out)
        .args(["--size", "100000"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "an image size out of range is refused"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The largest |E − E_exact| over the ball r ∈ [λ/2, 2.4 m] of an 8 m cube at 10 ppw
/// at 31 ns, with `boundary` faces: the outgoing pulse (peak 5.6 m out) has left the
/// ball, which a pulse reflected at the faces (4 m out) re-enters at about that time.
/// With 8 layers the PML is the outer 1.6 m, so the ball lies in the free interior.
fn dipole_after_the_faces(boundary: &str) -> f64 {
    dipole_run(8.0, 10.0, 31e-9, Some(2.4), boundary).max_abs
}

/// The CPML absorbs in 3-D: after the pulse has left the ball, the field the faces
/// return is 30× smaller with 8 PML layers than with bare (truncated) faces.
#[test]
fn three_d_pml_absorbs_what_bare_faces_reflect() {
    let bare = dipole_after_the_faces("");
    let pml = dipole_after_the_faces(
        "[boundary]\nx = \"pml\"\ny = \"pml\"\nz = \"pml\"\n[boundary.pml]\nlayers = 8",
    );
    println!(
        "dipole after the faces, max |E − E_exact| in 1 ≤ r ≤ 2.4 m at 31 ns: bare faces \
         {bare:.3e} V/m, 8-layer PML {pml:.3e} V/m"
    );
    assert!(pml * 30.0 < bare, "bare {bare:e}, pml {pml:e}");
}

/// The global skew-compatible correction on a jittered 3-D set: both directions exact
/// for constants and linear fields on the constrained rows and columns, the pair
/// skew-adjoint, the energy conserved after the source.
#[test]
fn global_correction_works_in_3d() {
    let text = r#"
name = "gc3d"
[domain]
polarization = "3d"
size = [1.0, 1.0, 1.0]
dx = 0.1
jitter = 0.1
[kernel]
b = 1.2
correction = "global"
[time]
steps = 200
[[source]]
component = "Ez"
type = "current"
position = [0.5, 0.5, 0.55]
profile = { kind = "ricker", frequency = 6e8 }
"#;
    let scene = parse_scene(text, "<gc3d>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("builds");
    let g = sim.global_correction.clone().expect("correction report");
    println!("3-D global correction: {g:?}");
    assert_eq!(g.blocks, 6, "six term pairs");
    assert!(g.constrained_rows > 0 && g.constrained_columns > 0);
    assert!(g.row_residual < 1e-10 && g.column_residual < 1e-10, "{g:?}");
    assert!(sim.stability.skew_defect < 1e-12);
    let summary = sim.run(&Default::default()).expect("runs");
    let drift = summary.energy_drift.expect("source-free steps");
    assert!(drift.abs() < 1e-12, "energy drift {drift:e}");
}

/// The committed 3-D object scene loads, with its sphere.
#[test]
fn committed_sphere_scene_loads() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/sphere_3d_dielectric.toml");
    let scene = sph_op::scene::load_scene(&path).expect("scene loads");
    let shapes = sph_op::scene::object_shapes(&scene).expect("shapes");
    assert!(matches!(
        shapes[..],
        [sph_op::geometry::Shape::Sphere { .. }]
    ));
}

/// A 3-D Yee lattice of 6³ cells of 0.1 m with the E and H blocks in storage order.
fn lattice_3d() -> (Arrangement, Vec<ComponentBlock>, Vec<ComponentBlock>) {
    let pol = Polarization::ThreeD;
    let arr = Arrangement::lattice(Layout::Yee, pol, &[6, 6, 6], 0.1, &[0.0; 3]).expect("lattice");
    let blocks = |cs: &[Component]| {
        let mut offset = 0;
        cs.iter()
            .map(|&component| {
                let set = arr.set_of(component);
                let len = arr.sets[set].len();
                let b = ComponentBlock {
                    component,
                    set,
                    offset,
                    len,
                };
                offset += len;
                b
            })
            .collect::<Vec<_>>()
    };
    let (e, h) = (blocks(pol.e_components()), blocks(pol.h_components()));
    (arr, e, h)
}

/// Subpixel averaging in 3-D, per component axis: a cube cut by a plane ⊥ axis a at
/// 3/8 of its side (ε_r or μ_r = 4 below the plane) gives the component along a the
/// harmonic mean 1/(3/8 · 1/4 + 5/8) and the two others the arithmetic mean
/// 3/8 · 4 + 5/8, to rounding (the 8 sub-samples per axis resolve the cut exactly).
#[test]
fn subpixel_average_of_a_cut_cube_is_exact_per_axis() {
    let dx = 0.1;
    let (arr, e, h) = lattice_3d();
    let mean = 3.0 / 8.0 * 4.0 + 5.0 / 8.0;
    let harmonic = 1.0 / (3.0 / 8.0 / 4.0 + 5.0 / 8.0);
    for normal_axis in 0..3 {
        for (blocks, key) in [(&e, "eps_r"), (&h, "mu_r")] {
            for b in blocks.iter() {
                let set = &arr.sets[b.set];
                let i = set.nearest([0.3, 0.3, 0.3]).expect("particle");
                let mut point = set.position(i);
                point[normal_axis] += -dx / 2.0 + 3.0 * dx / 8.0;
                let mut normal = [0.0; 3];
                normal[normal_axis] = 1.0;
                let half: ObjectSpec = toml::from_str(&format!(
                    "shape = \"halfspace\"\npoint = {point:?}\nnormal = {normal:?}\n{key} = 4.0"
                ))
                .expect("object table");
                let m = MaterialMap::sample(&[half], 1.0, 1.0, &arr, &e, &h, true);
                let got = if key == "eps_r" {
                    m.eps_r[b.offset + i]
                } else {
                    m.mu_r[b.offset + i]
                };
                let want = if b.component.axis() == normal_axis {
                    harmonic
                } else {
                    mean
                };
                assert!(
                    (got - want).abs() <= 1e-15 * want,
                    "{} with the plane ⊥ axis {normal_axis}: {got} vs {want}",
                    b.component.name()
                );
            }
        }
    }
}

/// A PEC `box` in a 3-D scene: exactly the E entries whose particle lies inside it
/// are PEC, their C_EH rows and C_HE columns are zero; a source inside a PEC sphere is
/// refused naming its key.
#[test]
fn pec_solids_in_3d_are_staircased_and_hold_no_source() {
    let text = scene_3d(
        "",
        "[[object]]\nshape = \"box\"\ncenter = [0.5, 0.5, 0.5]\nsize = [0.32, 0.32, 0.32]\npec = true",
    );
    let scene = parse_scene(&text, "<pec box>", Path::new(".")).expect("scene");
    let m = Model::build(&scene).expect("model");
    let map = m.materials.as_ref().expect("materials");
    let ops = &m.operators;
    let mut offset = 0;
    let mut pec_count = 0;
    for &c in Polarization::ThreeD.e_components() {
        let set = m.arrangement.set(c);
        for i in 0..set.len() {
            let p = set.position(i);
            let inside = p.iter().all(|x| (0.34..=0.66).contains(x));
            let entry = offset + i;
            assert_eq!(map.pec[entry], inside, "{} at {p:?}", c.name());
            if inside {
                pec_count += 1;
                let row = ops.c_eh.outer_view(entry).expect("row");
                assert!(
                    row.data().iter().all(|&v| v == 0.0),
                    "C_EH row of a PEC entry"
                );
            }
        }
        offset += set.len();
    }
    assert!(pec_count > 0, "no PEC entry");
    for (v, (_, j)) in ops.c_he.iter() {
        if map.pec[j as usize] {
            assert_eq!(*v, 0.0, "C_HE column of a PEC entry");
        }
    }
    let e = error_of(&scene_3d(
        "",
        "[[source]]\ncomponent = \"Ez\"\ntype = \"current\"\nposition = [0.8, 0.5, 0.5]\n\
         profile = { kind = \"ricker\", frequency = 3e8 }\n\
         [[object]]\nshape = \"sphere\"\ncenter = [0.5, 0.5, 0.5]\nradius = 0.35\npec = true",
    ));
    assert_names(&e, "source[0].position", "PEC object object[0]");
}
