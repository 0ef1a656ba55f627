//! The stress-matrix machinery: exact spectra against the Lanczos estimate, the
//! verdicts, the measured energy growth, the CSV, the names, SPH volumes and the long
//! run.

#[path = "common/dt_max_models.rs"]
mod dt_max_models;
use dt_max_models::{lattice_model, small_tmz_model};
use sph_op::analysis::{
    long_run, residual_roots, run_stress, stress_csv, BSpec, Geometry, LeapfrogSpectrum,
    LongRunConfig, OperatorVariant, StressConfig, STRESS_CSV_HEADER,
};
use sph_op::kernel::{CubicSpline, KernelKind};
use sph_op::maxwell::{Correction, Pairing};
use sph_op::operator::sph_volumes;
use sph_op::particles::{Arrangement, Layout, Polarization, VolumeRule};
use sph_op::scan::SmoothingLength;
use sph_op::stepper::stable_dt;

/// `dt_max` at most the exact value (to rounding, 1e-12) and within 1e-4 of it.
fn assert_certified(dt_max: f64, exact: f64, what: &str) {
    let rel = (dt_max - exact) / exact;
    println!("{what}: dt_max {dt_max:.12e}, dense {exact:.12e}, relative {rel:.2e}");
    assert!(
        rel <= 1e-12,
        "{what}: dt_max {dt_max:e} above the exact {exact:e}"
    );
    assert!(
        rel >= -1e-4,
        "{what}: dt_max {dt_max:e} more than 1e-4 below {exact:e}"
    );
}

/// The two-sided Lanczos enclosure against dense eigen-solves on small sets whose
/// operators differ: lattices of both kernel widths, a jittered set (skew pairing),
/// PEC walls, and a dielectric object (material-scaled pair and weights).
#[test]
fn dt_max_is_never_above_the_dense_value_and_within_1e_4() {
    let scene = small_tmz_model;
    let cases = [
        ("lattice, nearest", "[kernel]\nb = \"auto\""),
        ("lattice, wide", "[kernel]\nb = 0.902892"),
        (
            "jitter 0.2, skew pairing",
            "jitter = 0.2\n[kernel]\nb = 1.2\npairing = \"skew\"",
        ),
        (
            "pec walls",
            "[kernel]\nb = 1.2\n[boundary]\nx = \"pec\"\ny = \"pec\"",
        ),
        (
            "dielectric",
            "[kernel]\nb = \"auto\"\n[[object]]\nshape = \"circle\"\ncenter = [0.6, 0.5]\n\
             radius = 0.2\neps_r = 4.0\nmu_r = 1.5",
        ),
    ];
    for (what, body) in cases {
        let m = scene(body);
        let (ew, hw) = m.energy_weights();
        let spec = LeapfrogSpectrum::of(&m.operators, &ew, &hw);
        assert_eq!(spec.method, "symmetric", "{what}");
        let exact = spec.summary().dt_max.expect("real spectrum");
        let bounds = sph_op::stepper::lambda_bounds(&m.operators, &ew, &hw);
        println!(
            "{what}: lower {:.12e}, upper {:.12e} (norm bound {:.6e}, residual {:.2e}), {} iterations",
            bounds.lower, bounds.upper, bounds.norm_bound, bounds.residual, bounds.iterations
        );
        let method = if what == "lattice, nearest" {
            "lattice"
        } else {
            "lanczos"
        };
        assert_eq!(m.stability.method, method, "{what}");
        assert!(bounds.lower <= bounds.upper && bounds.upper <= bounds.norm_bound);
        assert_certified(m.stability.dt_max, exact, what);
        // The compression of K to a patch of a third of the side: its Ritz values are
        // Rayleigh quotients of K, never above the exact λ_max.
        let lambda_exact = (2.0 * m.operators.dt / exact).powi(2);
        let rows = m.operators.e_len().min(m.operators.h_len()) / 3;
        let (theta, iterations) = sph_op::stepper::patch_lambda_lower(&m.operators, &ew, &hw, rows);
        println!(
            "{what}: patch of {rows} rows: θ {theta:.12e} ({:.2e} below λ_max), {iterations} iterations",
            1.0 - theta / lambda_exact
        );
        assert!(theta > 0.0, "{what}: patch θ {theta:e}");
        assert!(
            theta <= lambda_exact * (1.0 + 1e-12),
            "{what}: patch θ {theta:e} above the exact λ_max {lambda_exact:e}"
        );
    }
}

