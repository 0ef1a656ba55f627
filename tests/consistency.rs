//! Consistency row sums (paper eqs. 7–9) of assembled operators, and the b scan.
//!
//! With the gradient taken with respect to the target (crate docs):
//! (8) `Σ_j G_a[i,j] = 0`, (9) `Σ_j (x_j − x_i)_r G_a[i,j] = δ_ar`.
//!
//! - on a uniform 1-D staggered lattice (8) holds to round-off on interior rows, by
//!   mirror symmetry, for every b;
//! - where the (9) residual vanishes (a root found by the scan) G differentiates
//!   linear functions exactly on interior rows;
//! - boundary rows, whose support is cut by the end of the lattice, violate both;
//! - `interior_rows` marks exactly the rows whose support ball fits in the source box;
//! - `scan` roots are sign changes of the signed (9) residual, its intervals hold only
//!   admissible samples;
//! - the first root for the staggered cubic spline is the nearest-neighbour stencil,
//!   the staggered central difference `(f(x + Δx/2) − f(x − Δx/2)) / Δx`.

use sph_op::kernel::KernelKind;
use sph_op::neighbours::brute_force_pairs;
use sph_op::operator::{
    gradient_residuals, interior_rows, OperatorBuilder, ResidualStats, SparseMatrix,
};
use sph_op::particles::{Arrangement, Component, Layout, ParticleSet, Polarization};
use sph_op::scan::{patch_residuals, scan, ScanConfig, ScanResult, SmoothingLength};

const CUBIC: KernelKind = KernelKind::Cubic;
const GAUSSIAN: KernelKind = KernelKind::Gaussian { sigma: 4.0 };

fn staggered(cells: usize, dx: f64, origin: f64) -> Arrangement {
    Arrangement::lattice(
        Layout::Staggered,
        Polarization::OneD,
        &[cells],
        dx,
        &[origin],
    )
    .unwrap()
}

/// (target, source, axis) of every derivative the curl terms of `pol` take.
fn derivatives(pol: Polarization) -> Vec<(Component, Component, usize)> {
    sph_op::maxwell::e_terms(pol)
        .iter()
        .chain(sph_op::maxwell::h_terms(pol))
        .map(|t| (t.target, t.source, t.axis))
        .collect()
}

/// Matrix–vector product of a CSR matrix.
fn matvec(m: &SparseMatrix, x: &[f64]) -> Vec<f64> {
    m.outer_iterator()
        .map(|row| row.iter().map(|(j, v)| v * x[j]).sum())
        .collect()
}

/// Upper bound of |signed (9) residual| at a root `r` located to within 5e-7 (the scan
/// bisects to an interval of 1e-6 and returns its midpoint; `Auto` bisects finer): the
/// residual is monotone across the bracket, so it is bounded by its values at r ± 1e-6.
fn residual_bound_at_root(kernel: KernelKind, layout: Layout, dim: usize, r: f64) -> f64 {
    let d = |x: f64| patch_residuals(kernel, layout, dim, x).unwrap().diagonal;
    d(r - 1e-6).abs().max(d(r + 1e-6).abs())
}

#[test]
fn zeroth_gradient_condition_is_round_off_on_interior_rows_of_a_staggered_lattice() {
    // Δx = 1, origin 0: coordinates are exact (integers and half-integers), so the
    // mirror pairs cancel to the round-off of the summation.
    let arr = staggered(60, 1.0, 0.0);
    let (e, h) = (arr.set(Component::Ex), arr.set(Component::Hy));
    for kind in [CUBIC, GAUSSIAN] {
        let k = kind.kernel();
        for ratio in [0.3, 0.45, 0.6, 0.92, 1.2, 1.7, 2.5] {
            let builder = OperatorBuilder::new(k.as_ref(), ratio);
            for (target, source) in [(e, h), (h, e)] {
                let g = builder.gradient(target, source, &[0]);
                let res = gradient_residuals(&g.matrices[0], 0, target, source);
                let interior = interior_rows(target, source, builder.radius());
                let n_int = interior.iter().filter(|&&x| x).count();
                assert!(
                    n_int > 30,
                    "{} b = {ratio}: {n_int} interior rows",
                    kind.name()
                );
                for (i, row) in g.matrices[0].outer_iterator().enumerate() {
                    if !interior[i] {
                        continue;
                    }
                    let abs_sum: f64 = row.data().iter().map(|v| v.abs()).sum();
                    assert!(abs_sum > 0.0);
                    assert!(
                        res.order0[i].abs() <= 1e-15 * abs_sum.max(1.0),
                        "{} b = {ratio} row {i}: (8) residual {:e} (Σ|G| = {abs_sum})",
                        kind.name(),
                        res.order0[i]
                    );
                }
                let stats = ResidualStats::from_rows(&res.order0, 1, &interior);
                assert_eq!(stats.interior_rows, n_int);
                assert_eq!(stats.boundary_rows, target.len() - n_int);
                assert!(stats.interior_max < 1e-14, "{stats:?}");
            }
        }
    }
}

