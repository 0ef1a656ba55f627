//! Exact solutions: each checked against Maxwell's equations by finite differences,
//! against an independent quadrature of its integral form, and for causality.

use sph_op::reference::{HardSource1d, LineCurrent2d, MagneticLineCurrent2d};
use sph_op::source::{FnSignal, Signal, Tabulated, TimeProfile};
use sph_op::units::{C0, EPS0, ETA0, MU0};
use std::f64::consts::PI;

/// The paper's 2-D excitation frequency.
const F: f64 = 20e6;

fn ricker() -> TimeProfile {
    TimeProfile::Ricker {
        frequency: F,
        delay: None,
        amplitude: 1.0,
    }
}

/// Fourth-order first derivative (f(−2h) − 8f(−h) + 8f(h) − f(2h))/(12h); error
/// h⁴ f⁽⁵⁾/30.
fn d1(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x - 2.0 * h) - 8.0 * f(x - h) + 8.0 * f(x + h) - f(x + 2.0 * h)) / (12.0 * h)
}

/// Fourth-order second derivative (−f(−2h) + 16f(−h) − 30f(0) + 16f(h) − f(2h))/(12h²);
/// error h⁴ f⁽⁶⁾/90.
fn d2(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (-f(x - 2.0 * h) + 16.0 * f(x - h) - 30.0 * f(x) + 16.0 * f(x + h) - f(x + 2.0 * h))
        / (12.0 * h * h)
}

/// max |residual| / max |scale| over the samples.
fn relative_residual(residual: &[f64], scale: &[f64]) -> f64 {
    let r = residual.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let s = scale.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(s > 0.0, "the samples saw no field");
    r / s
}

// ------------------------------------------------------------------ 1-D hard source

#[test]
fn hard_source_1d_is_the_imposed_signal_delayed() {
    // The paper's 1-D pulse: half-sine of f0 = 7 MHz at the centre.
    let pulse = TimeProfile::HalfSine {
        frequency: 7e6,
        amplitude: 1.0,
    };
    let src = HardSource1d::new(100.0, &pulse);
    for k in 0..200 {
        let t = k as f64 * 1e-9;
        assert_eq!(src.ex(100.0, t), pulse.value(t));
        for d in [0.5, 3.0, 40.0] {
            let delayed = pulse.value(t - d / C0);
            assert_eq!(src.ex(100.0 + d, t), delayed);
            assert_eq!(src.ex(100.0 - d, t), delayed);
            // Causality: nothing beyond the front c t.
            if d > C0 * t {
                assert_eq!(src.ex(100.0 + d, t), 0.0);
            }
        }
    }
    assert_eq!(src.hy(100.0, 50e-9), 0.0);
    assert_eq!(src.reach_time(0.0, 250.0), 100.0 / C0);
    assert_eq!(src.reach_time(60.0, 250.0), 40.0 / C0);
}

#[test]
fn hard_source_1d_satisfies_maxwell_and_radiates_outward() {
    let profile = ricker();
    let src = HardSource1d::new(0.0, &profile);
    // Fields of a Ricker at 20 MHz vary on ~1 m; h = 2 cm, k = h/c0.
    let h = 0.02;
    let k = h / C0;
    let (mut r1, mut s1, mut r2, mut s2) = (vec![], vec![], vec![], vec![]);
    for z in [-30.0_f64, -7.3, -1.0, 1.0, 4.4, 25.0] {
        for n in 0..80 {
            let t = z.abs() / C0 + n as f64 * profile.active_until() / 60.0;
            // ∂Hy/∂t = −(1/μ0) ∂Ex/∂z
            let lhs = d1(|s| src.hy(z, s), t, k);
            let rhs = -d1(|y| src.ex(y, t), z, h) / MU0;
            r1.push(lhs - rhs);
            s1.push(lhs);
            // ∂Ex/∂t = −(1/ε0) ∂Hy/∂z
            let lhs = d1(|s| src.ex(z, s), t, k);
            let rhs = -d1(|y| src.hy(y, t), z, h) / EPS0;
            r2.push(lhs - rhs);
            s2.push(lhs);
            // Outgoing power: S_z = Ex Hy has the sign of z − z0, |Hy| = |Ex|/η0.
            let (e, hy) = (src.ex(z, t), src.hy(z, t));
            assert!(e * hy * z.signum() >= 0.0);
            assert!((hy.abs() - e.abs() / ETA0).abs() <= 1e-15 * e.abs() / ETA0);
        }
    }
    // Truncation (k h)⁴/30 with k ≈ 2π·3f/c0: ≈ 1e-10; rounding ≈ 1e-14/(kh).
    assert!(
        relative_residual(&r1, &s1) < 1e-8,
        "{}",
        relative_residual(&r1, &s1)
    );
    assert!(
        relative_residual(&r2, &s2) < 1e-8,
        "{}",
        relative_residual(&r2, &s2)
    );
}

