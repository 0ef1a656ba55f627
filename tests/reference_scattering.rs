//! Exact time-harmonic scattering references: Bessel functions, the Mie series of a
//! circular cylinder and the Fresnel slab.
//!
//! The scipy cross-checks need python3 with numpy and scipy (`.ci/run` installs them and
//! sets `SPH_OP_REQUIRE_SCIPY`, which turns a missing scipy into a failure); elsewhere
//! they print NOT RUN and pass, so that a bare `cargo test` without Python works.

use faer::linalg::solvers::Solve;
use faer::{mat, Col};
use num_complex::Complex64;
use sph_op::reference::bessel::{hankel1, jn, jn_prime, yn, yn_prime};
use sph_op::reference::{FresnelSlab, MieCylinder, MiePolarization, MieRegion};
use std::f64::consts::PI;
use std::io::Write;
use std::process::{Command, Stdio};

// ---------------------------------------------------------------- helpers

fn scipy_available(test: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import numpy, scipy.special"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        assert!(
            std::env::var_os("SPH_OP_REQUIRE_SCIPY").is_none(),
            "SPH_OP_REQUIRE_SCIPY is set but python3 cannot import numpy and scipy.special"
        );
        eprintln!("{test}: NOT RUN (python3 with numpy and scipy is not available)");
    }
    ok
}