#[test]
fn zeroth_gradient_condition_survives_scaling_and_shift() {
    // The same on Δx = 0.1 away from the origin; now the coordinates carry rounding of
    // relative size ε |x| / Δx ≈ 1e-14, which bounds the residual relative to Σ|G|.
    let arr = staggered(60, 0.1, 3.7);
    let (e, h) = (arr.set(Component::Ex), arr.set(Component::Hy));
    for kind in [CUBIC, GAUSSIAN] {
        let k = kind.kernel();
        let builder = OperatorBuilder::new(k.as_ref(), 0.092);
        let g = builder.gradient(e, h, &[0]);
        let res = gradient_residuals(&g.matrices[0], 0, e, h);
        let interior = interior_rows(e, h, builder.radius());
        for (i, row) in g.matrices[0].outer_iterator().enumerate() {
            if interior[i] {
                let abs_sum: f64 = row.data().iter().map(|v| v.abs()).sum();
                assert!(res.order0[i].abs() <= 1e-12 * abs_sum, "row {i}");
            }
        }
    }
}

/// The roots of the (9) residual for a layout from a scan over [0.3, 1.5].
fn scan_roots(kernel: KernelKind, layout: Layout, dim: usize) -> Vec<f64> {
    let cfg = ScanConfig {
        dim,
        kernel,
        layout,
        from: 0.3,
        to: 1.5,
        step: 0.01,
        tol: 1e-2,
    };
    scan(&cfg).unwrap().roots.grad1
}

/// Checks `(G_a f)_i = c_a` on interior rows for `f = c0 + c·x` and every derivative of
/// the curl terms, with G assembled at b = ratio · Δx.
fn assert_linear_exact(
    kernel: KernelKind,
    layout: Layout,
    pol: Polarization,
    ratio: f64,
    bound: f64,
) {
    let dim = pol.dim();
    let dx = 0.1;
    let cells = vec![30; dim];
    let origin: Vec<f64> = (0..dim).map(|a| 2.0 - 1.3 * a as f64).collect();
    let arr = Arrangement::lattice(layout, pol, &cells, dx, &origin).unwrap();
    let k = kernel.kernel();
    let builder = OperatorBuilder::new(k.as_ref(), ratio * dx);
    let coef = [3.0, -1.5, 0.0];
    let c0 = -2.0;
    for (t, s, axis) in derivatives(pol) {
        let (target, source) = (arr.set(t), arr.set(s));
        let f: Vec<f64> = (0..source.len())
            .map(|j| {
                let q = source.position(j);
                c0 + (0..dim).map(|a| coef[a] * q[a]).sum::<f64>()
            })
            .collect();
        let g = builder.gradient(target, source, &[axis]);
        let df = matvec(&g.matrices[0], &f);
        let interior = interior_rows(target, source, builder.radius());
        let n_int = interior.iter().filter(|&&x| x).count();
        assert!(n_int > 0, "no interior rows");
        // (G f)_i − c_a = Σ_r c_r res9_{i,r} + f(x_i) res8_i; res9 ≤ bound on the
        // diagonal and 0 by symmetry off it, res8 is round-off.
        let tol = coef.iter().map(|c| c.abs()).sum::<f64>() * bound + 1e-10;
        for i in (0..target.len()).filter(|&i| interior[i]) {
            assert!(
                (df[i] - coef[axis]).abs() <= tol,
                "{} {} b/Δx = {ratio}: ∂_{axis} of {}→{} at row {i}: {} vs {} (tol {tol:e})",
                kernel.name(),
                layout.name(),
                s.name(),
                t.name(),
                df[i],
                coef[axis]
            );
        }
    }
}