// ------------------------------------------------------------------ quadrature for tests

/// n-point Gauss–Legendre nodes and weights on [−1, 1] by Newton on P_n.
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut w) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        loop {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                x[i] = z;
                w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
                break;
            }
        }
    }
    (x, w)
}

/// Composite 20-point Gauss–Legendre on [a, b] split at `cuts`, panels doubled until
/// two successive sums agree to 1e-14 of ∫|f|.
fn composite(f: impl Fn(f64) -> f64, a: f64, b: f64, cuts: &[f64]) -> f64 {
    let (x, w) = gauss_legendre(20);
    let mut edges = vec![a];
    let mut inner: Vec<f64> = cuts.iter().copied().filter(|&c| c > a && c < b).collect();
    inner.sort_by(f64::total_cmp);
    edges.extend(inner);
    edges.push(b);
    let sum = |panels: usize| -> (f64, f64) {
        let (mut s, mut m) = (0.0, 0.0);
        for pair in edges.windows(2) {
            let width = (pair[1] - pair[0]) / panels as f64;
            for p in 0..panels {
                let c = pair[0] + (p as f64 + 0.5) * width;
                for (xi, wi) in x.iter().zip(&w) {
                    let v = f(c + 0.5 * width * xi);
                    s += 0.5 * width * wi * v;
                    m += 0.5 * width * wi * v.abs();
                }
            }
        }
        (s, m)
    };
    let mut panels = 2;
    let (mut previous, _) = sum(panels);
    loop {
        panels *= 2;
        let (current, magnitude) = sum(panels);
        if (current - previous).abs() <= 1e-14 * magnitude || panels >= 1 << 13 {
            return current;
        }
        previous = current;
    }
}

/// τ-form with τ = r/c0 + w², dτ = 2w dw, √(τ² − r²/c0²) = w √(w² + 2r/c0):
/// Ez = −(μ0/2π) ∫_0^{√(t − r/c0)} I'(t − r/c0 − w²) · 2/√(w² + 2r/c0) dw,
/// Hφ = (1/(2π r)) ∫_0^{√(t − r/c0)} I'(t − r/c0 − w²) · 2τ/√(w² + 2r/c0) dw.
fn tau_form(current: &impl Signal, r: f64, t: f64) -> (f64, f64) {
    let lag = r / C0;
    if t <= lag {
        return (0.0, 0.0);
    }
    let top = (t - lag).sqrt();
    let cuts: Vec<f64> = current
        .breakpoints()
        .into_iter()
        .filter(|&s| t - lag - s > 0.0)
        .map(|s| (t - lag - s).sqrt())
        .collect();
    let ez = composite(
        |w| current.derivative(t - lag - w * w) * 2.0 / (w * w + 2.0 * lag).sqrt(),
        0.0,
        top,
        &cuts,
    );
    let hphi = composite(
        |w| {
            let tau = lag + w * w;
            current.derivative(t - tau) * 2.0 * tau / (w * w + 2.0 * lag).sqrt()
        },
        0.0,
        top,
        &cuts,
    );
    (-MU0 / (2.0 * PI) * ez, hphi / (2.0 * PI * r))
}

// ------------------------------------------------------------------ 2-D TMz line current

