//! Preparing a run: the time step and step count, the PML, the drives, probes,
//! DFTs, losses and the initial pulse, on a built or loaded model.

use super::dft::DftAccumulator;
use super::drives::{build_drives, drives_end};
use super::exact::ExactSolution;
use super::observers::Probe;
use super::run::Simulation;
use super::streamed_build::{streamed_build_refusal, StreamedModel};
use crate::boundary::{build_cpml, CpmlReport, PmlStage, WallReport};
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::materials::MaterialMap;
use crate::maxwell::{
    AssemblyReport, ComponentBlock, CurlOperators, CurlRows, GlobalCorrectionReport, Medium,
};
use crate::model::{run_weights, weights, Model};
use crate::particles::{Arrangement, Component};
use crate::scene::{component_of, Scene, ValuePrecision};
use crate::stepper::{LossRows, OperatorStorage, StabilityEstimate, StencilOperator, Stepper};
use rayon::prelude::*;
use std::time::Instant;

/// A built model's parts besides its operators: what a run is prepared from on either
/// build path.
struct ModelParts {
    arrangement: Arrangement,
    kernel: KernelKind,
    b_over_dx: f64,
    medium: Medium,
    report: Option<AssemblyReport>,
    stability: StabilityEstimate,
    global_correction: Option<GlobalCorrectionReport>,
    walls: Option<WallReport>,
    build_seconds: f64,
    materials: Option<MaterialMap>,
    /// The summary's `assembly`.
    assembly: &'static str,
}

/// The operators a run steps from, at time step `dt` of the build. (One value per run,
/// moved twice: the variants' sizes do not matter.)
#[allow(clippy::large_enum_variant)]
enum BuiltOperators {
    /// CSR matrices, with the energy weights per entry.
    Csr(CurlOperators, Vec<f64>, Vec<f64>),
    /// Stencil storage from the streamed build ([`StreamedModel`]).
    Stencil(CurlOperators, StencilOperator, StencilOperator),
}

impl Simulation {
    /// Builds the model of `scene` and prepares the run: on a plain vacuum lattice
    /// with the operators streamed into stencil storage ([`StreamedModel`]), else
    /// through [`Model::build`]. Both give bitwise the same run.
    pub fn new(scene: Scene) -> Result<Simulation> {
        if streamed_build_refusal(&scene).is_none() {
            let model = StreamedModel::build(&scene)?;
            return Simulation::from_streamed(scene, model);
        }
        let model = Model::build(&scene)?;
        Simulation::from_model(scene, model)
    }

    /// Prepares a run of `scene` on an already built (or loaded) model.
    pub fn from_model(scene: Scene, model: Model) -> Result<Simulation> {
        let t_setup = Instant::now();
        let (ew, hw) = model.energy_weights();
        let Model {
            arrangement,
            kernel,
            b_over_dx,
            medium,
            operators,
            report,
            stability,
            global_correction,
            walls,
            build_seconds,
            materials,
        } = model;
        let parts = ModelParts {
            arrangement,
            kernel,
            b_over_dx,
            medium,
            report,
            stability,
            global_correction,
            walls,
            build_seconds,
            materials,
            assembly: "stored",
        };
        prepare(
            scene,
            parts,
            BuiltOperators::Csr(operators, ew, hw),
            t_setup,
        )
    }

    /// Prepares a run of `scene` on the operators of the streamed build. Where the
    /// scene's storage mode would not step from stencils (`auto` and too few runs),
    /// the matrices are rebuilt and the run is [`Simulation::from_model`]'s.
    pub fn from_streamed(scene: Scene, model: StreamedModel) -> Result<Simulation> {
        let t_setup = Instant::now();
        let stencil = model.stencil_pays(scene.time.operator_values);
        let StreamedModel {
            arrangement,
            kernel,
            b_over_dx,
            medium,
            blocks,
            c_eh,
            c_he,
            report,
            stability,
            walls,
            build_seconds,
        } = model;
        let operators = if stencil {
            BuiltOperators::Stencil(blocks, c_eh, c_he)
        } else {
            let ew = weights(&arrangement, &blocks.e_blocks, medium.eps);
            let hw = weights(&arrangement, &blocks.h_blocks, medium.mu);
            let ops = CurlOperators {
                c_eh: c_eh.to_csr(),
                c_he: c_he.to_csr(),
                ..blocks
            };
            BuiltOperators::Csr(ops, ew, hw)
        };
        let parts = ModelParts {
            arrangement,
            kernel,
            b_over_dx,
            medium,
            report: Some(report),
            stability,
            global_correction: None,
            walls: Some(walls),
            build_seconds,
            materials: None,
            assembly: "streamed",
        };
        prepare(scene, parts, operators, t_setup)
    }
}