#[test]
fn linear_functions_are_differentiated_exactly_at_the_scan_roots_1d() {
    let roots = scan_roots(CUBIC, Layout::Staggered, 1);
    assert!(!roots.is_empty());
    for r in roots {
        let bound = residual_bound_at_root(CUBIC, Layout::Staggered, 1, r);
        assert!(bound < 1e-4, "root {r}: residual bound {bound}");
        assert_linear_exact(CUBIC, Layout::Staggered, Polarization::OneD, r, bound);
    }
}

#[test]
fn linear_functions_are_differentiated_exactly_at_the_automatic_b_2d() {
    for (kernel, layout) in [
        (CUBIC, Layout::Yee),
        (CUBIC, Layout::Collocated),
        (GAUSSIAN, Layout::Collocated),
    ] {
        let r = SmoothingLength::Auto.ratio(kernel, layout, 2).unwrap();
        let bound = residual_bound_at_root(kernel, layout, 2, r);
        assert!(bound < 1e-4, "root {r}: residual bound {bound}");
        assert_linear_exact(kernel, layout, Polarization::TMz, r, bound);
        assert_linear_exact(kernel, layout, Polarization::TEz, r, bound);
    }
}

#[test]
fn linear_functions_are_not_differentiated_exactly_away_from_a_root() {
    // The check above is not vacuous: at b/Δx = 0.6 (between roots, (9) residual 0.74
    // on the scan) the staggered cubic operator misses ∂x/∂x = 1 on interior rows.
    let d = patch_residuals(CUBIC, Layout::Staggered, 1, 0.6)
        .unwrap()
        .diagonal;
    assert!(d.abs() > 0.1);
    let arr = staggered(30, 0.1, 0.0);
    let (e, h) = (arr.set(Component::Ex), arr.set(Component::Hy));
    let k = CUBIC.kernel();
    let builder = OperatorBuilder::new(k.as_ref(), 0.06);
    let g = builder.gradient(e, h, &[0]);
    let x: Vec<f64> = h.axis(0).to_vec();
    let df = matvec(&g.matrices[0], &x);
    let interior = interior_rows(e, h, builder.radius());
    for i in (0..e.len()).filter(|&i| interior[i]) {
        assert!((df[i] - (1.0 + d)).abs() < 1e-10, "row {i}: {}", df[i]);
    }
}

#[test]
fn boundary_rows_have_larger_residuals_than_interior_rows() {
    let arr = staggered(40, 1.0, 0.0);
    let (e, h) = (arr.set(Component::Ex), arr.set(Component::Hy));
    for kind in [CUBIC, GAUSSIAN] {
        let k = kind.kernel();
        for ratio in [0.6, 0.92, 1.0, 1.3] {
            let builder = OperatorBuilder::new(k.as_ref(), ratio);
            // E row 0 (x = 0) always misses the H source at −Δx/2; H row 0 (x = Δx/2)
            // misses the E source at −Δx only when it is in the support. Otherwise the
            // cut ball holds no missing lattice site and the row is exact.
            let mut cases = vec![(e, h)];
            if builder.radius() > 1.5 {
                cases.push((h, e));
            }
            for (target, source) in cases {
                let g = builder.gradient(target, source, &[0]);
                let res = gradient_residuals(&g.matrices[0], 0, target, source);
                let interior = interior_rows(target, source, builder.radius());
                let s8 = ResidualStats::from_rows(&res.order0, 1, &interior);
                let s9 = ResidualStats::from_rows(&res.order1, 1, &interior);
                let what = format!("{} b = {ratio}", kind.name());
                assert!(s8.boundary_rows > 0 && s8.interior_rows > 0, "{what}");
                // (8): a row with missing sources on one side sums W' terms that no
                // longer cancel: far above round-off, which bounds the interior rows.
                assert!(s8.interior_max < 1e-14, "{what}: {s8:?}");
                assert!(s8.boundary_max > 1e-3, "{what}: {s8:?}");
                assert!(s8.boundary_rms > s8.interior_rms, "{what}: {s8:?}");
                // (9): likewise, wherever the interior rows nearly satisfy it.
                if s9.interior_max < 0.05 {
                    assert!(s9.boundary_max > 10.0 * s9.interior_max, "{what}: {s9:?}");
                    assert!(s9.boundary_max > 1e-3, "{what}: {s9:?}");
                }
            }
        }
    }
}