fn test_profiles() -> Vec<TimeProfile> {
    vec![
        ricker(),
        TimeProfile::Gaussian {
            width: 8e-9,
            delay: None,
            amplitude: 2.0,
        },
        TimeProfile::GaussianDerivative {
            width: 8e-9,
            delay: None,
            amplitude: 1.0,
        },
        TimeProfile::ModulatedGaussian {
            frequency: F,
            width: 30e-9,
            delay: None,
            amplitude: 1.0,
        },
        TimeProfile::HalfSine {
            frequency: 7e6,
            amplitude: 1.0,
        },
        TimeProfile::Sine {
            frequency: F,
            amplitude: 1.0,
            phase: 0.0,
        },
        TimeProfile::Tabulated(
            Tabulated::from_samples(
                vec![0.0, 10e-9, 25e-9, 40e-9, 60e-9],
                vec![0.0, 1.0, -0.5, 0.25, 0.0],
            )
            .unwrap(),
        ),
    ]
}

#[test]
fn line_current_agrees_with_independent_tau_form() {
    for profile in test_profiles() {
        let line = LineCurrent2d::new(0.0, 0.0, &profile);
        let span = if profile.active_until().is_finite() {
            profile.active_until()
        } else {
            3.0 / F
        };
        for r in [0.3, 2.0, 7.5, 20.0] {
            let (mut ez_a, mut ez_b, mut h_a, mut h_b) = (vec![], vec![], vec![], vec![]);
            // At the exact arrival of a kink of I (half-sine end, table sample) the
            // 2-D field has a square-root cusp in t, so rounding of t moves it by
            // ~√ε; the half-sample offset keeps the samples off those instants.
            for n in 0..60 {
                let t = r / C0 + 1.5 * span * (n as f64 + 0.5) / 60.0;
                let (ez, hphi) = tau_form(&profile, r, t);
                ez_a.push(line.ez_radial(r, t));
                ez_b.push(ez);
                h_a.push(line.h_phi(r, t));
                h_b.push(hphi);
            }
            let diff = |a: &[f64], b: &[f64]| -> Vec<f64> {
                a.iter().zip(b).map(|(x, y)| x - y).collect()
            };
            let e_err = relative_residual(&diff(&ez_a, &ez_b), &ez_b);
            let h_err = relative_residual(&diff(&h_a, &h_b), &h_b);
            assert!(
                e_err < 1e-8,
                "{} r = {r}: Ez differs by {e_err:e}",
                profile.kind()
            );
            assert!(
                h_err < 1e-8,
                "{} r = {r}: Hφ differs by {h_err:e}",
                profile.kind()
            );
        }
    }
}

#[test]
fn line_current_is_causal() {
    for profile in test_profiles() {
        let line = LineCurrent2d::new(1.0, -2.0, &profile);
        for (x, y) in [(4.0, 2.0), (1.0, -2.5), (-10.0, 7.0)] {
            let arrival = line.arrival_time(x, y);
            assert_eq!(arrival, (x - 1.0f64).hypot(y + 2.0) / C0);
            for frac in [0.0, 0.3, 0.999_999, 1.0] {
                let t = arrival * frac;
                assert_eq!(line.ez(x, y, t), 0.0);
                assert_eq!(line.h(x, y, t), [0.0, 0.0]);
            }
        }
        // ... but not silent afterwards.
        let t = line.arrival_time(4.0, 2.0) + 0.5 * profile.active_until().min(3.0 / F);
        assert!(line.ez(4.0, 2.0, t).abs() > 0.0, "{}", profile.kind());
    }
}

