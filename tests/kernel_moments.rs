//! Moments and pointwise properties of the smoothing kernels.
//!
//! - zeroth moment `∫ W dV = 1` (radial Gauss–Legendre quadrature with the surface
//!   measure of the d-sphere, and a fine lattice sum in 1-D and 2-D);
//! - first gradient moment `∫ y_a ∂W/∂y_a dV = −1` and `∫ y_r ∂W/∂y_a dV = 0`, r ≠ a
//!   (lattice sums of [`SmoothingKernel::gradient`], and radially for d = 1, 2, 3);
//! - gradient zero at r = 0, radial derivative and gradient against centred finite
//!   differences of `value`, W = 0 at and beyond the support, continuity of the cubic
//!   spline at its knots;
//! - [`KernelKind::parse`] errors.
//!
//! The Gaussian is truncated at R = σ = 4 with the untruncated normalisation, so its
//! moments differ from the ideal ones by a known analytic amount, which is checked
//! exactly (to quadrature accuracy) rather than hidden in a loose tolerance.

use sph_op::kernel::{
    CubicSpline, Gaussian, KernelKind, QuinticSpline, SmoothingKernel, WendlandC2, WendlandC4,
};
use std::f64::consts::PI;

const DIMS: [usize; 3] = [1, 2, 3];

fn kernels() -> Vec<Box<dyn SmoothingKernel>> {
    vec![
        Box::new(CubicSpline),
        Box::new(Gaussian { sigma: 4.0 }),
        Box::new(WendlandC2),
        Box::new(WendlandC4),
        Box::new(QuinticSpline),
    ]
}

/// Surface measure of the unit sphere in d dimensions: 2, 2π, 4π.
fn sphere_area(d: usize) -> f64 {
    match d {
        1 => 2.0,
        2 => 2.0 * PI,
        3 => 4.0 * PI,
        _ => unreachable!(),
    }
}

/// 5-point Gauss–Legendre nodes and weights on [−1, 1] (exact for degree ≤ 9).
const GL_X: [f64; 5] = [
    0.0,
    -0.538_469_310_105_683_1,
    0.538_469_310_105_683_1,
    -0.906_179_845_938_664,
    0.906_179_845_938_664,
];
const GL_W: [f64; 5] = [
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
    0.236_926_885_056_189_1,
];

/// ∫_a^b f with `n` composite 5-point Gauss–Legendre panels.
fn gauss_legendre(f: &dyn Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = 0.0;
    for k in 0..n {
        let c = a + (k as f64 + 0.5) * h;
        for (x, w) in GL_X.iter().zip(GL_W) {
            s += w * f(c + 0.5 * h * x);
        }
    }
    0.5 * h * s
}

/// ∫_0^{support·b} f(r) dr split at the integer knots of R = r/b (the cubic spline is
/// a polynomial on each piece, so each piece is integrated exactly).
fn radial_integral(k: &dyn SmoothingKernel, b: f64, f: &dyn Fn(f64) -> f64) -> f64 {
    let s = k.support();
    let mut total = 0.0;
    let mut lo = 0.0;
    while lo < s {
        let hi = (lo + 1.0).min(s);
        total += gauss_legendre(f, lo * b, hi * b, 64);
        lo = hi;
    }
    total
}

/// Mass of the untruncated unit-normalised Gaussian outside R = σ in d dimensions,
/// `S_d α_d ∫_σ^∞ R^{d−1} e^{−R²} dR`, by quadrature over [σ, σ + 8] (the rest is
/// below e^{−144}).
fn gaussian_tail_mass(sigma: f64, d: usize) -> f64 {
    let alpha = Gaussian { sigma }.unit_normalisation(d);
    let f = |r: f64| sphere_area(d) * alpha * r.powi(d as i32 - 1) * (-r * r).exp();
    gauss_legendre(&f, sigma, sigma + 8.0, 400)
}

/// Expected zeroth moment of a kernel: 1 for the cubic, 1 − tail for the Gaussian.
fn expected_mass(k: &dyn SmoothingKernel, d: usize) -> f64 {
    match k.name() {
        "cubic" | "wendland-c2" | "wendland-c4" | "quintic" => 1.0,
        "gaussian" => 1.0 - gaussian_tail_mass(k.support(), d),
        other => panic!("unexpected kernel {other}"),
    }
}