/// The time step of `scene` on operators with `nnz` nonzeros whose dt_max is `dt_max`.
fn time_step(scene: &Scene, parts: &ModelParts, nnz: usize, dt_max: f64) -> Result<f64> {
    let t = &scene.time;
    let dt = match t.dt {
        Some(dt) => {
            if dt > dt_max && !t.allow_unstable {
                return Err(Error::Unstable(format!(
                    "scene key `time.dt`: {dt:.6e} s is above dt_max = {dt_max:.6e} s of the \
                     assembled operators (dt/dt_max = {:.4}); lower it or set \
                     time.allow_unstable = true",
                    dt / dt_max
                )));
            }
            dt
        }
        None => t.courant * dt_max,
    };
    if !(dt_max.is_finite() && dt_max > 0.0) {
        return Err(Error::Unstable(degenerate_dt_max(
            scene, parts, nnz, dt_max,
        )));
    }
    if !(dt.is_normal() && dt > 0.0) {
        return Err(Error::Unstable(format!(
            "the time step {dt:e} s (from dt_max = {dt_max:e} s) is not a positive normal \
             number; the operators cannot be stepped"
        )));
    }
    Ok(dt)
}

/// The number of steps of `scene` at time step `dt`.
fn step_count(scene: &Scene, dt: f64) -> Result<usize> {
    let t = &scene.time;
    Ok(match (t.steps, t.duration) {
        (Some(n), _) => n,
        (None, Some(d)) => {
            let n = (d / dt).round();
            if n < 1.0 {
                return Err(Error::scene(
                    "time.duration",
                    format!(
                        "{d:e} s is shorter than half a time step (dt = {dt:e} s): the \
                         run would take 0 steps"
                    ),
                ));
            }
            n.min(usize::MAX as f64) as usize
        }
        (None, None) => unreachable!("validated"),
    })
}

/// The stepper of `operators` at time step `dt`, with the PML and the losses of the
/// scene (CSR operators only: the streamed build has neither), and the PML report.
fn stepper_of(
    scene: &Scene,
    parts: &ModelParts,
    operators: BuiltOperators,
    dt: f64,
) -> (Stepper, Option<CpmlReport>) {
    let medium = parts.medium;
    match operators {
        BuiltOperators::Csr(mut operators, ew, hw) => {
            operators.set_dt(dt);
            let (pml_e, pml_h, pml) = if scene.boundary.has_pml(scene.dim()) {
                let (lo, hi) = scene.bounds();
                let (e, h, r) = build_cpml(
                    &parts.arrangement,
                    &mut operators,
                    &scene.boundary,
                    &lo,
                    &hi,
                    medium,
                );
                (e, h, Some(r))
            } else {
                (PmlStage::default(), PmlStage::default(), None)
            };
            let loss = parts.materials.as_ref().map(|m| {
                let eps: Vec<f64> = m.eps_r.iter().map(|r| crate::units::EPS0 * r).collect();
                let mu: Vec<f64> = m.mu_r.iter().map(|r| crate::units::MU0 * r).collect();
                (
                    LossRows::new(&m.sigma, &eps, dt),
                    LossRows::new(&m.sigma_m, &mu, dt),
                )
            });
            let mut stepper = Stepper::new(operators, ew, hw);
            if let Some((le, lh)) = loss {
                stepper.set_loss(le, lh);
            }
            stepper.set_pml(pml_e, pml_h);
            (stepper, pml)
        }
        BuiltOperators::Stencil(mut blocks, mut c_eh, mut c_he) => {
            // As `CurlOperators::set_dt`: every value times `dt / dt_build`.
            let s = dt / blocks.dt;
            c_eh.scale_values(s);
            c_he.scale_values(s);
            blocks.dt = dt;
            let ew = run_weights(&parts.arrangement, &blocks.e_blocks, medium.eps);
            let hw = run_weights(&parts.arrangement, &blocks.h_blocks, medium.mu);
            (Stepper::from_stencil(blocks, c_eh, c_he, ew, hw), None)
        }
    }
}

