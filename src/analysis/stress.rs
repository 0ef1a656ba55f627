//! The stability stress matrix: kernel × b × geometry × jitter × operator variant ×
//! Courant fraction.

use super::{
    measure_energy_growth, randomize_fields, BSpec, Geometry, LeapfrogSpectrum, OperatorVariant,
    SceneSettings, ValidationScene, VOLUME_B,
};
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::maxwell::Medium;
use crate::operator::sph_volumes;
use crate::particles::{
    jitter, moment_fitted_volumes, quadrature_volumes, voronoi_volumes, Arrangement, VolumeRule,
    MOMENT_CELL_DX,
};
use crate::simulation::{Model, RunOptions, Simulation};
use crate::stepper::Stepper;
use crate::units::C0;
use serde::Serialize;
use std::time::Instant;

/// What the stress matrix spans. [`StressConfig::default`] is the matrix of the
/// project issue: cubic and Gaussian; b/Δx ∈ {0.6, 0.92, 1.2, auto}; all five
/// geometries; jitter 0, 10, 20, 30 % of Δx; Courant fractions 0.5, 0.9, 0.99, 1.01;
/// plain operators; patches of 100 cells (1-D) and 24² cells (2-D); 4000 steps per
/// measured run.
#[derive(Debug, Clone)]
pub struct StressConfig {
    /// Kernels.
    pub kernels: Vec<KernelKind>,
    /// Smoothing lengths.
    pub b: Vec<BSpec>,
    /// Geometries.
    pub geometries: Vec<Geometry>,
    /// Jitter fractions of Δx.
    pub jitter: Vec<f64>,
    /// Operator variants.
    pub variants: Vec<OperatorVariant>,
    /// dt as fractions of the estimated dt_max.
    pub courant: Vec<f64>,
    /// Steps of each measured energy run.
    pub steps: usize,
    /// Cells of the 1-D patch.
    pub cells_1d: usize,
    /// Cells per axis of the 2-D patch.
    pub cells_2d: usize,
    /// Seed of jitter and random fields.
    pub seed: u64,
    /// Also measure the error on the validation scene of the geometry's dimension.
    pub accuracy: bool,
    /// The Courant fraction at which the accuracy is measured (rows at other fractions
    /// get NaN).
    pub accuracy_courant: f64,
}

impl Default for StressConfig {
    fn default() -> Self {
        StressConfig {
            kernels: vec![KernelKind::Cubic, KernelKind::Gaussian { sigma: 4.0 }],
            b: vec![
                BSpec::Ratio(0.6),
                BSpec::Ratio(0.92),
                BSpec::Ratio(1.2),
                BSpec::Root(1),
            ],
            geometries: Geometry::ALL.to_vec(),
            jitter: vec![0.0, 0.1, 0.2, 0.3],
            variants: vec![OperatorVariant::default()],
            courant: vec![0.5, 0.9, 0.99, 1.01],
            steps: 4000,
            cells_1d: 100,
            cells_2d: 24,
            seed: 1,
            accuracy: false,
            accuracy_courant: 0.9,
        }
    }
}

/// Measured energy growth per 1000 steps above which a pair whose spectrum lies on
/// the unit circle is called unstable (`secular`): 0.1 % per 1000 steps, an e-fold in
/// 10⁶ steps. Energy-conserving pairs measure at rounding level (≈ 1e-15).
pub const SECULAR_THRESHOLD: f64 = 1e-3;

/// One operator pair of the matrix.
#[derive(Debug, Clone, Copy)]
pub struct StressCase {
    /// Geometry.
    pub geometry: Geometry,
    /// Kernel.
    pub kernel: KernelKind,
    /// Smoothing length as asked.
    pub b: BSpec,
    /// Jitter fraction.
    pub jitter: f64,
    /// Variant.
    pub variant: OperatorVariant,
}