#[test]
fn line_current_ez_satisfies_the_2d_wave_equation() {
    // ∂²Ez/∂r² + (1/r) ∂Ez/∂r − (1/c0²) ∂²Ez/∂t² = 0 away from the line.
    let profile = ricker();
    let line = LineCurrent2d::new(0.0, 0.0, &profile)
        .with_tolerance(1e-13)
        .unwrap();
    let h = 0.01;
    let k = h / C0;
    let (mut residual, mut scale) = (vec![], vec![]);
    for r in [1.5, 4.0, 11.0] {
        for n in 0..50 {
            // From 10 stencil widths behind the front through the pulse and its tail.
            let t = (r + 10.0 * h) / C0 + 1.5 * profile.active_until() * n as f64 / 50.0;
            let e_rr = d2(|s| line.ez_radial(s, t), r, h);
            let e_r = d1(|s| line.ez_radial(s, t), r, h);
            let e_tt = d2(|s| line.ez_radial(r, s), t, k) / (C0 * C0);
            residual.push(e_rr + e_r / r - e_tt);
            scale.push(e_tt);
        }
    }
    let rel = relative_residual(&residual, &scale);
    // The residual is the O(h⁴) truncation of the stencils (measured: 1.6e-8 at
    // h = 2 cm, 9.6e-10 at 1 cm, ×16 per doubling); quadrature noise is far below.
    assert!(rel < 1e-8, "wave-equation residual {rel:e}");
}

#[test]
fn line_current_fields_satisfy_maxwell_tmz() {
    // ∂Hx/∂t = −(1/μ0) ∂Ez/∂y, ∂Hy/∂t = (1/μ0) ∂Ez/∂x,
    // ∂Ez/∂t = (1/ε0)(∂Hy/∂x − ∂Hx/∂y)   (no current away from the line).
    for profile in [
        ricker(),
        TimeProfile::Gaussian {
            width: 8e-9,
            delay: None,
            amplitude: 1.0,
        },
    ] {
        let line = LineCurrent2d::new(0.5, -0.5, &profile)
            .with_tolerance(1e-13)
            .unwrap();
        let h = 0.01;
        let k = h / C0;
        let mut res = [vec![], vec![], vec![]];
        let mut scale = [vec![], vec![], vec![]];
        for (x, y) in [(3.0, 4.0), (-6.0, 2.5), (1.0, -9.0), (0.5, 1.5)] {
            let lag = line.arrival_time(x, y) + 10.0 * h / C0;
            for n in 0..40 {
                let t = lag + 1.5 * profile.active_until() * n as f64 / 40.0;
                let dhx_dt = d1(|s| line.hx(x, y, s), t, k);
                let dhy_dt = d1(|s| line.hy(x, y, s), t, k);
                let dez_dt = d1(|s| line.ez(x, y, s), t, k);
                let dez_dx = d1(|s| line.ez(s, y, t), x, h);
                let dez_dy = d1(|s| line.ez(x, s, t), y, h);
                let dhy_dx = d1(|s| line.hy(s, y, t), x, h);
                let dhx_dy = d1(|s| line.hx(x, s, t), y, h);
                res[0].push(dhx_dt + dez_dy / MU0);
                scale[0].push(dhx_dt);
                res[1].push(dhy_dt - dez_dx / MU0);
                scale[1].push(dhy_dt);
                res[2].push(dez_dt - (dhy_dx - dhx_dy) / EPS0);
                scale[2].push(dez_dt);
            }
        }
        for (i, name) in ["Hx", "Hy", "Ez"].iter().enumerate() {
            let rel = relative_residual(&res[i], &scale[i]);
            // O(h⁴) truncation: measured ≈ 7e-10 at h = 1 cm (1.1e-8 at 2 cm).
            assert!(
                rel < 1e-8,
                "{}: ∂{name}/∂t residual {rel:e}",
                profile.kind()
            );
        }
    }
}