/// Runs `script` with `input` on stdin and returns stdout split into lines of numbers.
fn python(script: &str, input: &str) -> Vec<Vec<f64>> {
    let mut child = Command::new("python3")
        .args(["-c", script])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start python3");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// x grid on (0.01, 60): log-spaced plus linear.
fn x_grid() -> Vec<f64> {
    let mut xs: Vec<f64> = (0..60)
        .map(|i| 0.01 * 6000f64.powf(i as f64 / 59.0))
        .collect();
    xs.extend((0..120).map(|i| 0.03 + 0.5 * i as f64));
    xs
}

fn all_cylinders() -> Vec<(&'static str, MieCylinder)> {
    use MiePolarization::{TEz, TMz};
    let mut v = Vec::new();
    for (pol, name) in [(TMz, "TMz"), (TEz, "TEz")] {
        for (ka, eps, mu) in [
            (0.4, 4.0, 1.0),
            (3.0, 2.5, 1.7),
            (9.0, 12.0, 1.0),
            (2.0, 0.5, 3.0),
        ] {
            let radius = ka / (2.0 * PI);
            let c = MieCylinder::dielectric(pol, radius, eps, mu, 1.0)
                .unwrap()
                .with_center([0.3, -0.2])
                .with_incidence_angle(0.7);
            v.push((name, c));
        }
        for ka in [0.4, 5.0, 20.0] {
            let c = MieCylinder::pec(pol, ka / (2.0 * PI), 1.0)
                .unwrap()
                .with_incidence_angle(-2.0);
            v.push((name, c));
        }
    }
    v
}

// ---------------------------------------------------------------- Bessel

#[test]
fn bessel_wronskian_holds_for_many_orders_and_arguments() {
    let mut worst = 0.0f64;
    for n in 0..=60u32 {
        for &x in &x_grid() {
            let w = jn(n, x) * yn_prime(n, x) - jn_prime(n, x) * yn(n, x);
            let expect = 2.0 / (PI * x);
            let rel = (w - expect).abs() / expect;
            worst = worst.max(rel);
            assert!(rel < 1e-12, "Wronskian at n={n} x={x}: {w} vs {expect}");
        }
    }
    println!("worst relative Wronskian error: {worst:.2e}");
}

#[test]
fn bessel_satisfies_the_recurrence_and_jacobi_anger() {
    // Σ_n i^n J_n(z) e^{inθ} = e^{iz cos θ}, the expansion the Mie series is built on.
    for z in [0.3, 4.0, 25.0] {
        for theta in [0.0, 0.4, 2.0, 3.0] {
            let mut s = Complex64::new(jn(0, z), 0.0);
            let mut i_n = Complex64::new(1.0, 0.0);
            for n in 1..80u32 {
                i_n *= Complex64::new(0.0, 1.0);
                s += i_n * jn(n, z) * 2.0 * (n as f64 * theta).cos();
            }
            let expect = Complex64::from_polar(1.0, z * theta.cos());
            assert!(
                (s - expect).norm() < 1e-13,
                "z={z} θ={theta}: {s} vs {expect}"
            );
        }
    }
    // H_n = J_n + iY_n and the three-term recurrence of H.
    for x in [0.5, 7.0, 33.0] {
        for n in 1..30u32 {
            let lhs = hankel1(n - 1, x) + hankel1(n + 1, x);
            let rhs = hankel1(n, x) * (2.0 * n as f64 / x);
            assert!(
                (lhs - rhs).norm() <= 1e-12 * rhs.norm().max(1.0),
                "n={n} x={x}"
            );
        }
    }
}

const BESSEL_SCRIPT: &str = r#"
import sys, numpy as np, scipy.special as sp
d = np.loadtxt(sys.stdin, ndmin=2)
n, x = d[:, 0], d[:, 1]
for row in zip(sp.jv(n, x), sp.yv(n, x), sp.jvp(n, x), sp.yvp(n, x)):
    print(" ".join(repr(float(v)) for v in row))
"#;

#[test]
fn bessel_matches_scipy_to_1e12_relative_or_1e14_absolute() {
    if !scipy_available("bessel_matches_scipy") {
        return;
    }
    let mut pts = Vec::new();
    for n in 0..=40u32 {
        for &x in &x_grid() {
            pts.push((n, x));
        }
    }
    let input: String = pts.iter().map(|(n, x)| format!("{n} {x:e}\n")).collect();
    let refs = python(BESSEL_SCRIPT, &input);
    assert_eq!(refs.len(), pts.len());
    let mut worst_rel = [0.0f64; 4];
    for (&(n, x), r) in pts.iter().zip(&refs) {
        let ours = [jn(n, x), yn(n, x), jn_prime(n, x), yn_prime(n, x)];
        for (k, (&o, &rk)) in ours.iter().zip(r.iter()).enumerate() {
            let err = (o - rk).abs();
            assert!(
                err <= 1e-12 * rk.abs() || err <= 1e-14,
                "{} at n={n} x={x}: ours {o} scipy {rk}",
                ["J", "Y", "J'", "Y'"][k]
            );
            if err > 1e-14 {
                worst_rel[k] = worst_rel[k].max(err / rk.abs());
            }
        }
    }
    let [j, y, jp, yp] = worst_rel;
    println!(
        "worst relative error away from zeros: J {j:.2e}, Y {y:.2e}, J' {jp:.2e}, Y' {yp:.2e}"
    );
}

// ---------------------------------------------------------------- Mie cylinder

#[test]
fn mie_boundary_conditions_hold_at_the_surface() {
    for (name, c) in all_cylinders() {
        let a = c.radius();
        let k0 = c.k0();
        // μ for TMz, ε for TEz: the factor of the tangential companion field.
        let material = match c.polarization() {
            MiePolarization::TMz => c.mu_r(),
            MiePolarization::TEz => c.eps_r(),
        };
        for i in 0..72 {
            let theta = -PI + 2.0 * PI * (i as f64 + 0.3) / 72.0;
            let (uo, duo) = c.series_polar(MieRegion::Outside, a, theta);
            let tag = format!("{name} k0a={} pec={} θ={theta}", k0 * a, c.is_pec());
            if c.is_pec() {
                match c.polarization() {
                    MiePolarization::TMz => assert!(uo.norm() < 1e-10, "Ez on PEC {tag}: {uo}"),
                    MiePolarization::TEz => {
                        assert!(duo.norm() < 1e-10 * k0, "∂Hz/∂r on PEC {tag}: {duo}")
                    }
                }
                continue;
            }
            let (ui, dui) = c.series_polar(MieRegion::Inside, a, theta);
            assert!((ui - uo).norm() < 1e-10, "u jumps {tag}: {ui} vs {uo}");
            let jump = (dui / material - duo).norm();
            assert!(jump < 1e-10 * k0, "(1/m) du/dr jumps {tag}: {dui} vs {duo}");
        }
    }
}

#[test]
fn mie_radial_derivative_is_the_derivative_of_the_field() {
    // The boundary test above relies on the analytic ∂/∂r; check it against central
    // differences of `field` on both sides (h = 1e-5 a: error ~ (k h)²/6 < 2e-8).
    for (name, c) in all_cylinders() {
        let a = c.radius();
        let [xc, yc] = c.center();
        for (region, r) in [(MieRegion::Outside, 1.7 * a), (MieRegion::Inside, 0.6 * a)] {
            if c.is_pec() && region == MieRegion::Inside {
                continue;
            }
            for theta in [0.1, 1.9, -2.5] {
                let (u, du) = c.series_polar(region, r, theta);
                let at = |rr: f64| c.field(xc + rr * theta.cos(), yc + rr * theta.sin());
                assert!((at(r) - u).norm() < 1e-13, "{name} field vs series");
                let h = 1e-5 * a;
                let fd = (at(r + h) - at(r - h)) / (2.0 * h);
                let scale = c.k0().max(c.k1()) * u.norm().max(1.0);
                assert!(
                    (fd - du).norm() < 1e-7 * scale,
                    "{name} {region:?} r={r} θ={theta}: {fd} vs {du}"
                );
            }
        }
    }
}

#[test]
fn mie_vacuum_cylinder_gives_no_scattered_field() {
    for pol in [MiePolarization::TMz, MiePolarization::TEz] {
        let c = MieCylinder::dielectric(pol, 0.8, 1.0, 1.0, 0.5)
            .unwrap()
            .with_center([1.0, 2.0])
            .with_incidence_angle(2.2);
        for i in 0..50 {
            let r = 0.05 + 0.06 * i as f64;
            let th = 0.37 * i as f64;
            let (x, y) = (1.0 + r * th.cos(), 2.0 + r * th.sin());
            let s = c.scattered(x, y);
            assert!(s.norm() < 1e-12, "{pol:?} at r={r}: {s}");
        }
    }
}

#[test]
fn mie_lossless_coefficients_conserve_energy_term_by_term() {
    for (name, c) in all_cylinders() {
        for (n, an) in c.scattering_coefficients().iter().enumerate() {
            // Re a_n = −|a_n|², i.e. |1 + 2 a_n| = 1 (outgoing = incoming amplitude).
            let defect = an.re + an.norm_sqr();
            assert!(defect.abs() < 1e-13, "{name} n={n}: a_n = {an}");
        }
        // The truncation: the series ends where its terms are negligible.
        let last = c.scattering_coefficients().last().unwrap();
        assert!(last.norm() < 1e-15, "{name}: a_N = {last}");
    }
}

#[test]
fn mie_pec_tmz_field_vanishes_on_and_inside_the_cylinder() {
    let c = MieCylinder::pec(MiePolarization::TMz, 0.35, 0.6)
        .unwrap()
        .with_center([-0.4, 0.1])
        .with_incidence_angle(1.1);
    for i in 0..90 {
        let theta = 2.0 * PI * i as f64 / 90.0;
        let ez = c.series_polar(MieRegion::Outside, 0.35, theta).0;
        assert!(ez.norm() < 1e-10, "θ={theta}: Ez = {ez}");
        let inside = c.field(-0.4 + 0.2 * theta.cos(), 0.1 + 0.2 * theta.sin());
        assert_eq!(inside, Complex64::new(0.0, 0.0));
    }
    // The field is far from zero just outside: the test is not vacuous.
    let shadow = c.field(-0.4 + 0.5 * 1.1f64.cos(), 0.1 + 0.5 * 1.1f64.sin());
    assert!(shadow.norm() > 0.05, "{shadow}");
}

const MIE_SCRIPT: &str = r#"
import sys, numpy as np, scipy.special as sp
# Independent Mie series: the 2x2 system per order n solved numerically, both signs
# of n summed explicitly (no J_{-n} = (-1)^n J_n shortcut).
lines = sys.stdin.read().split("\n")
pol, pec, a, eps, mu, k0, xc, yc, phi = lines[0].split()
pec = pec == "1"; a, eps, mu, k0, xc, yc, phi = map(float, (a, eps, mu, k0, xc, yc, phi))
k1 = k0 * np.sqrt(eps * mu)
mat = mu if pol == "TMz" else eps
N = 80
coef = {}
for n in range(-N, N + 1):
    x0, x1 = k0 * a, k1 * a
    J, Jp = sp.jv(n, x0), sp.jvp(n, x0)
    H, Hp = sp.hankel1(n, x0), sp.h1vp(n, x0)
    if pec:
        an = -J / H if pol == "TMz" else -Jp / Hp
        coef[n] = (an, 0.0)
    else:
        # unknowns (a_n, c_n): J + a H = c J1 ;  k0 (J' + a H') = (k1/m) c J1'
        A = np.array([[H, -sp.jv(n, x1)], [k0 * Hp, -(k1 / mat) * sp.jvp(n, x1)]], dtype=complex)
        b = np.array([-J, -k0 * Jp], dtype=complex)
        coef[n] = tuple(np.linalg.solve(A, b))
for line in lines[1:]:
    if not line.strip():
        continue
    x, y = map(float, line.split())
    r, th = np.hypot(x - xc, y - yc), np.arctan2(y - yc, x - xc)
    u = 0j
    for n in range(-N, N + 1):
        e = 1j ** n * np.exp(1j * n * (th - phi))
        if r >= a:
            u += e * (sp.jv(n, k0 * r) + coef[n][0] * sp.hankel1(n, k0 * r))
        elif not pec:
            u += e * coef[n][1] * sp.jv(n, k1 * r)
    print(repr(float(u.real)), repr(float(u.imag)))
"#;

#[test]
fn mie_matches_an_independent_scipy_implementation() {
    if !scipy_available("mie_matches_an_independent_scipy_implementation") {
        return;
    }
    let phi = 0.9;
    let centre = [0.2, -0.1];
    let cases: Vec<(&str, bool, f64, f64, f64)> = vec![
        ("TMz", false, 0.3, 4.0, 1.0),
        ("TEz", false, 0.3, 4.0, 1.0),
        ("TMz", false, 0.45, 2.2, 1.5),
        ("TEz", false, 0.45, 2.2, 1.5),
        ("TMz", true, 0.4, 1.0, 1.0),
        ("TEz", true, 0.4, 1.0, 1.0),
    ];
    let wavelength = 0.5;
    let k0 = 2.0 * PI / wavelength;
    for (pol, pec, a, eps, mu) in cases {
        let p = if pol == "TMz" {
            MiePolarization::TMz
        } else {
            MiePolarization::TEz
        };
        let c = if pec {
            MieCylinder::pec(p, a, wavelength)
        } else {
            MieCylinder::dielectric(p, a, eps, mu, wavelength)
        }
        .unwrap()
        .with_center(centre)
        .with_incidence_angle(phi);
        let pts: Vec<(f64, f64)> = (0..12)
            .map(|i| {
                let r = a * (0.15 + 0.25 * i as f64);
                let th = 0.9 + 0.55 * i as f64;
                (centre[0] + r * th.cos(), centre[1] + r * th.sin())
            })
            .collect();
        let mut input = format!(
            "{pol} {} {a:e} {eps:e} {mu:e} {k0:e} {:e} {:e} {phi:e}\n",
            pec as u8, centre[0], centre[1]
        );
        for (x, y) in &pts {
            input += &format!("{x:e} {y:e}\n");
        }
        let refs = python(MIE_SCRIPT, &input);
        assert_eq!(refs.len(), pts.len());
        for (&(x, y), r) in pts.iter().zip(&refs) {
            let ours = c.field(x, y);
            let theirs = Complex64::new(r[0], r[1]);
            assert!(
                (ours - theirs).norm() < 1e-10,
                "{pol} pec={pec} at ({x}, {y}): ours {ours} scipy {theirs}"
            );
        }
    }
}

// ---------------------------------------------------------------- Fresnel slab

fn next_up(z: f64) -> f64 {
    assert!(z > 0.0);
    f64::from_bits(z.to_bits() + 1)
}

fn next_down(z: f64) -> f64 {
    assert!(z > 0.0);
    f64::from_bits(z.to_bits() - 1)
}

#[test]
fn slab_lossless_energy_balance() {
    for (eps, mu) in [(2.25, 1.0), (9.0, 1.0), (3.0, 2.0), (0.4, 1.3)] {
        for d in [0.01, 0.13, 0.5, 2.7] {
            let s = FresnelSlab::new(eps, mu, d, 0.25).unwrap();
            for k0 in [0.3, 6.0, 41.0] {
                let r = s.reflection(k0);
                let t = s.transmission(k0);
                let sum = r.norm_sqr() + t.norm_sqr();
                assert!((sum - 1.0).abs() < 1e-14, "ε={eps} μ={mu} d={d} k0={k0}");
            }
            // Not vacuous: the slab does reflect.
            assert!(s.reflection(6.0).norm() > 1e-3);
        }
    }
}

#[test]
fn slab_of_vanishing_thickness_is_transparent() {
    for d in [0.0, 1e-12] {
        let s = FresnelSlab::new(6.0, 2.0, d, 1.0).unwrap();
        let k0 = 12.0;
        assert!(s.reflection(k0).norm() < 1e-10, "d={d}");
        assert!((s.transmission(k0) - 1.0).norm() < 1e-10, "d={d}");
    }
}

#[test]
fn quarter_and_half_wave_slabs_give_the_known_reflection() {
    let n = 1.5f64;
    let lambda0 = 0.8;
    let k0 = 2.0 * PI / lambda0;
    let quarter = FresnelSlab::new(n * n, 1.0, lambda0 / (4.0 * n), 0.0).unwrap();
    let expect = (1.0 - n * n) / (1.0 + n * n);
    let r = quarter.reflection(k0);
    assert!((r - expect).norm() < 1e-14, "quarter wave: {r} vs {expect}");
    let half = FresnelSlab::new(n * n, 1.0, lambda0 / (2.0 * n), 0.0).unwrap();
    assert!(half.reflection(k0).norm() < 1e-14, "half wave is absent");
    // Single face reflection (1 − n)/(1 + n).
    assert!((quarter.face_reflection() - (1.0 - n) / (1.0 + n)).abs() < 1e-15);
}

#[test]
fn slab_field_is_continuous_with_continuous_h_at_both_faces() {
    for (eps, mu) in [(4.0, 1.0), (2.0, 3.0)] {
        let s = FresnelSlab::new(eps, mu, 0.37, 0.5).unwrap();
        for k0 in [1.0, 17.0] {
            let f = s.front();
            let b = s.back();
            for (outside, inside) in [(next_down(f), f), (next_up(b), b)] {
                let e_out = s.field(outside, k0);
                let e_in = s.field(inside, k0);
                assert!((e_out - e_in).norm() < 1e-13, "E jumps, ε={eps} k0={k0}");
                let h_out = s.field_dz(outside, k0);
                let h_in = s.field_dz(inside, k0) / mu;
                assert!((h_out - h_in).norm() < 1e-13 * k0, "(1/μ) dE/dz jumps");
                let eta_h = s.eta0_h(outside, k0) - s.eta0_h(inside, k0);
                assert!(eta_h.norm() < 1e-13);
            }
            // Far left: incident + reflected; far right: transmitted only.
            let z = -3.0;
            let expect = Complex64::from_polar(1.0, k0 * (z - f))
                + s.reflection(k0) * Complex64::from_polar(1.0, -k0 * (z - f));
            assert!((s.field(z, k0) - expect).norm() < 1e-14);
            let z = 4.0;
            let expect = s.transmission(k0) * Complex64::from_polar(1.0, k0 * (z - b));
            assert!((s.field(z, k0) - expect).norm() < 1e-14);
        }
    }
}

#[test]
fn slab_closed_form_matches_a_transfer_matrix_solve() {
    // Unknowns (r, A, B, t); rows: E and (1/μ) dE/dz at the front, then at the back.
    let i = Complex64::new(0.0, 1.0);
    let one = Complex64::new(1.0, 0.0);
    for (eps, mu, d, k0) in [
        (2.25, 1.0, 0.3, 5.0),
        (7.0, 1.8, 1.1, 2.5),
        (0.6, 2.0, 0.05, 30.0),
    ] {
        let s = FresnelSlab::new(eps, mu, d, 0.2).unwrap();
        let k1 = k0 * f64::sqrt(eps * mu);
        let ep = Complex64::from_polar(1.0, k1 * d);
        let em = Complex64::from_polar(1.0, -k1 * d);
        let p = k1 / mu;
        let zero = 0.0 * one;
        let m = mat![
            [one, -one, -one, zero],
            [-i * k0, -i * p, i * p, zero],
            [zero, ep, em, -one],
            [zero, i * p * ep, -i * p * em, -i * k0],
        ];
        let rhs = Col::from_fn(4, |r| [-one, -i * k0, zero, zero][r]);
        let x = m.partial_piv_lu().solve(&rhs);
        let (a, b) = s.interior_amplitudes(k0);
        for (got, want) in [
            (s.reflection(k0), x[0]),
            (a, x[1]),
            (b, x[2]),
            (s.transmission(k0), x[3]),
        ] {
            assert!(
                (got - want).norm() < 1e-13,
                "ε={eps} μ={mu}: {got} vs {want}"
            );
        }
    }
}