/// dt_max of the TMz Yee lattice of `cells`² cells (spacing 1, vacuum) with nearest
/// neighbours (b = "auto"). The Ez nodes form an N × N grid, N = cells + 1, with Hx,
/// Hy on the edges between them, and the operators are Yee's central differences:
/// K on Ez is `(c dt)²` times the Laplacian of the grid graph, whose eigenvalues are
/// sums of those of the path graph on N nodes, `2 − 2 cos(π k / N)`, k = 0..N − 1
/// (the free-end second difference). So `λ_max = (c dt)² · 2 (2 + 2 cos(π/N))` and
/// `dt_max = 2 dt / √λ_max = 1 / (c √2 cos(π / 2N))`. The SPH entries are those
/// differences to the residual of condition (9) at the automatic b (bisected to 1e-12
/// in b/Δx; about 1e-11 relative, as `sph-op build` reports), which bounds the
/// agreement with the assembled operators.
fn yee_tmz_dt_max(cells: usize) -> f64 {
    let n = (cells + 1) as f64;
    1.0 / (sph_op::units::C0 * 2f64.sqrt() * (std::f64::consts::PI / (2.0 * n)).cos())
}

#[test]
fn yee_tmz_closed_form_is_the_dense_dt_max() {
    let b = SmoothingLength::Auto
        .ratio(KernelKind::Cubic, Layout::Yee, 2)
        .expect("auto b");
    for cells in [6, 11] {
        let m = lattice_model(Polarization::TMz, Layout::Yee, &[cells, cells], b);
        let (ew, hw) = m.energy_weights();
        let spec = LeapfrogSpectrum::of(&m.operators, &ew, &hw);
        let dense = spec.summary().dt_max.expect("real spectrum");
        let closed = yee_tmz_dt_max(cells);
        println!("TMz {cells}²: dense {dense:.15e}, closed form {closed:.15e}");
        assert!(
            (dense - closed).abs() <= 1e-10 * closed,
            "{cells}²: dense {dense:e}, closed form {closed:e}"
        );
    }
}

