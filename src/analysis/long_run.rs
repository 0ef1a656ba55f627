//! The long-run benchmark: 10⁶ leapfrog steps of a closed 1-D line.

use super::{BSpec, Geometry, OperatorVariant};
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::particles::{Layout, Polarization};
use crate::scan::SmoothingLength;
use crate::scene::{parse_scene, AutoTag, SmoothingSpec};
use crate::simulation::Simulation;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// What the long run does.
#[derive(Debug, Clone, Copy)]
pub struct LongRunConfig {
    /// Cells of the line (Δx = 0.05 m).
    pub cells: usize,
    /// Steps.
    pub steps: usize,
    /// dt as a fraction of dt_max.
    pub courant: f64,
    /// Kernel.
    pub kernel: KernelKind,
    /// Smoothing length.
    pub b: BSpec,
    /// Jitter fraction of Δx.
    pub jitter: f64,
    /// Operator variant.
    pub variant: OperatorVariant,
    /// Energy sampling interval (steps).
    pub every: usize,
    /// Jitter seed.
    pub seed: u64,
}

impl Default for LongRunConfig {
    /// 10⁶ steps of 400 cells at 0.99 dt_max, cubic kernel, b = auto, no jitter.
    fn default() -> Self {
        LongRunConfig {
            cells: 400,
            steps: 1_000_000,
            courant: 0.99,
            kernel: KernelKind::Cubic,
            b: BSpec::Root(1),
            jitter: 0.0,
            variant: OperatorVariant::default(),
            every: 1000,
            seed: 1,
        }
    }
}

/// Result of [`long_run`].
#[derive(Debug, Clone, Serialize)]
pub struct LongRunResult {
    /// Geometry name.
    pub geometry: String,
    /// Kernel.
    pub kernel: String,
    /// b/Δx used.
    pub b_over_dx: f64,
    /// Jitter fraction.
    pub jitter: f64,
    /// Variant name.
    pub variant: String,
    /// Field unknowns.
    pub unknowns: usize,
    /// Steps completed.
    pub steps: usize,
    /// dt / dt_max.
    pub courant: f64,
    /// dt_max (s) and how it was found.
    pub dt_max: f64,
    /// `lanczos` or `power`.
    pub dt_max_method: String,
    /// Skew-adjointness defect of the pair.
    pub skew_defect: f64,
    /// U at the first sample.
    pub energy_initial: f64,
    /// Largest |U_n − U_0|/U_0 over the samples.
    pub energy_max_relative_change: f64,
    /// Largest `(|E|²_{M_E} + |H|²_{M_H}) (1 − q) / (2 U_0)` over the samples: at most
    /// 1 when the energy bound of a skew-adjoint pair holds.
    pub norm_bound_ratio: f64,
    /// The fields stayed finite.
    pub finite: bool,
    /// Wall time of the stepping (s).
    pub seconds: f64,
    /// Steps per second.
    pub steps_per_s: f64,
}

/// Runs a Gaussian pulse (w = 0.5 m, 31 particles per π w) on a closed line of
/// `cells` cells of Δx = 0.05 m for `steps` steps on one thread, sampling the discrete
/// energy U every `every` steps and the field norm against the bound
/// `|E|²_{M_E} + |H|²_{M_H} ≤ 2U/(1 − q)` of a skew-adjoint pair (see
/// `tests/stability.rs`). The ends reflect, so the pulse crosses the line back and
/// forth (10⁶ steps at 0.99 dt_max on 400 cells is about 2500 line lengths).
pub fn long_run(config: &LongRunConfig) -> Result<LongRunResult> {
    let dx = 0.05;
    let length = config.cells as f64 * dx;
    let text = format!(
        r#"
name = "long_run"
[domain]
polarization = "1d"
layout = "staggered"
size = [{length}]
dx = {dx}
jitter = {jitter}
seed = {seed}
[time]
steps = {steps}
courant = {courant}
active_set = false
[initial]
center = {center}
width = 0.5
"#,
        jitter = config.jitter,
        seed = config.seed,
        steps = config.steps,
        courant = config.courant,
        center = length / 2.0,
    );
    let mut scene = parse_scene(&text, "<long run>", Path::new("."))?;
    scene.kernel.name = config.kernel.name().into();
    if let KernelKind::Gaussian { sigma } = config.kernel {
        scene.kernel.sigma = sigma;
    }
    let b = config
        .b
        .smoothing_length(config.kernel, Layout::Staggered, 1)?;
    scene.kernel.b = match b {
        SmoothingLength::Ratio(r) => SmoothingSpec::Ratio(r),
        SmoothingLength::Auto => SmoothingSpec::Auto(AutoTag::Auto),
    };
    config.variant.apply_to_scene(&mut scene);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| Error::arg("threads", e.to_string()))?;
    pool.install(|| run_line(scene, config))
}

fn run_line(scene: crate::scene::Scene, config: &LongRunConfig) -> Result<LongRunResult> {
    let mut sim = Simulation::new(scene)?;
    let (ew, hw) = {
        let ops = sim.stepper.operators();
        let eps = crate::units::EPS0;
        let mu = crate::units::MU0;
        (
            crate::simulation::weights(&sim.arrangement, &ops.e_blocks, eps),
            crate::simulation::weights(&sim.arrangement, &ops.h_blocks, mu),
        )
    };
    let q = sim.stepper.dt() / sim.stability.dt_max;
    let every = config.every.max(1);
    let norm2 = |sim: &Simulation| -> f64 {
        let e: f64 = sim
            .stepper
            .e()
            .iter()
            .zip(&ew)
            .map(|(v, w)| v * v * w)
            .sum();
        let h: f64 = sim
            .stepper
            .h()
            .iter()
            .zip(&hw)
            .map(|(v, w)| v * v * w)
            .sum();
        e + h
    };
    let mut u0 = f64::NAN;
    let mut max_change: f64 = 0.0;
    let mut bound: f64 = 0.0;
    let mut finite = true;
    let mut done = 0;
    let t0 = Instant::now();
    for n in 0..config.steps {
        let res = if n % every == 0 || n + 1 == config.steps {
            let nn = norm2(&sim);
            sim.stepper.step_with_energy().map(|u| {
                if n == 0 {
                    u0 = u;
                }
                max_change = max_change.max(((u - u0) / u0).abs());
                bound = bound.max(nn * (1.0 - q) / (2.0 * u0));
            })
        } else {
            sim.stepper.step()
        };
        match res {
            Ok(()) => done += 1,
            Err(Error::NonFinite(_)) => {
                finite = false;
                break;
            }
            Err(e) => return Err(e),
        }
    }
    let seconds = t0.elapsed().as_secs_f64();
    let ops = sim.stepper.operators();
    Ok(LongRunResult {
        geometry: Geometry::new(Polarization::OneD, Layout::Staggered).name(),
        kernel: sim.kernel_name.clone(),
        b_over_dx: sim.b_over_dx,
        jitter: config.jitter,
        variant: config.variant.name(),
        unknowns: ops.e_len() + ops.h_len(),
        steps: done,
        courant: q,
        dt_max: sim.stability.dt_max,
        dt_max_method: sim.stability.method.into(),
        skew_defect: sim.stability.skew_defect,
        energy_initial: u0,
        energy_max_relative_change: if finite { max_change } else { f64::INFINITY },
        norm_bound_ratio: if finite { bound } else { f64::INFINITY },
        finite,
        seconds,
        steps_per_s: done as f64 / seconds,
    })
}
