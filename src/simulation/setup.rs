//! Preparing a run: the time step and step count, the PML, the drives, probes,
//! DFTs, losses and the initial pulse, on a built or loaded model.

use super::dft::DftAccumulator;
use super::drives::{build_drives, drives_end};
use super::exact::ExactSolution;
use super::observers::Probe;
use super::run::Simulation;
use crate::boundary::{build_cpml, PmlStage};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::particles::{Arrangement, Component};
use crate::scene::{component_of, Scene};
use crate::stepper::{LossRows, OperatorStorage, Stepper};
use rayon::prelude::*;
use std::time::Instant;

impl Simulation {
    /// Builds the model of `scene` and prepares the run.
    pub fn new(scene: Scene) -> Result<Simulation> {
        let model = Model::build(&scene)?;
        Simulation::from_model(scene, model)
    }

    /// Prepares a run of `scene` on an already built (or loaded) model.
    pub fn from_model(scene: Scene, model: Model) -> Result<Simulation> {
        let t_setup = Instant::now();
        let t = &scene.time;
        let dt_max = model.dt_max();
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
            return Err(Error::Unstable(degenerate_dt_max(&scene, &model, dt_max)));
        }
        if !(dt.is_normal() && dt > 0.0) {
            return Err(Error::Unstable(format!(
                "the time step {dt:e} s (from dt_max = {dt_max:e} s) is not a positive normal \
                 number; the operators cannot be stepped"
            )));
        }
        let steps = match (t.steps, t.duration) {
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
        };
        let (ew, hw) = model.energy_weights();
        let Model {
            arrangement,
            kernel,
            b_over_dx,
            medium,
            mut operators,
            report,
            stability,
            global_correction,
            walls,
            build_seconds,
            materials,
        } = model;
        operators.set_dt(dt);
        let (pml_e, pml_h, pml) = if scene.boundary.has_pml(scene.dim()) {
            let (lo, hi) = scene.bounds();
            let (e, h, r) = build_cpml(
                &arrangement,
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
        let (drives, incident) = build_drives(
            &scene,
            &arrangement,
            &operators,
            medium.eps,
            medium.mu,
            materials.as_ref(),
        )?;
        let drives_end = drives_end(&drives, dt);
        let k = kernel.kernel();
        let b = b_over_dx * arrangement.dx;
        let pol = scene.domain.polarization;
        let mut probes = Vec::new();
        for (n, p) in scene.probes.iter().enumerate() {
            let c = component_of(&p.component, pol, &format!("probe[{n}].component"))?;
            let name = p
                .name
                .clone()
                .unwrap_or_else(|| format!("{}@{:?}", c.name(), p.position));
            probes.push(if p.interpolate {
                Probe::interpolated(
                    name,
                    &arrangement,
                    &operators,
                    c,
                    &p.position,
                    k.as_ref(),
                    b,
                )
            } else {
                Probe::nearest(name, &arrangement, &operators, c, &p.position)
            });
        }
        let exact = ExactSolution::from_scene(&scene, &arrangement, &operators)?;
        if let Some((ex, c)) = &exact {
            for &c in c {
                check_reference_window(&scene, &arrangement, &operators, ex, c)?;
            }
        }
        let dft = DftAccumulator::new(&scene, &operators, incident.clone())?;
        let loss = materials.as_ref().map(|m| {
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
        stepper.set_dt_max(dt_max);
        stepper.set_pml(pml_e, pml_h);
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
            let ops = stepper.operators().clone();
            let (te, th) = (stepper.time_e(), stepper.time_h());
            for blk in ops.e_blocks.iter().chain(&ops.h_blocks) {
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
        stepper.set_operator_storage(match scene.time.operator_values {
            crate::scene::ValuePrecision::Auto => OperatorStorage::Auto,
            crate::scene::ValuePrecision::Csr => OperatorStorage::Csr,
            crate::scene::ValuePrecision::Stencil => OperatorStorage::Stencil,
        });
        if scene.time.active_set {
            stepper.enable_active_set();
        }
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
            setup_seconds: t_setup.elapsed().as_secs_f64(),
        })
    }
}

/// Why dt_max is not a positive finite number, and which key to change.
fn degenerate_dt_max(scene: &Scene, model: &Model, dt_max: f64) -> String {
    let ops = &model.operators;
    let radius = model.kernel.kernel().support() * model.b_over_dx * model.arrangement.dx;
    let cause = if ops.nnz() == 0 || dt_max.is_infinite() {
        let n = model.arrangement.particle_count();
        if n < 2 {
            format!("there is {n} particle, and SPH derivatives need neighbours")
        } else {
            format!(
                "the operators are zero: no particle has a neighbour of the other field \
                 within the kernel support {} m ({} nonzeros); coincident particles or a \
                 spacing far from dx give this — change kernel.b, domain.dx or \
                 domain.particles",
                crate::show_number(radius),
                ops.nnz()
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
    ops: &crate::maxwell::CurlOperators,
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