/// On a long lattice (TMz 512², 263 169 Ez entries: the patch is tried) the 2¹⁶-entry
/// patch proves the norm bound: dt_max is taken from the norm bound, the lower bound
/// lies within 2e-4 below it, and far fewer products of the patch than of the whole
/// side were needed. dt_max is never above the closed-form exact value, within 1e-4
/// of it and of the dt_max of the Lanczos enclosure on the whole side.
#[test]
fn a_patch_proves_the_norm_bound_on_a_long_lattice() {
    let b = SmoothingLength::Auto
        .ratio(KernelKind::Cubic, Layout::Yee, 2)
        .expect("auto b");
    let cells = 512;
    let m = lattice_model(Polarization::TMz, Layout::Yee, &[cells, cells], b);
    let (ew, hw) = m.energy_weights();
    assert_eq!(m.operators.e_len(), (cells + 1) * (cells + 1));
    let bounds = sph_op::stepper::lambda_bounds(&m.operators, &ew, &hw);
    println!(
        "TMz {cells}²: lower {:.12e}, upper {:.12e}, gap {:.2e}, {} iterations",
        bounds.lower,
        bounds.upper,
        bounds.relative_gap(),
        bounds.iterations
    );
    assert!(
        bounds.residual.is_infinite(),
        "the patch path was not taken"
    );
    assert_eq!(bounds.upper.to_bits(), bounds.norm_bound.to_bits());
    assert!(bounds.lower <= bounds.upper);
    assert!(
        bounds.relative_gap() <= 2e-4,
        "gap {:e}",
        bounds.relative_gap()
    );
    assert!(bounds.iterations < 300);
    let (theta, iterations) = sph_op::stepper::patch_lambda_lower(&m.operators, &ew, &hw, 1 << 16);
    assert_eq!(
        (theta.to_bits(), iterations),
        (bounds.lower.to_bits(), bounds.iterations)
    );
    // dt_max from the norm bound is certified; the model's, from the closed form of
    // the lattice, lies between it and the exact value.
    let dt_norm = 2.0 * m.operators.dt / bounds.norm_bound.sqrt();
    assert_certified(dt_norm, yee_tmz_dt_max(cells), "TMz 512², patch");
    assert_eq!(m.stability.method, "lattice");
    assert!(dt_norm <= m.stability.dt_max);
    assert_certified(
        m.stability.dt_max,
        yee_tmz_dt_max(cells),
        "TMz 512², closed form",
    );
    // The lower bound of the patch is below the exact λ_max.
    let lambda_exact = (2.0 * m.operators.dt / yee_tmz_dt_max(cells)).powi(2);
    assert!(
        theta <= lambda_exact * (1.0 + 1e-12),
        "patch θ {theta:e} above the exact λ_max {lambda_exact:e}"
    );
    // The whole-side enclosure: the same dt_max to 1e-4.
    let whole = sph_op::stepper::whole_side_lambda_bounds(&m.operators, &ew, &hw);
    let dt_whole = 2.0 * m.operators.dt / whole.upper.sqrt();
    println!(
        "whole side: lower {:.12e}, upper {:.12e}, {} iterations; dt_max {dt_whole:.12e} \
         vs patch {dt_norm:.12e}",
        whole.lower, whole.upper, whole.iterations
    );
    assert_certified(dt_whole, yee_tmz_dt_max(cells), "TMz 512², whole side");
    assert!(
        (dt_norm - dt_whole).abs() <= 1e-4 * dt_whole,
        "patch dt_max {dt_norm:e}, whole side {dt_whole:e}"
    );
}

/// Where the patch cannot prove the norm bound (3-D Yee 45³, 279 450 entries on the
/// smaller side, where the norm bound lies about 25 % above λ_max, so that no lower
/// bound comes within 2e-4 of it), the whole side iterates: the enclosure is bitwise
/// that of [`whole_side_lambda_bounds`](sph_op::stepper::whole_side_lambda_bounds),
/// and the patch's lower bound lies below its upper bound.
#[test]
fn without_a_proof_from_the_patch_the_whole_side_iterates() {
    let b = SmoothingLength::Auto
        .ratio(KernelKind::Cubic, Layout::Yee, 3)
        .expect("auto b");
    let m = lattice_model(Polarization::ThreeD, Layout::Yee, &[45, 45, 45], b);
    let (ew, hw) = m.energy_weights();
    let side = m.operators.e_len().min(m.operators.h_len());
    assert!(side >= 4 << 16, "{side} entries: the patch is not tried");
    let (theta, patch_iterations) =
        sph_op::stepper::patch_lambda_lower(&m.operators, &ew, &hw, 1 << 16);
    let bounds = sph_op::stepper::lambda_bounds(&m.operators, &ew, &hw);
    let whole = sph_op::stepper::whole_side_lambda_bounds(&m.operators, &ew, &hw);
    println!(
        "3-D 45³ ({side} entries): patch θ {theta:.12e} ({:.2e} below the norm bound, \
         {patch_iterations} iterations); whole side lower {:.12e}, upper {:.12e}, \
         {} iterations",
        1.0 - theta / bounds.norm_bound,
        whole.lower,
        whole.upper,
        whole.iterations
    );
    assert!(theta < (1.0 - 2e-4) * bounds.norm_bound);
    assert!(bounds.residual.is_finite(), "the patch path was taken");
    assert_eq!(
        (
            bounds.lower.to_bits(),
            bounds.upper.to_bits(),
            bounds.iterations
        ),
        (
            whole.lower.to_bits(),
            whole.upper.to_bits(),
            whole.iterations
        )
    );
    assert!(theta <= bounds.upper);
    // The model's λ_max, the closed form of the lattice, lies in the enclosure.
    assert_eq!(m.stability.method, "lattice");
    assert!(
        whole.lower <= m.stability.lambda_max
            && m.stability.lambda_max <= whole.upper * (1.0 + 2e-12),
        "closed form {:e} outside [{:e}, {:e}]",
        m.stability.lambda_max,
        whole.lower,
        whole.upper
    );
}

