//! Skew-adjointness under jitter, SPH volumes, the row-wise correction and the two
//! pairings that restore it.
//!
//! Facts checked here:
//! - plain SPH sums keep `C_HE = −M_H⁻¹ C_EHᵀ M_E` to rounding for jittered particles
//!   *and* for SPH (unequal) volumes, because ∂W is odd and the energy weights use the
//!   same volumes as the operators;
//! - the linear correction (exact (8) and diagonal (9) on every row) breaks it and, at
//!   20 % jitter with SPH volumes, makes leapfrog unstable at every dt;
//! - `pairing = "skew"` and `"skew_mean"` restore it to rounding, and the remedied pair
//!   is stable at 0.99 dt_max with its energy conserved.

use sph_op::analysis::{
    measure_energy_growth, randomize_fields, stress_arrangement, BSpec, Geometry, LeapfrogSpectrum,
    OperatorVariant, StressCase, StressConfig,
};
use sph_op::kernel::KernelKind;
use sph_op::maxwell::{all_terms, negative_adjoint, term_gradient, Medium};
use sph_op::operator::gradient_residuals;
use sph_op::particles::{Layout, Polarization};
use sph_op::simulation::Model;
use sph_op::stepper::{skew_defect, Stepper};
use std::time::Instant;

fn serial<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool")
        .install(f)
}

/// The operators of a stress-matrix case (seed 1, 80 cells in 1-D, 14² in 2-D unless
/// `cells_1d` is given).
fn model_with(
    geometry: Geometry,
    kernel: KernelKind,
    b: f64,
    jitter: f64,
    variant: &str,
    cells_1d: usize,
) -> Model {
    let case = StressCase {
        geometry,
        kernel,
        b: BSpec::Ratio(b),
        jitter,
        variant: OperatorVariant::parse(variant, "variant").expect("variant"),
    };
    let config = StressConfig {
        cells_1d,
        cells_2d: 14,
        ..StressConfig::default()
    };
    let arr = stress_arrangement(&case, &config).expect("arrangement");
    let v = case.variant;
    Model::assemble_with(
        arr,
        kernel,
        b,
        Medium::vacuum(),
        v.options(),
        Instant::now(),
    )
    .expect("model assembles")
}

fn model(geometry: Geometry, kernel: KernelKind, b: f64, jitter: f64, variant: &str) -> Model {
    model_with(geometry, kernel, b, jitter, variant, 80)
}

const LINE: Geometry = Geometry::new(Polarization::OneD, Layout::Staggered);
const YEE: Geometry = Geometry::new(Polarization::TMz, Layout::Yee);

#[test]
fn plain_pairs_are_skew_adjoint_with_jitter_and_sph_volumes() {
    for g in [LINE, YEE] {
        for kernel in [KernelKind::Cubic, KernelKind::Gaussian { sigma: 4.0 }] {
            for variant in ["plain", "sph"] {
                let m = model(g, kernel, 0.92, 0.3, variant);
                let (ew, hw) = m.energy_weights();
                if variant == "sph" {
                    // The volumes really are unequal.
                    let (lo, hi) = ew
                        .iter()
                        .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
                    assert!(hi / lo > 1.3, "{} {variant}: {lo} .. {hi}", g.name());
                }
                let d = skew_defect(&m.operators, &ew, &hw);
                assert!(
                    d < 1e-14,
                    "{} {} {variant}: defect {d:e}",
                    g.name(),
                    kernel.name()
                );
                assert_eq!(m.stability.method, "lanczos");
            }
        }
    }
}

#[test]
fn linear_correction_is_exact_on_every_row() {
    for g in [LINE, YEE] {
        let m = model(g, KernelKind::Cubic, 0.92, 0.2, "sph+linear");
        let ops = &m.operators;
        for t in all_terms(ops) {
            let grad = term_gradient(ops, &t, m.medium.eps, m.medium.mu);
            let target = m.arrangement.set(t.target);
            let source = m.arrangement.set(t.source);
            let res = gradient_residuals(&grad, t.axis, target, source);
            let dim = target.dim();
            for i in 0..grad.rows() {
                assert!(
                    res.order0[i].abs() < 1e-10,
                    "(8) row {i}: {}",
                    res.order0[i]
                );
                let r9 = res.order1[i * dim + t.axis];
                assert!(r9.abs() < 1e-10, "(9) row {i}: {r9}");
            }
        }
    }
}