#[test]
fn line_current_h_tends_to_ampere_for_a_steady_current() {
    // I(t) = I0 (1 − exp(−(t/T)²)) → I0. The step response of Hφ is
    // (I0/(2π r)) q/√(q² − 1) = (I0/(2π r))(1 + 1/(2q²) + 3/(8q⁴) + …), q = c0 t/r.
    // Superposing steps I'(s) ds delayed by s, with 1/q(t − s)² = (1/q²)(1 − s/t)⁻²:
    //   2π r Hφ/I0 − 1 = (1/(2q²)) (1 + 2⟨s⟩/t + 3⟨s²⟩/t² + 4⟨s³⟩/t³ + …)
    //                    + (3/(8q⁴)) (1 + 4⟨s⟩/t + …) + …
    // with the moments of I'/I0 = (2s/T²) e^{−(s/T)²}: ⟨s⟩ = T√π/2, ⟨s²⟩ = T²,
    // ⟨s³⟩ = 3T³√π/4.
    // At q = 1000 the tail is 5e-7: Ampère's I0/(2π r) is reached, and its approach
    // checks the normalisation of Hφ.
    let (i0, ramp) = (3.0, 5e-9);
    // I' lives on [0, ~6T], a 1/500 sliver of the retarded-time range at q = 1000:
    // the breakpoints tell the quadrature where it is.
    let current = FnSignal::new(
        move |t: f64| {
            if t < 0.0 {
                0.0
            } else {
                i0 * (1.0 - (-(t / ramp).powi(2)).exp())
            }
        },
        move |t: f64| {
            if t < 0.0 {
                0.0
            } else {
                i0 * 2.0 * t / (ramp * ramp) * (-(t / ramp).powi(2)).exp()
            }
        },
    )
    .with_breakpoints((0..=8).map(|k| k as f64 * ramp).collect());
    let moments = [
        ramp * PI.sqrt() / 2.0,
        ramp * ramp,
        0.75 * ramp.powi(3) * PI.sqrt(),
    ];
    for r in [0.5, 1.0] {
        let line = LineCurrent2d::new(0.0, 0.0, &current)
            .with_tolerance(1e-14)
            .unwrap();
        let q = 1000.0;
        let t = q * r / C0;
        let tail = line.h_phi(r, t) * 2.0 * PI * r / i0 - 1.0;
        let series: f64 = 1.0
            + (0..3)
                .map(|k| (k + 2) as f64 * moments[k] / t.powi(k as i32 + 1))
                .sum::<f64>();
        let predicted =
            series / (2.0 * q * q) + 3.0 / (8.0 * q.powi(4)) * (1.0 + 4.0 * moments[0] / t);
        // Neglected: 5⟨s⁴⟩/t⁴ ≈ 1e-9 (r = 0.5 m) and smaller terms (measured
        // deviation 6e-10).
        assert!(
            (tail / predicted - 1.0).abs() < 5e-9,
            "r = {r}: tail {tail:e}, predicted {predicted:e}"
        );
        // Hx, Hy circulate counter-clockwise for a current along +z.
        let [hx, hy] = line.h(r, 0.0, t);
        assert!(hx.abs() < 1e-15 * hy.abs() && hy > 0.0);
        let [hx, hy] = line.h(0.0, r, t);
        assert!(hy.abs() < 1e-15 * hx.abs() && hx < 0.0);
    }
}

#[test]
fn line_current_on_the_line_is_nan_and_tolerance_is_checked() {
    let profile = ricker();
    let line = LineCurrent2d::new(2.0, 3.0, &profile);
    assert!(line.ez(2.0, 3.0, 1e-7).is_nan());
    assert!(line.hx(2.0, 3.0, 1e-7).is_nan());
    assert!(line.h_phi(0.0, 1e-7).is_nan());
    assert!(LineCurrent2d::new(0.0, 0.0, &profile)
        .with_tolerance(0.0)
        .is_err());
    assert!(LineCurrent2d::new(0.0, 0.0, &profile)
        .with_tolerance(f64::NAN)
        .is_err());
    assert!(MagneticLineCurrent2d::new(0.0, 0.0, &profile)
        .with_tolerance(1.0)
        .is_err());
    let m = MagneticLineCurrent2d::new(2.0, 3.0, &profile);
    assert!(m.hz(2.0, 3.0, 1e-7).is_nan());
    assert!(m.e_phi(0.0, 1e-7).is_nan());
}