#[test]
fn exact_dt_max_matches_lanczos_and_the_amplification_is_sharp() {
    for (pol, layout, cells, b) in [
        (Polarization::OneD, Layout::Staggered, vec![60], 0.92),
        (Polarization::TMz, Layout::Yee, vec![12, 12], 1.2),
        (Polarization::TMz, Layout::Collocated, vec![12, 12], 0.6),
        // 3-D Yee: nearest neighbours (the first (9) root) and the second root.
        (Polarization::ThreeD, Layout::Yee, vec![5, 5, 5], 0.270183),
        (Polarization::ThreeD, Layout::Yee, vec![4, 4, 4], 0.918673),
    ] {
        let m = lattice_model(pol, layout, &cells, b);
        let (ew, hw) = m.energy_weights();
        let spec = LeapfrogSpectrum::of(&m.operators, &ew, &hw);
        assert_eq!(spec.method, "symmetric");
        let exact = spec.summary().dt_max.expect("real spectrum");
        let est = stable_dt(&m.operators, &ew, &hw, None);
        // dt_max comes from an upper bound on λ_max: never above the exact dt_max
        // (beyond rounding), and within 1e-4 of it.
        assert_certified(est.dt_max, exact, &format!("{layout:?} b = {b}"));
        assert!(spec.amplification(0.999 * exact) < 1.0 + 1e-9);
        assert!(spec.amplification(1.001 * exact) > 1.01);
        // The general (Schur) path gives the same spectrum. Not checked in 3-D: on
        // these sets it returns no spectrum (its K has the gradient fields as a null
        // space of dimension ~ the particle count); skew-adjoint 3-D pairs take the
        // symmetric path checked above.
        if pol == Polarization::ThreeD {
            continue;
        }
        let mut ops = m.operators.clone();
        // A uniform rescaling of C_HE keeps the spectrum real but puts the defect
        // (1e-8) above the skew tolerance, so the Schur path is taken.
        ops.c_he
            .data_mut()
            .iter_mut()
            .for_each(|v| *v *= 1.0 + 1e-8);
        let schur = LeapfrogSpectrum::of(&ops, &ew, &hw);
        assert_eq!(schur.method, "schur");
        let d = schur
            .summary()
            .dt_max
            .unwrap_or_else(|| panic!("{:?} {layout:?}", schur.summary()));
        assert!((d - exact).abs() / exact < 1e-5);
    }
}

#[test]
fn small_stress_matrix_has_the_expected_verdicts_and_csv() {
    let config = StressConfig {
        kernels: vec![KernelKind::Cubic],
        b: vec![BSpec::Ratio(0.92), BSpec::Root(1)],
        geometries: vec![
            Geometry::new(Polarization::OneD, Layout::Staggered),
            Geometry::new(Polarization::OneD, Layout::Same),
            Geometry::new(Polarization::TMz, Layout::Yee),
        ],
        jitter: vec![0.0, 0.2],
        variants: vec![OperatorVariant::default()],
        courant: vec![0.99, 1.01],
        steps: 1500,
        cells_1d: 40,
        cells_2d: 10,
        ..StressConfig::default()
    };
    let rows = run_stress(&config, &|_, _| {}).expect("stress");
    assert_eq!(rows.len(), 3 * 2 * 2 * 2);
    for r in &rows {
        assert!(r.note.is_empty(), "{}: {}", r.geometry, r.note);
        assert!(r.skew_defect < 1e-14);
        // Exact and estimated dt_max agree for these skew-adjoint pairs.
        assert!((r.dt_max_exact - r.dt_max_estimate).abs() / r.dt_max_exact < 1e-4);
        if r.courant < 1.0 {
            assert_eq!(r.verdict, "ok", "{r:?}");
            assert!(r.measured_growth_per_1000.abs() < 1e-12);
        } else {
            assert_eq!(r.verdict, "exponential");
            assert!(r.predicted_growth_per_1000 > 1e3);
            assert!(r.measured_growth_per_1000 > 1.0);
        }
    }
    let csv = stress_csv(&rows);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(STRESS_CSV_HEADER));
    assert_eq!(lines.count(), rows.len());
    let cols = STRESS_CSV_HEADER.split(',').count();
    assert!(csv.lines().all(|l| l.split(',').count() >= cols));
}