/// One row: an operator pair at one Courant fraction.
///
/// Times are given as Courant numbers `c·dt/Δx`.
#[derive(Debug, Clone, Serialize)]
pub struct StressRow {
    /// `1d-staggered`, ….
    pub geometry: String,
    /// Kernel name.
    pub kernel: String,
    /// `auto` or the asked b/Δx.
    pub b: String,
    /// Resolved b/Δx (NaN when `auto` has no root).
    pub b_over_dx: f64,
    /// Jitter fraction of Δx.
    pub jitter: f64,
    /// Variant name.
    pub variant: String,
    /// Field unknowns of the patch.
    pub unknowns: usize,
    /// `‖C_HE + M_H⁻¹ C_EHᵀ M_E‖_F / ‖C_HE‖_F`.
    pub skew_defect: f64,
    /// c·dt_max/Δx from [`crate::stepper::stable_dt`].
    pub dt_max_estimate: f64,
    /// `lanczos` or `power`.
    pub estimate_method: String,
    /// c·dt_max/Δx from the full spectrum; NaN when no dt is stable.
    pub dt_max_exact: f64,
    /// Largest |Im λ|/max|λ| of the leapfrog matrix.
    pub imag_ratio: f64,
    /// dt / estimated dt_max.
    pub courant: f64,
    /// No eigenvalue off the unit circle: real non-negative leapfrog spectrum and
    /// dt ≤ exact dt_max.
    pub spectrum_stable: bool,
    /// `spectrum_stable` and a measured energy growth of at most
    /// [`SECULAR_THRESHOLD`] per 1000 steps.
    pub stable: bool,
    /// `ok`, `exponential` (an eigenvalue off the unit circle), `unknown` (the Schur
    /// decomposition did not converge) or `secular` (spectrum
    /// on the unit circle but the energy grows: a defective eigenvalue, e.g. the
    /// λ = 0 Jordan block of a pair that reproduces constant and linear fields exactly
    /// on a closed line, whose fields then grow polynomially).
    pub verdict: String,
    /// Predicted energy growth per 1000 steps, `max|z|^2000 − 1`.
    pub predicted_growth_per_1000: f64,
    /// Measured energy growth per 1000 steps ([`measure_energy_growth`]).
    pub measured_growth_per_1000: f64,
    /// Largest |U_n − U_0|/|U_0| of the measured run.
    pub measured_max_change: f64,
    /// Steps of the measured run.
    pub measured_steps: usize,
    /// Relative L2 error on the validation scene at this Courant fraction (NaN if not
    /// asked; +∞ if that run became non-finite).
    pub rel_l2: f64,
    /// Why a number is missing.
    pub note: String,
}

/// Every case of `config`, in the order geometry, kernel, b, jitter, variant.
pub fn stress_cases(config: &StressConfig) -> Vec<StressCase> {
    let mut out = Vec::new();
    for &geometry in &config.geometries {
        for &kernel in &config.kernels {
            for &b in &config.b {
                for &jitter in &config.jitter {
                    for &variant in &config.variants {
                        out.push(StressCase {
                            geometry,
                            kernel,
                            b,
                            jitter,
                            variant,
                        });
                    }
                }
            }
        }
    }
    out
}

/// The patch of a case: a lattice of Δx = 1 m with `cells_1d` or `cells_2d²` cells,
/// closed (the particle sets simply end), jittered per set with seeds `seed + k` and
/// given the case's volumes.
pub fn stress_arrangement(case: &StressCase, config: &StressConfig) -> Result<Arrangement> {
    let dim = case.geometry.dim();
    let cells = vec![
        if dim == 1 {
            config.cells_1d
        } else {
            config.cells_2d
        };
        dim
    ];
    let mut arr = Arrangement::lattice(
        case.geometry.layout,
        case.geometry.polarization,
        &cells,
        1.0,
        &vec![0.0; dim],
    )?;
    let k = case.kernel.kernel();
    for (n, set) in arr.sets.iter_mut().enumerate() {
        *set = jitter(set, case.jitter, 1.0, config.seed.wrapping_add(n as u64));
        match case.variant.volumes {
            VolumeRule::Sph => *set = sph_volumes(set, k.as_ref(), VOLUME_B),
            VolumeRule::Voronoi if dim == 1 => *set = voronoi_volumes(set),
            VolumeRule::Voronoi => {
                return Err(Error::arg("--variants", "voronoi volumes are 1-D only"))
            }
            VolumeRule::Quadrature => {
                *set = quadrature_volumes(set, case.variant.correction_degree)
                    .map_err(|e| Error::arg("--variants", e.to_string()))?
            }
            VolumeRule::Moments | VolumeRule::Hats => {
                let hi: Vec<f64> = cells.iter().map(|&c| c as f64).collect();
                let first_moments = case.variant.volumes == VolumeRule::Moments;
                *set = moment_fitted_volumes(
                    set,
                    &vec![0.0; dim],
                    &hi,
                    1.0,
                    MOMENT_CELL_DX,
                    first_moments,
                )
                .map_err(|e| Error::arg("--variants", e.to_string()))?
            }
            VolumeRule::Nominal => {}
        }
    }
    Ok(arr)
}