#[test]
fn first_row_sees_half_of_the_first_moment() {
    // E row 0 at x = 0 has H sources only at x > 0, the mirror half of an interior
    // row's stencil: its (9) sum is half the interior one, so at a root (interior sum 1)
    // its residual is −1/2, and its (8) sum is Σ_j |W'(x_j)| V_j > 0.
    let arr = staggered(40, 1.0, 0.0);
    let (e, h) = (arr.set(Component::Ex), arr.set(Component::Hy));
    let k = CUBIC.kernel();
    let builder = OperatorBuilder::new(k.as_ref(), 1.0);
    let g = builder.gradient(e, h, &[0]);
    let res = gradient_residuals(&g.matrices[0], 0, e, h);
    let interior = interior_rows(e, h, builder.radius());
    let mid = e.len() / 2;
    assert!(interior[mid] && !interior[0]);
    let interior_sum = res.order1[mid] + 1.0;
    assert!((res.order1[0] + 1.0 - 0.5 * interior_sum).abs() < 1e-14);
    assert!((res.order1[0] + 0.5).abs() < 1e-12, "{}", res.order1[0]);
    let want: f64 = (0..h.len())
        .map(|j| -k.radial_derivative(h.axis(0)[j], 1.0, 1))
        .sum();
    assert!((res.order0[0] - want).abs() < 1e-14);
    assert!(res.order0[0] > 0.5);
}

/// Number of points `o + k` (k ∈ ℤ) with |o + k| < rho.
fn lattice_count_1d(offset: f64, rho: f64) -> usize {
    (-100i64..=100)
        .filter(|&k| (offset + k as f64).abs() < rho)
        .count()
}

#[test]
fn interior_rows_are_exactly_those_whose_ball_fits_in_the_source_box_1d() {
    // Δx = 0.25 and radii on multiples of Δx/4: every quantity is exact in binary, so
    // the expected mask is computed in integers (units of Δx/2), ties included (a ball
    // touching the box edge is inside: the search is strict, the point on the sphere
    // is not a neighbour).
    let n = 20usize;
    let dx = 0.25;
    let arr = staggered(n, dx, 0.0);
    let (e, h) = (arr.set(Component::Ex), arr.set(Component::Hy));
    for quarter in 1..=24 {
        let radius = quarter as f64 * dx / 4.0;
        let rho2 = quarter as f64 / 2.0; // radius in units of Δx/2
        for (target, source, t_off, s_lo, s_hi) in [
            (e, h, 0i64, 1i64, 2 * n as i64 - 1),
            (h, e, 1, 0, 2 * n as i64),
        ] {
            let mask = interior_rows(target, source, radius);
            assert_eq!(mask.len(), target.len());
            let pairs = brute_force_pairs(target, source, radius);
            // Neighbours of a row on the infinite lattice (source offset relative to
            // the target is ½ Δx for E ← H and H ← E alike).
            let full = lattice_count_1d(0.5, radius / dx);
            for (i, &inside) in mask.iter().enumerate() {
                let p2 = 2 * i as i64 + t_off; // position in units of Δx/2
                let want = p2 as f64 - rho2 >= s_lo as f64 && p2 as f64 + rho2 <= s_hi as f64;
                assert_eq!(
                    inside,
                    want,
                    "radius {radius}, row {i} at {}",
                    p2 as f64 / 2.0 * dx
                );
                if inside {
                    assert_eq!(pairs.row(i).len(), full, "interior row {i} misses sources");
                }
            }
        }
    }
}

#[test]
fn interior_rows_are_exactly_those_whose_ball_fits_in_the_source_box_2d() {
    let n = 12usize;
    let dx = 0.5;
    let arr =
        Arrangement::lattice(Layout::Yee, Polarization::TMz, &[n, n], dx, &[-1.0, 2.0]).unwrap();
    let sets = [Component::Ez, Component::Hx, Component::Hy];
    for radius in [0.25, 0.5, 0.75, 1.0, 1.3, 1.75, 2.0] {
        for &t in &sets {
            for &s in &sets {
                let (target, source) = (arr.set(t), arr.set(s));
                let (lo, hi) = source.bounds().unwrap();
                let mask = interior_rows(target, source, radius);
                let pairs = brute_force_pairs(target, source, radius);
                let full = (0..target.len()).map(|i| pairs.row(i).len()).max().unwrap();
                for (i, &inside) in mask.iter().enumerate() {
                    let p = target.position(i);
                    let want = (0..2).all(|a| p[a] - radius >= lo[a] && p[a] + radius <= hi[a]);
                    assert_eq!(
                        inside,
                        want,
                        "{}<-{} r {radius} row {i}",
                        t.name(),
                        s.name()
                    );
                    if inside {
                        assert_eq!(pairs.row(i).len(), full);
                    }
                }
            }
        }
    }
}