/// Expected first gradient moment `∫ y_a ∂_a W dV`. Integrating by parts over the ball
/// of radius σb gives `−mass + (S_d/d)(σb)^d W(σb⁻)`; the boundary term vanishes for
/// the cubic (K(2) = 0) and is `(S_d/d) σ^d α_d e^{−σ²}` for the truncated Gaussian.
fn expected_gradient_moment(k: &dyn SmoothingKernel, d: usize) -> f64 {
    let s = k.support();
    let boundary = sphere_area(d) / d as f64
        * s.powi(d as i32)
        * k.unit_normalisation(d)
        * k.shape(s * (1.0 - 1e-15));
    -expected_mass(k, d) + boundary
}

#[test]
fn gaussian_truncation_deficit_is_below_six_in_ten_million() {
    // Guards the doc claim on the normalisation of the truncated Gaussian.
    for d in DIMS {
        let tail = gaussian_tail_mass(4.0, d);
        assert!(tail > 0.0 && tail < 6e-7, "d = {d}: tail {tail:e}");
    }
}

#[test]
fn zeroth_moment_radial_quadrature_is_one() {
    for k in kernels() {
        for d in DIMS {
            for b in [0.37, 1.0, 2.5] {
                let area = sphere_area(d);
                let m = radial_integral(k.as_ref(), b, &|r| {
                    area * r.powi(d as i32 - 1) * k.value(r, b, d)
                });
                let want = expected_mass(k.as_ref(), d);
                assert!(
                    (m - want).abs() < 1e-12,
                    "{} d = {d} b = {b}: ∫W = {m}, expected {want}",
                    k.name()
                );
                assert!(
                    (m - 1.0).abs() < 6e-7,
                    "{} d = {d} b = {b}: ∫W = {m}",
                    k.name()
                );
            }
        }
    }
}

#[test]
fn first_gradient_moment_radial_quadrature_is_minus_one() {
    // ∫ y_a ∂_a W dV = (1/d) ∫ r dW/dr dV for a radial kernel.
    for k in kernels() {
        for d in DIMS {
            for b in [0.37, 1.0, 2.5] {
                let area = sphere_area(d);
                let m = radial_integral(k.as_ref(), b, &|r| {
                    area / d as f64 * r.powi(d as i32) * k.radial_derivative(r, b, d)
                });
                let want = expected_gradient_moment(k.as_ref(), d);
                assert!(
                    (m - want).abs() < 1e-12,
                    "{} d = {d} b = {b}: moment {m}, expected {want}",
                    k.name()
                );
                assert!(
                    (m + 1.0).abs() < 1e-5,
                    "{} d = {d} b = {b}: moment {m}",
                    k.name()
                );
            }
        }
    }
}

/// Midpoint lattice sums over the cube [−L, L]^d (L = support·b) with `n` cells per
/// axis: (Σ W h^d, M[r][a] = Σ y_r ∂_a W h^d).
fn lattice_moments(k: &dyn SmoothingKernel, b: f64, d: usize, n: usize) -> (f64, [[f64; 3]; 3]) {
    let l = k.support() * b;
    let h = 2.0 * l / n as f64;
    let cell = h.powi(d as i32);
    let coord = |m: usize| -l + (m as f64 + 0.5) * h;
    let mut mass = 0.0;
    let mut mom = [[0.0; 3]; 3];
    let total = n.pow(d as u32);
    for idx in 0..total {
        let mut y = [0.0; 3];
        let mut rest = idx;
        for ya in y.iter_mut().take(d) {
            *ya = coord(rest % n);
            rest /= n;
        }
        let r = y[..d].iter().map(|v| v * v).sum::<f64>().sqrt();
        mass += k.value(r, b, d) * cell;
        let g = k.gradient(y, b, d);
        for r_ax in 0..d {
            for a in 0..d {
                mom[r_ax][a] += y[r_ax] * g[a] * cell;
            }
        }
    }
    (mass, mom)
}

#[test]
fn lattice_sums_give_unit_mass_and_minus_identity_gradient_moment() {
    // Fine midpoint lattices in 1-D and 2-D. The cubic spline is C², the third
    // derivative jumps at its knots, so the midpoint error is O(h⁴); the Gaussian is
    // smooth up to its truncation jump of size α e^{−16} ≈ 1e-7, which enters at O(h).
    // Tolerances: 1e-9 for h ≤ 4/4000 in 1-D, 1e-8 for h = 4/800 (cubic) and
    // 8/800 (Gaussian) in 2-D.
    for k in kernels() {
        for (d, n, tol) in [(1usize, 4000usize, 1e-9), (2, 800, 1e-8)] {
            let b = 0.7;
            let (mass, mom) = lattice_moments(k.as_ref(), b, d, n);
            let want_mass = expected_mass(k.as_ref(), d);
            assert!(
                (mass - want_mass).abs() < tol,
                "{} d = {d}: lattice mass {mass}, expected {want_mass}",
                k.name()
            );
            let want_diag = expected_gradient_moment(k.as_ref(), d);
            for (r_ax, row) in mom.iter().enumerate().take(d) {
                for (a, &m) in row.iter().enumerate().take(d) {
                    let want = if r_ax == a { want_diag } else { 0.0 };
                    assert!(
                        (m - want).abs() < tol,
                        "{} d = {d}: ∫ y_{r_ax} ∂_{a} W = {m}, expected {want}",
                        k.name()
                    );
                }
            }
        }
    }
}