/// The stress-matrix case `1d-staggered cubic b = 0.92, jitter 0.2, sph+linear`
/// (100 cells, seed 1): complex eigenvalues, so no dt is stable. Whether a given
/// random particle set gets complex eigenvalues depends on the draw (80 cells with the
/// same seed happen to keep a real spectrum); the energy of the corrected pair grows
/// in both.
#[test]
fn correction_breaks_the_skew_structure_and_stability() {
    serial(|| {
        for (cells, exponential) in [(100, true), (80, false)] {
            let m = model_with(LINE, KernelKind::Cubic, 0.92, 0.2, "sph+linear", cells);
            let (ew, hw) = m.energy_weights();
            assert!(skew_defect(&m.operators, &ew, &hw) > 1e-2);
            let spec = LeapfrogSpectrum::of(&m.operators, &ew, &hw);
            assert!(spec.converged);
            let summary = spec.summary();
            let dt = 0.9 * m.stability.dt_max;
            if exponential {
                assert!(summary.dt_max.is_none(), "{summary:?}");
                let amp = spec.amplification(dt);
                assert!(amp > 1.0 + 1e-6, "amplification {amp}");
            }
            let mut ops = m.operators.clone();
            ops.set_dt(dt);
            let mut st = Stepper::new(ops, ew, hw);
            randomize_fields(&mut st, 3);
            let g = measure_energy_growth(&mut st, 4000);
            assert!(
                g.per_1000 > sph_op::analysis::SECULAR_THRESHOLD,
                "{cells} cells: measured growth {}",
                g.per_1000
            );
        }
    })
}

#[test]
fn skew_pairings_restore_skew_adjointness_and_stability_at_0_99_dt_max() {
    serial(|| {
        for g in [LINE, YEE] {
            for pairing in ["skew", "skew_mean"] {
                let m = model(
                    g,
                    KernelKind::Cubic,
                    0.92,
                    0.2,
                    &format!("sph+linear+{pairing}"),
                );
                let (ew, hw) = m.energy_weights();
                let d = skew_defect(&m.operators, &ew, &hw);
                assert!(d < 1e-14, "{} {pairing}: defect {d:e}", g.name());
                assert_eq!(m.stability.method, "lanczos");
                // The Lanczos dt_max is the exact one.
                let exact = LeapfrogSpectrum::of(&m.operators, &ew, &hw)
                    .summary()
                    .dt_max
                    .expect("real spectrum");
                let rel = (m.stability.dt_max - exact).abs() / exact;
                assert!(
                    rel < 1e-6,
                    "{} {pairing}: Lanczos vs exact {rel:e}",
                    g.name()
                );
                let mut ops = m.operators.clone();
                ops.set_dt(0.99 * m.stability.dt_max);
                let mut st = Stepper::new(ops, ew, hw);
                randomize_fields(&mut st, 11);
                let growth = measure_energy_growth(&mut st, 20_000);
                assert!(growth.finite);
                assert!(
                    growth.max_relative_change < 1e-10,
                    "{} {pairing}: energy change {:e}",
                    g.name(),
                    growth.max_relative_change
                );
            }
        }
    })
}

#[test]
fn negative_adjoint_is_an_involution_and_independent_changes_nothing() {
    let m = model(
        YEE,
        KernelKind::Gaussian { sigma: 4.0 },
        0.6,
        0.1,
        "sph+linear",
    );
    let (ew, hw) = m.energy_weights();
    let a = &m.operators.c_eh;
    let back = negative_adjoint(&negative_adjoint(a, &ew, &hw), &hw, &ew);
    let diff: f64 = (a - &back)
        .data()
        .iter()
        .map(|v| v.abs())
        .fold(0.0, f64::max);
    let scale: f64 = a.data().iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(diff <= 1e-14 * scale, "{diff:e} vs {scale:e}");
    let mut ops = m.operators.clone();
    sph_op::maxwell::pair_operators(&mut ops, &ew, &hw, sph_op::maxwell::Pairing::Independent);
    assert_eq!(ops.c_eh, m.operators.c_eh);
    assert_eq!(ops.c_he, m.operators.c_he);
}