/// Runs one case (see [`StressConfig`]): assembly, the estimated and the exact dt_max, and for each Courant
/// fraction q the exact verdict at `dt = q · dt_max(estimate)` and a measured
/// `config.steps`-step run from random fields (on the calling thread's rayon pool).
pub fn run_stress_case(case: &StressCase, config: &StressConfig) -> Vec<StressRow> {
    let row = |b_over_dx: f64, note: String| StressRow {
        geometry: case.geometry.name(),
        kernel: case.kernel.name().into(),
        b: case.b.label(),
        b_over_dx,
        jitter: case.jitter,
        variant: case.variant.name(),
        unknowns: 0,
        skew_defect: f64::NAN,
        dt_max_estimate: f64::NAN,
        estimate_method: String::new(),
        dt_max_exact: f64::NAN,
        imag_ratio: f64::NAN,
        courant: f64::NAN,
        spectrum_stable: false,
        stable: false,
        verdict: "n/a".into(),
        predicted_growth_per_1000: f64::NAN,
        measured_growth_per_1000: f64::NAN,
        measured_max_change: f64::NAN,
        measured_steps: 0,
        rel_l2: f64::NAN,
        note,
    };
    // A case that cannot be built gets one row per Courant fraction, like the others, so
    // tables and CSV files keep one column per fraction.
    let failed = |b_over_dx: f64, note: String| -> Vec<StressRow> {
        config
            .courant
            .iter()
            .map(|&q| StressRow {
                courant: q,
                ..row(b_over_dx, note.clone())
            })
            .collect()
    };
    let b_over_dx = match case
        .b
        .resolve(case.kernel, case.geometry.layout, case.geometry.dim())
    {
        Ok(r) => r,
        Err(e) => {
            let note = match e {
                Error::InvalidArgument { reason, .. } => reason,
                other => other.to_string(),
            };
            return failed(f64::NAN, note);
        }
    };
    let arr = match stress_arrangement(case, config) {
        Ok(a) => a,
        Err(e) => return failed(b_over_dx, e.to_string()),
    };
    let medium = Medium::vacuum();
    let v = case.variant;
    let model = match Model::assemble_with(
        arr,
        case.kernel,
        b_over_dx,
        medium,
        v.options(),
        Instant::now(),
    ) {
        Ok(m) => m,
        Err(e) => return failed(b_over_dx, e.to_string()),
    };
    let (ew, hw) = model.energy_weights();
    let ops = &model.operators;
    let dx = model.arrangement.dx;
    let courant_number = |dt: f64| C0 * dt / dx;
    let spectrum = LeapfrogSpectrum::of(ops, &ew, &hw);
    let summary = spectrum.summary();
    let est = model.stability;
    let mut rows = Vec::new();
    for (k, &q) in config.courant.iter().enumerate() {
        let dt = q * est.dt_max;
        let spectrum_stable = summary.dt_max.is_some_and(|d| dt <= d);
        let amp = spectrum.amplification(dt);
        let predicted = if spectrum_stable {
            0.0
        } else {
            (2000.0 * amp.ln()).exp_m1()
        };
        let mut o = ops.clone();
        o.set_dt(dt);
        let mut st = Stepper::new(o, ew.clone(), hw.clone());
        randomize_fields(&mut st, config.seed.wrapping_add(1000 + k as u64));
        let growth = measure_energy_growth(&mut st, config.steps);
        let verdict = if !spectrum.converged {
            "unknown"
        } else if !spectrum_stable {
            "exponential"
        } else if growth.per_1000 > SECULAR_THRESHOLD {
            "secular"
        } else {
            "ok"
        };
        rows.push(StressRow {
            unknowns: ops.e_len() + ops.h_len(),
            skew_defect: est.skew_defect,
            dt_max_estimate: courant_number(est.dt_max),
            estimate_method: est.method.into(),
            dt_max_exact: summary.dt_max.map_or(f64::NAN, courant_number),
            imag_ratio: summary.max_imag_ratio,
            courant: q,
            spectrum_stable,
            stable: verdict == "ok",
            verdict: verdict.into(),
            predicted_growth_per_1000: predicted,
            measured_growth_per_1000: growth.per_1000,
            measured_max_change: growth.max_relative_change,
            measured_steps: growth.steps,
            ..row(b_over_dx, String::new())
        });
    }
    rows
}