#[test]
fn interior_rows_of_an_empty_source_are_all_boundary() {
    let arr = staggered(5, 1.0, 0.0);
    let empty = ParticleSet::new(vec![vec![]], vec![]);
    assert!(interior_rows(arr.set(Component::Ex), &empty, 1.0)
        .iter()
        .all(|&x| !x));
}

fn scan_cfg(dim: usize, kernel: KernelKind, layout: Layout, tol: f64) -> ScanConfig {
    ScanConfig {
        dim,
        kernel,
        layout,
        from: 0.3,
        to: 1.5,
        step: 0.02,
        tol,
    }
}

/// (8)/(9)/(7) values of a sample by condition index.
fn sample_value(s: &sph_op::scan::ScanSample, c: usize) -> f64 {
    [s.order0, s.grad0, s.grad1][c]
}

fn check_scan(res: &ScanResult) {
    let cfg = res.config;
    let diag = |r: f64| {
        patch_residuals(cfg.kernel, cfg.layout, cfg.dim, r)
            .unwrap()
            .diagonal
    };
    let what = format!("{} {} {}-D", cfg.kernel.name(), cfg.layout.name(), cfg.dim);
    // Samples: ascending, on the grid, matching patch_residuals.
    assert_eq!(
        res.samples.len(),
        ((cfg.to - cfg.from) / cfg.step).round() as usize + 1
    );
    for (k, s) in res.samples.iter().enumerate() {
        assert!((s.b_over_dx - (cfg.from + k as f64 * cfg.step)).abs() < 1e-12);
    }
    let mid = res.samples[res.samples.len() / 2];
    let p = patch_residuals(cfg.kernel, cfg.layout, cfg.dim, mid.b_over_dx).unwrap();
    assert_eq!(mid.grad1, p.grad1.interior_max);
    assert_eq!(mid.diagonal, p.diagonal);

    // Roots: ascending, inside the range, true sign changes, one per sign change of
    // the samples.
    let roots = &res.roots.grad1;
    assert!(roots.windows(2).all(|w| w[0] < w[1]), "{what}: {roots:?}");
    for &r in roots {
        assert!(r >= cfg.from && r <= cfg.to, "{what}: root {r}");
        let (a, b) = (diag(r - 1e-4), diag(r + 1e-4));
        assert!(
            a * b < 0.0,
            "{what}: root {r} is not a sign change ({a:e}, {b:e})"
        );
    }
    let changes = res
        .samples
        .windows(2)
        .filter(|w| w[0].diagonal * w[1].diagonal < 0.0)
        .count();
    let zeros = res.samples.iter().filter(|s| s.diagonal == 0.0).count();
    assert_eq!(roots.len(), changes + zeros, "{what}: {roots:?}");

    // Intervals: ascending, disjoint, inside the range; every sample inside an interval
    // is admissible, every admissible sample is inside one; refined ends are crossings.
    let lists = [
        &res.intervals.order0,
        &res.intervals.grad0,
        &res.intervals.grad1,
    ];
    for (c, list) in lists.into_iter().enumerate() {
        let value = |r: f64| {
            let p = patch_residuals(cfg.kernel, cfg.layout, cfg.dim, r).unwrap();
            [p.order0, p.grad0, p.grad1][c].interior_max
        };
        for w in list.windows(2) {
            assert!(w[0][1] < w[1][0], "{what} condition {c}: {list:?}");
        }
        for &[lo, hi] in list.iter() {
            assert!(
                cfg.from <= lo && lo <= hi && hi <= cfg.to,
                "{what}: [{lo}, {hi}]"
            );
            if lo > cfg.from {
                assert!(value(lo - 1e-4) > cfg.tol, "{what} condition {c}: lo {lo}");
            }
            if hi < cfg.to {
                assert!(value(hi + 1e-4) > cfg.tol, "{what} condition {c}: hi {hi}");
            }
        }
        for s in &res.samples {
            let inside = list
                .iter()
                .any(|&[lo, hi]| lo <= s.b_over_dx && s.b_over_dx <= hi);
            let ok = sample_value(s, c) <= cfg.tol;
            assert_eq!(
                inside,
                ok,
                "{what} condition {c}: sample {} value {:e}",
                s.b_over_dx,
                sample_value(s, c)
            );
        }
    }
}