#[test]
fn line_current_accepts_closures_and_profiles_alike() {
    let profile = ricker();
    // No active_until, no breakpoints: the quadrature must find the pulse itself,
    // which it does when the pulse fills a fair part of the retarded-time range.
    let closure = FnSignal::new(|t: f64| profile.value(t), |t: f64| profile.derivative(t));
    let a = LineCurrent2d::new(0.0, 0.0, &profile);
    let b = LineCurrent2d::new(0.0, 0.0, &closure);
    let mut ea = vec![];
    let mut eb = vec![];
    for n in 0..40 {
        let t = 5.0 / C0 + n as f64 * 5e-9;
        ea.push(a.ez_radial(5.0, t));
        eb.push(b.ez_radial(5.0, t));
    }
    let diff: Vec<f64> = ea.iter().zip(&eb).map(|(x, y)| x - y).collect();
    // Different integration windows (the closure has no active_until), same integral
    // to the default tolerance 1e-10.
    assert!(relative_residual(&diff, &ea) < 1e-10);
}

// ------------------------------------------------------------------ 2-D TEz by duality

#[test]
fn magnetic_line_current_is_the_dual_of_the_electric_one() {
    let profile = ricker();
    let e_line = LineCurrent2d::new(1.0, 2.0, &profile);
    let m_line = MagneticLineCurrent2d::new(1.0, 2.0, &profile);
    for (x, y) in [(4.0, 6.0), (-3.0, 2.0)] {
        for n in 0..30 {
            let t = e_line.arrival_time(x, y) + n as f64 * 4e-9;
            // Hz = Ez with μ0 → ε0; (Ex, Ey) = −(Hx, Hy).
            let ez = e_line.ez(x, y, t);
            let hz = m_line.hz(x, y, t);
            assert!((hz - EPS0 / MU0 * ez).abs() <= 1e-14 * (EPS0 / MU0 * ez).abs());
            let [hx, hy] = e_line.h(x, y, t);
            let [ex, ey] = m_line.e(x, y, t);
            assert_eq!((ex, ey), (-hx, -hy));
            assert_eq!((m_line.ex(x, y, t), m_line.ey(x, y, t)), (ex, ey));
        }
    }
}

#[test]
fn magnetic_line_current_fields_satisfy_maxwell_tez() {
    // ∂Hz/∂t = −(1/μ0)(∂Ey/∂x − ∂Ex/∂y), ∂Ex/∂t = (1/ε0) ∂Hz/∂y,
    // ∂Ey/∂t = −(1/ε0) ∂Hz/∂x.
    let profile = ricker();
    let line = MagneticLineCurrent2d::new(-1.0, 0.5, &profile)
        .with_tolerance(1e-13)
        .unwrap();
    let h = 0.01;
    let k = h / C0;
    let mut res = [vec![], vec![], vec![]];
    let mut scale = [vec![], vec![], vec![]];
    for (x, y) in [(3.0, 4.0), (-6.0, -2.5), (0.0, 8.0)] {
        let lag = (x + 1.0f64).hypot(y - 0.5) / C0 + 10.0 * h / C0;
        for n in 0..40 {
            let t = lag + 1.5 * profile.active_until() * n as f64 / 40.0;
            let dhz_dt = d1(|s| line.hz(x, y, s), t, k);
            let dex_dt = d1(|s| line.ex(x, y, s), t, k);
            let dey_dt = d1(|s| line.ey(x, y, s), t, k);
            let dey_dx = d1(|s| line.ey(s, y, t), x, h);
            let dex_dy = d1(|s| line.ex(x, s, t), y, h);
            let dhz_dx = d1(|s| line.hz(s, y, t), x, h);
            let dhz_dy = d1(|s| line.hz(x, s, t), y, h);
            res[0].push(dhz_dt + (dey_dx - dex_dy) / MU0);
            scale[0].push(dhz_dt);
            res[1].push(dex_dt - dhz_dy / EPS0);
            scale[1].push(dex_dt);
            res[2].push(dey_dt + dhz_dx / EPS0);
            scale[2].push(dey_dt);
        }
    }
    for (i, name) in ["Hz", "Ex", "Ey"].iter().enumerate() {
        let rel = relative_residual(&res[i], &scale[i]);
        // O(h⁴) truncation, as for TMz.
        assert!(rel < 1e-8, "∂{name}/∂t residual {rel:e}");
    }
}