#[test]
fn auto_without_a_root_is_reported_not_run() {
    let config = StressConfig {
        kernels: vec![KernelKind::Gaussian { sigma: 4.0 }],
        b: vec![BSpec::Root(1)],
        geometries: vec![Geometry::new(Polarization::OneD, Layout::Same)],
        jitter: vec![0.0],
        courant: vec![0.9],
        steps: 100,
        cells_1d: 20,
        ..StressConfig::default()
    };
    let rows = run_stress(&config, &|_, _| {}).expect("stress");
    assert_eq!(rows.len(), 1);
    assert!(rows[0].note.contains("no root"), "{}", rows[0].note);
    assert_eq!(rows[0].verdict, "n/a");
}

#[test]
fn a_case_that_cannot_be_built_keeps_one_row_per_courant_fraction() {
    // The global correction with Wendland C2 at b = 0.8 Δx on 20 % jitter has rows with
    // too few neighbours for its conditions: the assembly fails. Its rows must still
    // come one per Courant fraction, in order, so the table's columns stay aligned
    // with the case after it (which is built and stable).
    let config = StressConfig {
        kernels: vec![KernelKind::WendlandC2],
        b: vec![BSpec::Ratio(0.8), BSpec::Ratio(1.6)],
        geometries: vec![Geometry::new(Polarization::OneD, Layout::Staggered)],
        jitter: vec![0.2],
        variants: vec![OperatorVariant::parse("global", "--variants").unwrap()],
        courant: vec![0.99, 1.01],
        steps: 200,
        cells_1d: 100,
        ..StressConfig::default()
    };
    let rows = run_stress(&config, &|_, _| {}).expect("stress");
    assert_eq!(rows.len(), 2 * 2);
    assert!(!rows[0].note.is_empty() && !rows[1].note.is_empty());
    assert!(
        rows[0].note.contains("kernel.correction"),
        "{}",
        rows[0].note
    );
    assert_eq!(
        (
            rows[0].courant,
            rows[1].courant,
            rows[2].courant,
            rows[3].courant
        ),
        (0.99, 1.01, 0.99, 1.01)
    );
    assert!(rows[2].note.is_empty(), "{}", rows[2].note);
    assert_eq!(rows[2].verdict, "ok");
    assert_eq!(rows[3].verdict, "exponential");
}

#[test]
fn names_round_trip() {
    for text in [
        "plain",
        "sph",
        "drop=1e-3",
        "sph+linear+skew",
        "linear+skew_mean",
        "voronoi+global",
        "global3",
    ] {
        let v = OperatorVariant::parse(text, "v").unwrap();
        assert_eq!(OperatorVariant::parse(&v.name(), "v").unwrap(), v);
    }
    let v = OperatorVariant::parse("sph+linear+skew_mean", "v").unwrap();
    assert_eq!(v.volumes, VolumeRule::Sph);
    assert_eq!(v.correction, Correction::Linear);
    assert_eq!(v.pairing, Pairing::SkewMean);
    let v = OperatorVariant::parse("voronoi+global", "v").unwrap();
    assert_eq!(v.volumes, VolumeRule::Voronoi);
    assert_eq!(v.correction, Correction::Global);
    assert!(OperatorVariant::parse("sph+bogus", "v").is_err());
    assert!(OperatorVariant::parse("drop=2", "v").is_err());
    assert_eq!(BSpec::parse("auto", "b").unwrap(), BSpec::Root(1));
    assert_eq!(BSpec::parse("root3", "b").unwrap().label(), "root3");
    assert_eq!(BSpec::parse("0.92", "b").unwrap().label(), "0.92");
    assert!(BSpec::parse("root0", "b").is_err());
    assert!(BSpec::parse("-1", "b").is_err());
    for g in Geometry::ALL {
        assert_eq!(Geometry::parse(&g.name(), "g").unwrap(), g);
    }
}