#[test]
fn scan_roots_are_sign_changes_and_intervals_hold_admissible_samples() {
    for (dim, kernel, layout, tol) in [
        (1, CUBIC, Layout::Staggered, 1e-2),
        (1, CUBIC, Layout::Staggered, 1e-4),
        (1, GAUSSIAN, Layout::Staggered, 1e-3),
        (2, CUBIC, Layout::Yee, 1e-2),
        (2, GAUSSIAN, Layout::Collocated, 1e-3),
    ] {
        let res = scan(&scan_cfg(dim, kernel, layout, tol)).unwrap();
        check_scan(&res);
    }
}

#[test]
fn scan_reports_a_root_on_the_last_sample() {
    // The staggered cubic (9) residual vanishes exactly at b/Δx = 1 (the B-spline
    // reproduces linear functions at h = Δx); a sweep ending there must report it.
    let d = patch_residuals(CUBIC, Layout::Staggered, 1, 1.0)
        .unwrap()
        .diagonal;
    assert!(d.abs() < 1e-14, "{d}");
    for (from, to, step) in [(0.5, 1.0, 0.05), (0.9, 1.1, 0.05), (1.0, 1.0, 0.1)] {
        let cfg = ScanConfig {
            dim: 1,
            kernel: CUBIC,
            layout: Layout::Staggered,
            from,
            to,
            step,
            tol: 1e-2,
        };
        let roots = scan(&cfg).unwrap().roots.grad1;
        assert!(
            roots.iter().any(|r| (r - 1.0).abs() < 1e-6),
            "[{from}, {to}] step {step}: roots {roots:?}"
        );
    }
}

/// b/Δx of the nearest-neighbour root of the staggered cubic: only the sources at
/// ±Δx/2 are in the support 2b when 0.25 < b/Δx < 0.75, so (9) reads
/// 2 · (Δx/2) · Δx · |W'(Δx/2)| = 1. With R = Δx/(2b) ∈ (1, 2) (b/Δx < ½),
/// |W'| = (2 − R)²/(2b²) and Δx/b = 2R give 2R²(2 − R)² = 1, R = 1 + √(1 − 1/√2).
/// For ½ ≤ b/Δx < ¾ (R ∈ (⅔, 1]) the left side 8R³ − 6R⁴ is increasing and ≥ 32/27 > 1,
/// so this is the only root in (0.25, 0.75).
fn nearest_neighbour_root() -> f64 {
    let r = 1.0 + (1.0 - 1.0 / 2f64.sqrt()).sqrt();
    0.5 / r
}

#[test]
fn nearest_neighbour_root_is_the_first_root_of_the_staggered_cubic() {
    let rho = nearest_neighbour_root();
    assert!(rho > 0.25 && rho < 0.75);
    let auto = SmoothingLength::Auto
        .ratio(CUBIC, Layout::Staggered, 1)
        .unwrap();
    assert!((auto - rho).abs() <= 1e-6, "auto {auto} vs {rho}");
    let roots = scan_roots(CUBIC, Layout::Staggered, 1);
    assert!((roots[0] - rho).abs() <= 1e-6, "{roots:?} vs {rho}");
    let d = patch_residuals(CUBIC, Layout::Staggered, 1, rho)
        .unwrap()
        .diagonal;
    assert!(d.abs() < 1e-13, "(9) residual at the analytic root: {d:e}");
}