/// Prepares the run of `scene` on the built `parts` and `operators` (see
/// [`Simulation::from_model`]); `t_setup` started the setup's clock.
fn prepare(
    scene: Scene,
    parts: ModelParts,
    operators: BuiltOperators,
    t_setup: Instant,
) -> Result<Simulation> {
    let dt_max = parts.stability.dt_max;
    let nnz = match &operators {
        BuiltOperators::Csr(ops, ..) => ops.nnz(),
        BuiltOperators::Stencil(_, c_eh, c_he) => c_eh.nnz() + c_he.nnz(),
    };
    let dt = time_step(&scene, &parts, nnz, dt_max)?;
    let steps = step_count(&scene, dt)?;
    let csr_storage = matches!(operators, BuiltOperators::Csr(..));
    let (mut stepper, pml) = stepper_of(&scene, &parts, operators, dt);
    let arrangement = &parts.arrangement;
    let ops = stepper.operator_rows();
    let (drives, incident) = build_drives(
        &scene,
        arrangement,
        &ops,
        parts.medium.eps,
        parts.medium.mu,
        parts.materials.as_ref(),
    )?;
    let drives_end = drives_end(&drives, dt);
    let k = parts.kernel.kernel();
    let b = parts.b_over_dx * arrangement.dx;
    let pol = scene.domain.polarization;
    let mut probes = Vec::new();
    for (n, p) in scene.probes.iter().enumerate() {
        let c = component_of(&p.component, pol, &format!("probe[{n}].component"))?;
        let name = p
            .name
            .clone()
            .unwrap_or_else(|| format!("{}@{:?}", c.name(), p.position));
        probes.push(if p.interpolate {
            Probe::interpolated(name, arrangement, &ops, c, &p.position, k.as_ref(), b)
        } else {
            Probe::nearest(name, arrangement, &ops, c, &p.position)
        });
    }
    let exact = ExactSolution::from_scene(&scene, arrangement, &ops)?;
    if let Some((ex, c)) = &exact {
        for &c in c {
            check_reference_window(&scene, arrangement, &ops, ex, c)?;
        }
    }
    let dft = DftAccumulator::new(&scene, &ops, incident.clone())?;
    stepper.set_dt_max(dt_max);
    for d in drives {
        stepper.add_drive(d);
    }
    if let Some(init) = &scene.initial {
        let pulse = ExactSolution::Pulse1d {
            center: init.center,
            width: init.width,
            direction: init.direction,
            amplitude: init.amplitude,
        };
        let blocks: Vec<ComponentBlock> = stepper
            .e_blocks()
            .iter()
            .chain(stepper.h_blocks())
            .copied()
            .collect();
        let (te, th) = (stepper.time_e(), stepper.time_h());
        for blk in blocks {
            let set = &arrangement.sets[blk.set];
            let electric = blk.component.is_electric();
            let t = if electric { te } else { th };
            let vals: Vec<f64> = (0..set.len())
                .map(|i| pulse.value(blk.component, &set.position(i)[..1], t))
                .collect();
            let f = if electric {
                stepper.e_mut()
            } else {
                stepper.h_mut()
            };
            f[blk.offset..blk.offset + blk.len].copy_from_slice(&vals);
        }
    }
    if csr_storage {
        stepper.set_operator_storage(match scene.time.operator_values {
            ValuePrecision::Auto => OperatorStorage::Auto,
            ValuePrecision::Csr => OperatorStorage::Csr,
            ValuePrecision::Stencil => OperatorStorage::Stencil,
        });
    }
    if scene.time.active_set {
        stepper.enable_active_set();
    }
    let ModelParts {
        arrangement,
        kernel,
        b_over_dx,
        report,
        stability,
        global_correction,
        walls,
        build_seconds,
        assembly,
        ..
    } = parts;
    Ok(Simulation {
        scene,
        arrangement,
        report,
        stability,
        global_correction,
        kernel_name: kernel.name().to_string(),
        b_over_dx,
        stepper,
        steps,
        probes,
        pml,
        boundary_residuals: walls.and_then(|w| w.boundary_residuals),
        incident,
        dft,
        exact,
        drives_end,
        build_seconds,
        assembly,
        setup_seconds: t_setup.elapsed().as_secs_f64(),
    })
}

/// Why dt_max is not a positive finite number, and which key to change.
fn degenerate_dt_max(scene: &Scene, parts: &ModelParts, nnz: usize, dt_max: f64) -> String {
    let radius = parts.kernel.kernel().support() * parts.b_over_dx * parts.arrangement.dx;
    let cause = if nnz == 0 || dt_max.is_infinite() {
        let n = parts.arrangement.particle_count();
        if n < 2 {
            format!("there is {n} particle, and SPH derivatives need neighbours")
        } else {
            format!(
                "the operators are zero: no particle has a neighbour of the other field \
                 within the kernel support {} m ({} nonzeros); coincident particles or a \
                 spacing far from dx give this — change kernel.b, domain.dx or \
                 domain.particles",
                crate::show_number(radius),
                nnz
            )
        }
    } else {
        "the operators' entries are degenerate (spacing or material constants out of \
         range): change domain.dx, medium.eps_r or medium.mu_r"
            .to_string()
    };
    format!("dt_max = {dt_max:e} s: {cause} (scene `{}`)", scene.name)
}

/// Refuses a `[reference]` whose radii leave no particle of `c` to compare.
fn check_reference_window(
    scene: &Scene,
    arr: &Arrangement,
    ops: &CurlRows<'_>,
    exact: &ExactSolution,
    c: Component,
) -> Result<()> {
    let Some(r) = scene.reference.as_ref() else {
        return Ok(());
    };
    let Some(blk) = ops.block(c) else {
        return Ok(());
    };
    let set = &arr.sets[blk.set];
    let center = exact.center();
    let dim = set.dim();
    let rmax = r.max_radius.unwrap_or(f64::INFINITY);
    let any = (0..set.len()).into_par_iter().any(|i| {
        let p = set.position(i);
        let rad = (0..dim)
            .map(|a| (p[a] - center[a]).powi(2))
            .sum::<f64>()
            .sqrt();
        rad >= r.min_radius && rad <= rmax
    });
    if any {
        return Ok(());
    }
    let key = if r.max_radius.is_some() {
        "reference.max_radius"
    } else {
        "reference.min_radius"
    };
    Err(Error::scene(
        key,
        format!(
            "no {} particle lies between min_radius = {} m and max_radius = {} m of the \
             source at {center:?}: the error would be computed over zero particles",
            c.name(),
            r.min_radius,
            rmax
        ),
    ))
}