#[test]
fn lattice_sum_gradient_moment_3d() {
    // Coarser in 3-D (60³ cells, h = support/30) to stay fast. The off-diagonal
    // moments vanish by the mirror symmetry of the lattice; the cubic's O(h⁴) error
    // is h⁴ ≈ 2e-5 (b = 1) times a small Euler–Maclaurin constant, the Gaussian's is
    // its O(h) truncation-jump term, h · 4πσ² α e^{−16} ≈ 1e-7 at most.
    for k in kernels() {
        let (mass, mom) = lattice_moments(k.as_ref(), 1.0, 3, 60);
        let want_mass = expected_mass(k.as_ref(), 3);
        assert!(
            (mass - want_mass).abs() < 2e-6,
            "{}: mass {mass}, expected {want_mass}",
            k.name()
        );
        let want_diag = expected_gradient_moment(k.as_ref(), 3);
        for (r_ax, row) in mom.iter().enumerate() {
            for (a, &m) in row.iter().enumerate() {
                let want = if r_ax == a { want_diag } else { 0.0 };
                assert!(
                    (m - want).abs() < 2e-6,
                    "{}: ∫ y_{r_ax} ∂_{a} W = {m}, expected {want}",
                    k.name()
                );
            }
        }
    }
}

#[test]
fn gradient_is_zero_at_the_origin() {
    for k in kernels() {
        for d in DIMS {
            for b in [0.1, 1.0, 3.0] {
                assert_eq!(k.gradient([0.0; 3], b, d), [0.0; 3]);
                assert_eq!(k.radial_derivative(0.0, b, d), 0.0, "{}", k.name());
                // And it vanishes linearly: |∇W(ε e)| ≤ C ε.
                let eps = 1e-9 * b;
                let g = k.gradient([eps, 0.0, 0.0], b, d);
                // |K''(0)| from K' near 0 (the slope of the linear vanishing).
                let curvature = (k.shape_derivative(1e-4) / 1e-4).abs();
                let scale = k.unit_normalisation(d) / b.powi(d as i32 + 1);
                assert!(
                    g[0].abs() <= 1.01 * curvature * scale * eps / b,
                    "{}: {g:?}",
                    k.name()
                );
                assert!(g[0] < 0.0, "{}: W decreases away from the centre", k.name());
            }
        }
    }
}

/// Radii in (0, support·b), avoiding the knots of the cubic by more than `gap`.
fn sample_radii(k: &dyn SmoothingKernel, b: f64, gap: f64) -> Vec<f64> {
    let s = k.support();
    (1..200)
        .map(|m| m as f64 / 200.0 * s * b)
        .filter(|r| {
            let q = r / b;
            (q - q.round()).abs() * b > gap
        })
        .collect()
}

#[test]
fn radial_derivative_matches_centred_difference_of_value() {
    for k in kernels() {
        for d in DIMS {
            for b in [0.3f64, 1.0, 2.0] {
                let h = 1e-5 * b;
                // Truncation error h²/6 |W'''| ~ 1e-10 α/b^{d+1}; round-off ~ 1e-16 α/b^d / h.
                let scale = k.unit_normalisation(d) / b.powi(d as i32 + 1);
                for r in sample_radii(k.as_ref(), b, 10.0 * h) {
                    let fd = (k.value(r + h, b, d) - k.value(r - h, b, d)) / (2.0 * h);
                    let an = k.radial_derivative(r, b, d);
                    assert!(
                        (fd - an).abs() <= 1e-8 * scale,
                        "{} d = {d} b = {b} r = {r}: fd {fd} vs dW/dr {an}",
                        k.name()
                    );
                }
            }
        }
    }
}

