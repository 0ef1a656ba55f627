//! Numerical dispersion from the assembled lattice operators ([`LatticeSymbol`]).
//!
//! With b = "auto" only nearest neighbours fall in the support and the SPH operators
//! are Yee's staggered differences, so the leapfrog dispersion must be Yee's:
//! `sin(ω dt/2) = (c dt/Δx) sin(k Δx/2)` in 1-D and
//! `sin²(ω dt/2) = (c dt/Δx)² (sin²(k_x Δx/2) + sin²(k_y Δx/2))` in 2-D.

use sph_op::analysis::{BSpec, Geometry, LatticeSymbol};
use sph_op::kernel::KernelKind;
use sph_op::particles::{Layout, Polarization};
use sph_op::scan::patch_residuals;
use sph_op::units::C0;
use std::f64::consts::PI;

const KERNELS: [KernelKind; 2] = [KernelKind::Cubic, KernelKind::Gaussian { sigma: 4.0 }];

fn auto_symbol(geometry: Geometry, kernel: KernelKind) -> LatticeSymbol {
    let r = BSpec::Root(1)
        .resolve(kernel, geometry.layout, geometry.dim())
        .expect("auto b");
    LatticeSymbol::new(geometry, kernel, r)
}

#[test]
fn yee_equivalent_1d_operator_has_the_yee_dispersion_relation() {
    let g = Geometry::new(Polarization::OneD, Layout::Staggered);
    for kernel in KERNELS {
        let sym = auto_symbol(g, kernel);
        let dx = sym.dx;
        // The lattice limit is c dt/Δx = 1.
        let dt_max = sym.dt_max(65);
        assert!(
            (C0 * dt_max / dx - 1.0).abs() < 1e-9,
            "{}",
            C0 * dt_max / dx
        );
        for q in [0.3, 0.9, 0.99] {
            let dt = q * dt_max;
            let s = C0 * dt / dx;
            for ppw in [2.5, 4.0, 10.0, 20.0, 80.0] {
                let k = 2.0 * PI / (ppw * dx);
                let p = sym.point(ppw, 0.0, dt);
                let omega = p.leapfrog * k * C0;
                let lhs = (omega * dt / 2.0).sin();
                let rhs = s * (k * dx / 2.0).sin();
                assert!(
                    (lhs - rhs).abs() < 1e-10,
                    "{} q={q} ppw={ppw}: {lhs} vs {rhs}",
                    kernel.name()
                );
                // Semi-discrete: ω = (2c/Δx) sin(kΔx/2).
                let semi = 2.0 / dx * (k * dx / 2.0).sin() / k;
                assert!((p.semi_discrete - semi).abs() < 1e-10);
            }
        }
    }
}

#[test]
fn yee_equivalent_2d_operator_has_the_2d_yee_dispersion_relation() {
    let g = Geometry::new(Polarization::TMz, Layout::Yee);
    for kernel in KERNELS {
        let sym = auto_symbol(g, kernel);
        let dx = sym.dx;
        let dt_max = sym.dt_max(65);
        assert!(
            (C0 * dt_max / dx - 0.5f64.sqrt()).abs() < 1e-9,
            "{}",
            C0 * dt_max / dx
        );
        let dt = 0.9 * dt_max;
        let s = C0 * dt / dx;
        for theta in [0.0, 0.3, PI / 4.0, 1.2] {
            for ppw in [3.0, 10.0, 40.0] {
                let k = 2.0 * PI / (ppw * dx);
                let (kx, ky) = (k * f64::cos(theta), k * f64::sin(theta));
                let p = sym.point(ppw, theta, dt);
                let lhs = (p.leapfrog * k * C0 * dt / 2.0).sin().powi(2);
                let rhs = s * s * ((kx * dx / 2.0).sin().powi(2) + (ky * dx / 2.0).sin().powi(2));
                assert!(
                    (lhs - rhs).abs() < 1e-10,
                    "θ={theta} ppw={ppw}: {lhs} vs {rhs}"
                );
            }
        }
    }
}

/// A b that misses condition (9) by a factor (1 + ρ) on every interior row scales both
/// derivatives by (1 + ρ): the phase velocity tends to (1 + ρ) c, not c, as the
/// resolution grows. This is why the error of such a b does not converge.
#[test]
fn inconsistent_b_converges_to_the_wrong_speed() {
    for (g, b) in [
        (Geometry::new(Polarization::OneD, Layout::Staggered), 0.6),
        (Geometry::new(Polarization::TMz, Layout::Yee), 0.6),
        (Geometry::new(Polarization::OneD, Layout::Staggered), 1.2),
    ] {
        let kernel = KernelKind::Cubic;
        let rho = patch_residuals(kernel, g.layout, g.dim(), b)
            .expect("patch")
            .diagonal;
        let sym = LatticeSymbol::new(g, kernel, b);
        let p = sym.point(2000.0, 0.0, 1e-3 * sym.dt_max(33));
        assert!(
            (p.semi_discrete - (1.0 + rho)).abs() < 1e-5,
            "{} b={b}: v/c = {} vs 1 + ρ = {}",
            g.name(),
            p.semi_discrete,
            1.0 + rho
        );
    }
}

/// A consistent b converges to c at second order (the error falls 4× per doubling of
/// the resolution), whatever its width.
#[test]
fn consistent_b_converges_at_second_order() {
    let g = Geometry::new(Polarization::OneD, Layout::Staggered);
    for b in [BSpec::Root(1), BSpec::Root(2)] {
        let r = b.resolve(KernelKind::Cubic, g.layout, 1).expect("root");
        let sym = LatticeSymbol::new(g, KernelKind::Cubic, r);
        let e = |ppw: f64| (sym.point(ppw, 0.0, 1e-6 * sym.dt_max(33)).semi_discrete - 1.0).abs();
        let ratio = e(40.0) / e(80.0);
        assert!((ratio - 4.0).abs() < 0.05, "b = {r}: ratio {ratio}");
    }
}

#[test]
fn nonzeros_per_cell_of_the_yee_stencil() {
    // 1-D: E row 2, H row 2. TMz Yee: Ez row 4, Hx row 2, Hy row 2.
    let s1 = auto_symbol(
        Geometry::new(Polarization::OneD, Layout::Staggered),
        KernelKind::Cubic,
    );
    assert_eq!(s1.nnz_per_cell(), 4);
    let s2 = auto_symbol(
        Geometry::new(Polarization::TMz, Layout::Yee),
        KernelKind::Cubic,
    );
    assert_eq!(s2.nnz_per_cell(), 8);
}