#[test]
fn first_residual_root_is_the_automatic_b() {
    for (layout, dim) in [
        (Layout::Staggered, 1),
        (Layout::Yee, 2),
        (Layout::Collocated, 2),
    ] {
        for kernel in [KernelKind::Cubic, KernelKind::Gaussian { sigma: 4.0 }] {
            let roots = residual_roots(kernel, layout, dim, 2).unwrap();
            let auto = SmoothingLength::Auto.ratio(kernel, layout, dim).unwrap();
            assert!((roots[0] - auto).abs() < 1e-9, "{roots:?} vs {auto}");
            assert!(roots.len() == 2 && roots[1] > roots[0] + 0.1);
        }
    }
}

#[test]
fn sph_volumes_on_a_lattice() {
    // 1-D cubic at b_V = Δx: the B-spline partition of unity gives V = Δx exactly in
    // the interior; an end particle sees W(0) + W(Δx) = (2/3 + 1/6)/Δx and gets 1.2 Δx.
    let arr =
        Arrangement::lattice(Layout::Staggered, Polarization::OneD, &[40], 0.5, &[0.0]).unwrap();
    let set = sph_volumes(&arr.sets[0], &CubicSpline, 0.5);
    let v = set.volumes();
    for &x in &v[3..v.len() - 3] {
        assert!((x - 0.5).abs() < 1e-12, "{x}");
    }
    assert!((v[0] - 0.6).abs() < 1e-12, "end volume {}", v[0]);
    // 2-D: the radial cubic spline's lattice sum is 1.00086 at b_V = Δx.
    let arr =
        Arrangement::lattice(Layout::Yee, Polarization::TMz, &[20, 20], 1.0, &[0.0, 0.0]).unwrap();
    let set = sph_volumes(&arr.sets[0], &CubicSpline, 1.0);
    let centre = set.nearest([10.0, 10.0, 0.0]).unwrap();
    assert!((set.volumes()[centre] - 1.0).abs() < 1e-3);
}

#[test]
fn long_run_stays_bounded_and_the_unremedied_correction_does_not() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let ok = long_run(&LongRunConfig {
            cells: 100,
            steps: 50_000,
            ..LongRunConfig::default()
        })
        .unwrap();
        assert!(ok.finite && ok.steps == 50_000);
        assert!(
            ok.energy_max_relative_change < 1e-12,
            "{}",
            ok.energy_max_relative_change
        );
        assert!(ok.norm_bound_ratio <= 1.0);
        let bad = long_run(&LongRunConfig {
            cells: 100,
            steps: 50_000,
            b: BSpec::Ratio(0.92),
            jitter: 0.3,
            variant: OperatorVariant::parse("sph+linear", "v").unwrap(),
            ..LongRunConfig::default()
        })
        .unwrap();
        assert!(
            !bad.finite || bad.energy_max_relative_change > 1.0,
            "{bad:?}"
        );
        let fixed = long_run(&LongRunConfig {
            cells: 100,
            steps: 50_000,
            b: BSpec::Ratio(0.92),
            jitter: 0.3,
            variant: OperatorVariant::parse("sph+linear+skew_mean", "v").unwrap(),
            ..LongRunConfig::default()
        })
        .unwrap();
        assert!(fixed.finite && fixed.energy_max_relative_change < 1e-11);
        assert!(fixed.norm_bound_ratio <= 1.0);
    })
}