#[test]
fn gradient_is_derivative_with_respect_to_the_target() {
    // gradient(dx) with dx = x_i − x_j is ∂W(x_i − x_j)/∂x_i: perturb x_i along each axis.
    let dirs = [[0.3, -0.4, 0.5], [-0.7, 0.1, 0.2], [0.05, 0.6, -0.35]];
    for k in kernels() {
        for d in DIMS {
            let b: f64 = 0.8;
            let h = 1e-6;
            let scale = k.unit_normalisation(d) / b.powi(d as i32 + 1);
            for dir in dirs {
                for s in [0.3, 0.9, 1.4] {
                    let dx = [dir[0] * s, dir[1] * s, dir[2] * s];
                    let w = |y: [f64; 3]| {
                        let r = y[..d].iter().map(|v| v * v).sum::<f64>().sqrt();
                        k.value(r, b, d)
                    };
                    let g = k.gradient(dx, b, d);
                    for a in 0..d {
                        let mut p = dx;
                        let mut m = dx;
                        p[a] += h;
                        m[a] -= h;
                        let fd = (w(p) - w(m)) / (2.0 * h);
                        assert!(
                            (fd - g[a]).abs() <= 1e-7 * scale,
                            "{} d = {d} dx = {dx:?} axis {a}: fd {fd} vs {}",
                            k.name(),
                            g[a]
                        );
                    }
                    for (a, ga) in g.iter().enumerate().skip(d) {
                        assert_eq!(*ga, 0.0, "axis {a} beyond the dimension");
                    }
                }
            }
        }
    }
}

#[test]
fn kernel_vanishes_at_and_beyond_the_support() {
    for k in kernels() {
        let s = k.support();
        for d in DIMS {
            for b in [0.25, 0.5, 1.0, 2.0, 4.0] {
                for factor in [1.0, 1.0 + 1e-12, 1.1, 2.0, 100.0] {
                    let r = s * b * factor;
                    assert_eq!(k.value(r, b, d), 0.0, "{} d = {d} r = {r}", k.name());
                    assert_eq!(k.radial_derivative(r, b, d), 0.0, "{}", k.name());
                    assert_eq!(k.gradient([r, 0.0, 0.0], b, d), [0.0; 3]);
                }
                // Just inside the support the kernel is positive.
                assert!(k.value(s * b * (1.0 - 1e-6), b, d) > 0.0, "{}", k.name());
            }
        }
        assert_eq!(k.shape(s), 0.0);
        assert_eq!(k.shape_derivative(s), 0.0);
    }
}

#[test]
fn cubic_spline_is_continuous_with_its_derivative_at_the_knots() {
    let k = CubicSpline;
    let eps = 1e-10;
    for knot in [1.0, 2.0] {
        let (l, r) = (knot - eps, knot + eps);
        assert!(
            (k.shape(l) - k.shape(r)).abs() < 1e-9,
            "K jumps at R = {knot}"
        );
        assert!(
            (k.shape_derivative(l) - k.shape_derivative(r)).abs() < 1e-9,
            "K' jumps at R = {knot}"
        );
        // Second derivative (finite difference of K') continuous too: C².
        let h = 1e-6;
        let k2 = |x: f64| (k.shape_derivative(x + h) - k.shape_derivative(x - h)) / (2.0 * h);
        assert!(
            (k2(knot - 10.0 * h) - k2(knot + 10.0 * h)).abs() < 1e-4,
            "K'' jumps at R = {knot}"
        );
    }
    // Values at R = 1 from the formula: both pieces give 1/6 and −1/2.
    assert!((k.shape(1.0) - 1.0 / 6.0).abs() < 1e-15);
    assert!((k.shape(1.0 - 1e-15) - 1.0 / 6.0).abs() < 1e-14);
    assert!((k.shape_derivative(1.0) + 0.5).abs() < 1e-15);
    assert!((k.shape_derivative(1.0 - 1e-15) + 0.5).abs() < 1e-14);
    assert!((k.shape(0.0) - 2.0 / 3.0).abs() < 1e-15);
}

#[test]
fn kernels_are_monotone_decreasing_on_their_support() {
    for k in kernels() {
        let s = k.support();
        let mut prev = k.shape(0.0);
        for m in 1..=1000 {
            let q = m as f64 / 1000.0 * s;
            let v = k.shape(q);
            assert!(v <= prev, "{}: K({q}) = {v} > {prev}", k.name());
            assert!(k.shape_derivative(q) <= 0.0, "{}: K'({q}) > 0", k.name());
            prev = v;
        }
    }
}

#[test]
fn kernel_kind_parse_accepts_known_names() {
    assert_eq!(
        KernelKind::parse("cubic", 4.0, "--kernel").unwrap(),
        KernelKind::Cubic
    );
    assert_eq!(
        KernelKind::parse("gaussian", 3.0, "--kernel").unwrap(),
        KernelKind::Gaussian { sigma: 3.0 }
    );
    let k = KernelKind::parse("gaussian", 4.0, "--kernel")
        .unwrap()
        .kernel();
    assert_eq!(k.name(), "gaussian");
    assert_eq!(k.support(), 4.0);
    let k = KernelKind::parse("cubic", 4.0, "--kernel")
        .unwrap()
        .kernel();
    assert_eq!(k.name(), "cubic");
    assert_eq!(k.support(), 2.0);
}