/// The relative L2 error of the case's settings on the validation scene of its
/// dimension (1-D pulse, TMz line current) at Courant fraction `q`; `+∞` if the run
/// became non-finite.
pub fn stress_accuracy(case: &StressCase, q: f64) -> Result<f64> {
    let scene = if case.geometry.dim() == 1 {
        ValidationScene::Pulse1d
    } else {
        ValidationScene::LineCurrentTmz
    };
    let b = case
        .b
        .smoothing_length(case.kernel, case.geometry.layout, case.geometry.dim())?;
    let s = scene.scene(&SceneSettings {
        geometry: case.geometry,
        kernel: case.kernel,
        b,
        jitter: case.jitter,
        variant: case.variant,
        courant: q,
        ppw: None,
    })?;
    let mut sim = Simulation::new(s)?;
    match sim.run(&RunOptions::default()) {
        Ok(summary) => Ok(summary.error.map_or(f64::NAN, |e| e.rel_l2)),
        Err(Error::NonFinite(_)) => Ok(f64::INFINITY),
        Err(e) => Err(e),
    }
}

/// Runs the whole matrix. Cases run in parallel on as many worker threads as the
/// global rayon pool has, each worker inside its own one-thread pool (the patches are
/// far too small to split a product across threads); the accuracy runs, if asked,
/// follow one at a time on the global pool. `progress` is called after each case with
/// (done, total).
pub fn run_stress(
    config: &StressConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<StressRow>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    let cases = stress_cases(config);
    let total = cases.len();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Vec<StressRow>>>> = Mutex::new(vec![None; total]);
    let workers = rayon::current_num_threads().clamp(1, total.max(1));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .build()
                    .expect("pool");
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= total {
                        break;
                    }
                    let rows = pool.install(|| run_stress_case(&cases[k], config));
                    results.lock().expect("results")[k] = Some(rows);
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                }
            });
        }
    });
    let mut per_case: Vec<Vec<StressRow>> = results
        .into_inner()
        .expect("results")
        .into_iter()
        .map(|r| r.expect("every case ran"))
        .collect();
    if config.accuracy {
        for (c, rows) in cases.iter().zip(per_case.iter_mut()) {
            for r in rows.iter_mut() {
                if r.note.is_empty() && r.courant == config.accuracy_courant {
                    r.rel_l2 = stress_accuracy(c, r.courant)?;
                }
            }
        }
    }
    Ok(per_case.into_iter().flatten().collect())
}

/// The CSV header of [`stress_csv`].
pub const STRESS_CSV_HEADER: &str = "geometry,kernel,b,b_over_dx,jitter,variant,unknowns,\
skew_defect,dt_max_estimate,estimate_method,dt_max_exact,imag_ratio,courant,spectrum_stable,\
stable,verdict,predicted_growth_per_1000,measured_growth_per_1000,measured_max_change,measured_steps,\
rel_l2,note";

/// The rows as CSV (header [`STRESS_CSV_HEADER`]; Courant numbers c·dt/Δx). The note
/// is quoted when it holds a comma, a quote or a line break.
pub fn stress_csv(rows: &[StressRow]) -> String {
    let header: Vec<&str> = STRESS_CSV_HEADER.split(',').collect();
    crate::io::csv_text(
        &header,
        rows.iter().map(|r| {
            [
                r.geometry.to_string(),
                r.kernel.to_string(),
                r.b.to_string(),
                format!("{:.6}", r.b_over_dx),
                r.jitter.to_string(),
                r.variant.to_string(),
                r.unknowns.to_string(),
                format!("{:.3e}", r.skew_defect),
                format!("{:.6}", r.dt_max_estimate),
                r.estimate_method.to_string(),
                format!("{:.6}", r.dt_max_exact),
                format!("{:.3e}", r.imag_ratio),
                r.courant.to_string(),
                r.spectrum_stable.to_string(),
                r.stable.to_string(),
                r.verdict.to_string(),
                format!("{:.3e}", r.predicted_growth_per_1000),
                format!("{:.3e}", r.measured_growth_per_1000),
                format!("{:.3e}", r.measured_max_change),
                r.measured_steps.to_string(),
                format!("{:.4e}", r.rel_l2),
                r.note.clone(),
            ]
        }),
    )
}