#[test]
fn nearest_neighbour_root_reproduces_the_staggered_central_difference() {
    let dx = 0.25;
    let n = 16;
    let arr = staggered(n, dx, -1.0);
    let (e, h) = (arr.set(Component::Ex), arr.set(Component::Hy));
    let k = CUBIC.kernel();
    let builder = OperatorBuilder::new(k.as_ref(), nearest_neighbour_root() * dx);
    let tol = 1e-12 / dx;
    // E ← H: E row i at iΔx sees H j = i − 1 at (i − ½)Δx and H j = i at (i + ½)Δx.
    let g = builder.gradient(e, h, &[0]);
    let m = &g.matrices[0];
    for (i, row) in m.outer_iterator().enumerate() {
        let entries: Vec<(usize, f64)> = row.iter().map(|(j, v)| (j, *v)).collect();
        let mut want = Vec::new();
        if i > 0 {
            want.push((i - 1, -1.0 / dx));
        }
        if i < n {
            want.push((i, 1.0 / dx));
        }
        assert_eq!(entries.len(), want.len(), "E row {i}: {entries:?}");
        for ((j, v), (wj, wv)) in entries.iter().zip(&want) {
            assert_eq!(j, wj, "E row {i}");
            assert!((v - wv).abs() <= tol, "E row {i}: {v} vs {wv}");
        }
    }
    // H ← E: H row i at (i + ½)Δx sees E i and E i + 1, every row both.
    let g = builder.gradient(h, e, &[0]);
    for (i, row) in g.matrices[0].outer_iterator().enumerate() {
        let entries: Vec<(usize, f64)> = row.iter().map(|(j, v)| (j, *v)).collect();
        assert_eq!(entries.len(), 2, "H row {i}: {entries:?}");
        assert_eq!(entries[0].0, i);
        assert_eq!(entries[1].0, i + 1);
        assert!((entries[0].1 + 1.0 / dx).abs() <= tol);
        assert!((entries[1].1 - 1.0 / dx).abs() <= tol);
    }
    // Hence (G f)_i = (f(x + Δx/2) − f(x − Δx/2)) / Δx for any f.
    let f: Vec<f64> = h.axis(0).iter().map(|x| (1.3 * x).sin()).collect();
    let df = matvec(m, &f);
    for (i, (&x, &dfi)) in e.axis(0).iter().zip(&df).enumerate() {
        let cd = ((1.3 * (x + dx / 2.0)).sin() - (1.3 * (x - dx / 2.0)).sin()) / dx;
        if i > 0 && i < n {
            assert!((dfi - cd).abs() < 1e-12, "row {i}");
        }
    }
}

/// The roots and the paper-matching interval printed in the README's consistency
/// table (section "Consistency scan: admissible b"), recomputed on a narrow window
/// around each with the README's step (0.005) and tolerance (1e-2). Roots are printed
/// to 6 decimals and bisected to 1e-6; interval ends to 4 significant digits.
#[test]
fn readme_consistency_table_roots_are_what_the_scan_finds() {
    let window = |dim, kernel, layout, around: f64| {
        scan(&ScanConfig {
            dim,
            kernel,
            layout,
            from: around - 0.015,
            to: around + 0.015,
            step: 0.005,
            tol: 1e-2,
        })
        .unwrap()
    };
    for (dim, kernel, layout, readme_root) in [
        (1, CUBIC, Layout::Staggered, 0.324424),
        (1, GAUSSIAN, Layout::Staggered, 0.275397),
        (2, CUBIC, Layout::Collocated, 0.452981),
        (2, GAUSSIAN, Layout::Collocated, 0.385958),
        (2, CUBIC, Layout::Yee, 0.288165),
        (2, GAUSSIAN, Layout::Yee, 0.229660),
        // The README's kernel list: first roots of the Wendland and quintic kernels.
        (1, KernelKind::WendlandC2, Layout::Staggered, 0.348484),
        (2, KernelKind::WendlandC2, Layout::Yee, 0.306886),
        (1, KernelKind::WendlandC4, Layout::Staggered, 0.405532),
        (2, KernelKind::WendlandC4, Layout::Yee, 0.351434),
        (1, KernelKind::Quintic, Layout::Staggered, 0.270524),
        (2, KernelKind::Quintic, Layout::Yee, 0.233659),
    ] {
        let roots = window(dim, kernel, layout, readme_root).roots.grad1;
        assert!(
            roots.iter().any(|r| (r - readme_root).abs() <= 1.5e-6),
            "{} {} {dim}-D: README root {readme_root}, scan finds {roots:?}",
            kernel.name(),
            layout.name()
        );
    }
    // The paper's Gaussian 2-D value b = 0.385 Δx lies in the collocated (9) interval
    // [0.3845, 0.3874] of the README.
    let res = window(2, GAUSSIAN, Layout::Collocated, 0.385958);
    let near = |a: f64, b: f64| (a - b).abs() <= 5e-5 + 1e-6;
    assert!(
        res.intervals
            .grad1
            .iter()
            .any(|&[lo, hi]| near(lo, 0.3845) && near(hi, 0.3874) && lo <= 0.385 && 0.385 <= hi),
        "collocated Gaussian (9) intervals {:?}",
        res.intervals.grad1
    );
}