#[test]
fn kernel_kind_parse_rejects_unknown_names_naming_the_flag() {
    for (name, flag) in [
        ("foo", "--kernel"),
        ("Cubic", "kernel.name"),
        ("", "--kernel"),
    ] {
        let err = KernelKind::parse(name, 4.0, flag).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains(flag), "`{msg}` does not name {flag}");
        assert!(
            msg.contains(&format!("`{name}`")),
            "`{msg}` does not quote {name}"
        );
        assert!(!msg.contains('\n'), "multi-line message `{msg}`");
    }
}

#[test]
fn kernel_kind_parse_rejects_bad_sigma_naming_the_flag() {
    for sigma in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = KernelKind::parse("gaussian", sigma, "--sigma").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("--sigma"), "`{msg}`");
    }
    // The cubic ignores sigma.
    assert!(KernelKind::parse("cubic", f64::NAN, "--sigma").is_ok());
}

#[test]
fn wendland_and_quintic_parse_and_keep_their_names() {
    for (name, kind, support) in [
        ("wendland-c2", KernelKind::WendlandC2, 2.0),
        ("wendland_c2", KernelKind::WendlandC2, 2.0),
        ("wendland-c4", KernelKind::WendlandC4, 2.0),
        ("quintic", KernelKind::Quintic, 3.0),
    ] {
        let parsed = KernelKind::parse(name, f64::NAN, "kernel.name").unwrap();
        assert_eq!(parsed, kind, "{name}");
        let k = parsed.kernel();
        assert_eq!(k.name(), parsed.name());
        assert_eq!(k.support(), support, "{name}");
        // The canonical name parses back to the same kind (operator files store it).
        assert_eq!(KernelKind::parse(k.name(), 4.0, "kernel").unwrap(), kind);
    }
    let msg = KernelKind::parse("wendland", 4.0, "kernel.name")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("wendland-c2") && msg.contains("quintic"),
        "{msg}"
    );
}

/// Jump of the n-th derivative of K across R = `at`: one-sided differences of K' of
/// order n − 1 (step 1e-4) on each side. A continuous derivative gives a value of order
/// n·h·|K^(n+1)| (below 1 for these kernels); a jump gives the jump itself.
fn derivative_jump(k: &dyn SmoothingKernel, at: f64, n: usize) -> f64 {
    let h = 1e-4;
    let side = |sign: f64| {
        let pts: Vec<f64> = (0..n)
            .map(|m| k.shape_derivative(at + sign * (m as f64 + 0.5) * h))
            .collect();
        let mut d = pts;
        for _ in 1..n {
            d = d.windows(2).map(|w| sign * (w[1] - w[0]) / h).collect();
        }
        d[0]
    };
    (side(1.0) - side(-1.0)).abs()
}

#[test]
fn smoothness_at_the_knots_is_as_documented() {
    // Quintic spline: C⁴ at R = 1, 2, 3 (derivatives 1–4 continuous, the 5th jumps).
    // Wendland C2 at its support R = 2: (1 − q)⁴ vanishes to third order, so K', K'', K'''
    // are continuous there; Wendland C4: (1 − q)⁶, continuous to the fifth.
    let q = QuinticSpline;
    for knot in [1.0, 2.0, 3.0] {
        for n in 1..=4 {
            let jump = derivative_jump(&q, knot, n);
            assert!(jump < 1.0, "quintic K^({n}) jumps by {jump} at {knot}");
        }
        // The fifth derivative jumps by 5!·15, 5!·6 and 5! at R = 1, 2, 3.
        let fifth = derivative_jump(&q, knot, 5);
        assert!(
            fifth > 50.0,
            "quintic K^(5) should jump at {knot}, got {fifth}"
        );
    }
    for (k, smooth) in [
        (&WendlandC2 as &dyn SmoothingKernel, 3usize),
        (&WendlandC4, 5),
    ] {
        for n in 1..=smooth {
            let jump = derivative_jump(k, 2.0, n);
            assert!(
                jump < 1.0,
                "{} K^({n}) jumps by {jump} at the support",
                k.name()
            );
        }
    }
    // Values at the centre: K(0) = 1 for both Wendland kernels, 66 for the quintic.
    assert_eq!(WendlandC2.shape(0.0), 1.0);
    assert_eq!(WendlandC4.shape(0.0), 1.0);
    assert_eq!(QuinticSpline.shape(0.0), 66.0);
}
