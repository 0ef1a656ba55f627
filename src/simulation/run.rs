//! The run loop: steps, observers at their cadences, outputs and the summary.

use super::dft::DftAccumulator;
use super::drives::{build_drives, drives_end};
use super::exact::ExactSolution;
use super::model::Model;
use super::observers::{Probe, ProbeRecord};
use super::plane_wave::IncidentWave;
use super::probe_stream::ProbeStream;
use super::run_folder::RunFolder;
use super::scattering_error::{mie_error, ScatteringError};
use crate::boundary::{build_cpml, CpmlReport, PmlStage};
use crate::error::{Error, Result};
use crate::io::{write_atomic, write_coordinates_npy, write_field_npy};
use crate::maxwell::{AssemblyReport, GlobalCorrectionReport};
use crate::metrics::ErrorReport;
use crate::particles::{Arrangement, Component};
use crate::scene::{component_of, Scene};
use crate::stepper::{LossRows, StabilityEstimate, Stepper};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Override of the scene's step count.
    pub steps: Option<usize>,
    /// Folder for outputs (probes, energy, snapshots, summary); none: nothing written.
    pub out_dir: Option<PathBuf>,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Files the run reads (scene, operator file); none may lie inside `out_dir`.
    pub inputs: Vec<PathBuf>,
}

/// Samples kept in memory per probe for the phase error (64 MiB per probe); beyond
/// them the probe is still written to `probes.csv` but gets no phase error.
pub const MAX_PHASE_SAMPLES: usize = 1 << 22;

/// What `sph-op step --json` prints, and `summary.json` of a completed run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// `"completed"`.
    pub status: String,
    /// Scene name.
    pub scene: String,
    /// Steps taken.
    pub steps: usize,
    /// Time step (s).
    pub dt: f64,
    /// Largest stable time step (s).
    pub dt_max: f64,
    /// dt / dt_max.
    pub courant: f64,
    /// Particles over all distinct sets.
    pub particles: usize,
    /// Field unknowns.
    pub unknowns: usize,
    /// Nonzeros of C_EH + C_HE.
    pub nnz: usize,
    /// Kernel name.
    pub kernel: String,
    /// b/Δx used.
    pub b_over_dx: f64,
    /// Layout name.
    pub layout: String,
    /// Polarization.
    pub polarization: String,
    /// Worst interior residual of condition (9) over the assembled derivatives.
    pub consistency_grad1: Option<f64>,
    /// Wall time of the whole run including assembly (s).
    pub wall_s: f64,
    /// Assembly and dt_max (s).
    pub build_s: f64,
    /// Time stepping alone (s).
    pub step_s: f64,
    /// `(U_end − U_0)/U_0` of the discrete energy after the last drive stopped
    /// (null if a drive acts until the end or the field is zero).
    pub energy_drift: Option<f64>,
    /// Error against the scene's reference at the final time (null without one).
    pub error: Option<ErrorReport>,
    /// Component the error is measured on.
    pub error_component: Option<String>,
    /// Phase error of each probe on the reference component against the exact
    /// solution at the probe's position (cross-correlation shift, see
    /// [`crate::metrics::phase_error`]), at the source's frequency.
    pub probe_phase: Vec<ProbePhase>,
    /// Output folder, if any.
    pub output_dir: Option<String>,
    /// What the global correction did (`kernel.correction = "global"`), else null.
    pub global_correction: Option<GlobalCorrectionReport>,
    /// The Mie comparison (`[reference] kind = "mie_cylinder"`), else null.
    pub scattering_error: Option<ScatteringError>,
    /// The PML (`[boundary]` faces of kind `pml`), else null.
    pub pml: Option<CpmlReport>,
    /// Lossy rows `[E, H]` (conductive materials).
    pub lossy_rows: [usize; 2],
    /// Files written into the output folder, relative to it, besides the snapshots.
    pub files: Vec<String>,
    /// Snapshot steps written (`snapshots/<component>_<step>.npy`, one file per
    /// component and step).
    pub snapshots: usize,
    /// The last snapshot file, relative to the output folder.
    pub last_snapshot: Option<String>,
}

/// `summary.json` of a run that stopped early.
#[derive(Debug, Clone, Serialize)]
pub struct FailedRun {
    /// `"failed"`.
    pub status: String,
    /// Scene name.
    pub scene: String,
    /// Why the run stopped.
    pub reason: String,
    /// Steps asked for.
    pub steps_requested: usize,
    /// Last step whose fields were finite (the steps taken before the failure).
    pub last_good_step: usize,
    /// Snapshot steps written.
    pub snapshots: usize,
    /// The last snapshot written, relative to the output folder.
    pub last_snapshot: Option<String>,
    /// Rows in `probes.csv`.
    pub probe_rows: usize,
    /// Files in the output folder besides the snapshots, relative to it.
    pub files: Vec<String>,
}

/// Phase error of one probe.
#[derive(Debug, Clone, Serialize)]
pub struct ProbePhase {
    /// Probe name.
    pub probe: String,
    /// Time shift (s), positive when the computed signal is late.
    pub shift_s: f64,
    /// Shift as a fraction of the source period.
    pub periods: f64,
}

/// A characteristic frequency of a profile (its carrier or peak frequency; for the
/// Gaussian family 1/(π w), the e⁻¹ point of its spectrum).
fn profile_frequency(p: &crate::source::TimeProfile) -> Option<f64> {
    use crate::source::TimeProfile as T;
    match p {
        T::Sine { frequency, .. }
        | T::HalfSine { frequency, .. }
        | T::Ricker { frequency, .. }
        | T::ModulatedGaussian { frequency, .. } => Some(*frequency),
        T::Gaussian { width, .. } | T::GaussianDerivative { width, .. } => {
            Some(1.0 / (std::f64::consts::PI * width))
        }
        T::Tabulated(_) => None,
    }
}

/// A scene ready to step.
pub struct Simulation {
    /// The scene.
    pub scene: Scene,
    /// Particles.
    pub arrangement: Arrangement,
    /// Consistency of the operators.
    pub report: Option<AssemblyReport>,
    /// dt_max.
    pub stability: StabilityEstimate,
    /// What the global correction did, if it was applied.
    pub global_correction: Option<GlobalCorrectionReport>,
    /// Kernel name and b/Δx.
    pub kernel_name: String,
    /// b/Δx.
    pub b_over_dx: f64,
    /// The stepper (owns the operators scaled by dt).
    pub stepper: Stepper,
    /// Steps the scene asks for.
    pub steps: usize,
    /// Probes.
    pub probes: Vec<Probe>,
    /// The PML, if any face has one.
    pub pml: Option<CpmlReport>,
    /// The incident wave of the first plane-wave source, if any.
    pub incident: Option<IncidentWave>,
    /// Running DFTs of the `[[dft]]` tables.
    pub dft: DftAccumulator,
    exact: Option<(ExactSolution, Component)>,
    drives_end: f64,
    build_seconds: f64,
}

impl Simulation {
    /// Builds the model of `scene` and prepares the run.
    pub fn new(scene: Scene) -> Result<Simulation> {
        let model = Model::build(&scene)?;
        Simulation::from_model(scene, model)
    }

    /// Prepares a run of `scene` on an already built (or loaded) model.
    pub fn from_model(scene: Scene, model: Model) -> Result<Simulation> {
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
            walls: _,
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
            check_reference_window(&scene, &arrangement, &operators, ex, *c)?;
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
        match scene.time.operator_values {
            crate::scene::ValuePrecision::F64 => {}
            crate::scene::ValuePrecision::F32 => stepper.use_f32_values(),
            crate::scene::ValuePrecision::Dictionary => {
                stepper.use_value_dictionary();
            }
        }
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
            incident,
            dft,
            exact,
            drives_end,
            build_seconds,
        })
    }

    /// Error of the current fields against the scene's reference, over particles of
    /// the reference component inside the `[reference]` radii.
    pub fn error_now(&self) -> Option<(ErrorReport, Component)> {
        let (exact, c) = self.exact.as_ref()?;
        let r = self.scene.reference.as_ref()?;
        let ops = self.stepper.operators();
        let blk = ops.block(*c)?;
        let set = &self.arrangement.sets[blk.set];
        let t = if c.is_electric() {
            self.stepper.time_e()
        } else {
            self.stepper.time_h()
        };
        let field = if c.is_electric() {
            self.stepper.e()
        } else {
            self.stepper.h()
        };
        let center = exact.center();
        let dim = set.dim();
        let rmax = r.max_radius.unwrap_or(f64::INFINITY);
        let pairs: Vec<(f64, f64)> = (0..set.len())
            .into_par_iter()
            .filter_map(|i| {
                let p = set.position(i);
                let rad = (0..dim)
                    .map(|a| (p[a] - center[a]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if rad < r.min_radius || rad > rmax {
                    return None;
                }
                Some((field[blk.offset + i], exact.value(*c, &p[..dim], t)))
            })
            .collect();
        if pairs.is_empty() {
            // No particle to compare: no score rather than a perfect one.
            return None;
        }
        let (num, ex): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
        Some((ErrorReport::new(&num, &ex), *c))
    }

    /// Components written in snapshots.
    fn snapshot_components(&self) -> Vec<Component> {
        let pol = self.scene.domain.polarization;
        if self.scene.output.components.is_empty() {
            pol.e_components()
                .iter()
                .chain(pol.h_components())
                .copied()
                .collect()
        } else {
            self.scene
                .output
                .components
                .iter()
                .filter_map(|c| Component::parse(c))
                .collect()
        }
    }

    fn write_snapshot(&self, dir: &Path, comps: &[Component]) -> Result<PathBuf> {
        let ops = self.stepper.operators();
        let mut last = dir.to_path_buf();
        for &c in comps {
            let blk = ops.block(c).expect("component");
            let f = if c.is_electric() {
                self.stepper.e()
            } else {
                self.stepper.h()
            };
            last = write_field_npy(
                dir,
                &format!("{}_{:06}", c.name(), self.stepper.steps()),
                &f[blk.offset..blk.offset + blk.len],
            )?;
        }
        Ok(last)
    }

    /// Runs the scene. Observers run between steps at their cadences; probes are
    /// streamed to `probes.csv` and flushed at every snapshot. On a non-finite field
    /// (or SIGINT/SIGTERM once [`super::install_interrupt_handler`] is installed) the
    /// run stops within one step, writes `summary.json` with `status = "failed"`, the
    /// reason and the last good step, and the error names the last good snapshot.
    /// The output folder is claimed first ([`RunFolder::claim`]): locked, and emptied
    /// of an earlier run's outputs.
    pub fn run(&mut self, opts: &RunOptions) -> Result<RunSummary> {
        let t0 = Instant::now();
        let steps = opts.steps.unwrap_or(self.steps);
        let out = &self.scene.output;
        let snap_every = out.snapshot_every;
        let snap_steps = out.snapshot_steps.clone();
        let energy_every = out.energy_every;
        let probe_every = out.probe_every.unwrap_or(1);
        let comps = self.snapshot_components();
        let mut inputs = opts.inputs.clone();
        inputs.extend(self.scene.domain.particles.clone());
        let folder = match &opts.out_dir {
            Some(dir) => Some(RunFolder::claim(dir, &inputs)?),
            None => None,
        };
        let snap_dir = opts.out_dir.as_ref().map(|d| d.join("snapshots"));
        let mut files: Vec<String> = Vec::new();
        let mut stream = None;
        if let Some(f) = &folder {
            let dir = f.path();
            for &c in &comps {
                let blk = self.stepper.operators().block(c).expect("component");
                let name = format!("coords_{}", c.name());
                write_coordinates_npy(dir, &name, &self.arrangement.sets[blk.set])?;
                files.push(format!("{name}.npy"));
            }
            if !self.probes.is_empty() {
                let names: Vec<String> = self.probes.iter().map(|p| p.name.clone()).collect();
                stream = Some(ProbeStream::create(&dir.join("probes.csv"), &names)?);
                files.push("probes.csv".into());
            }
        }
        // Probes kept in memory: only those whose phase error the summary reports.
        let keep: Vec<bool> = self.probes.iter().map(|p| self.wants_phase(p)).collect();
        let mut records = vec![ProbeRecord::default(); self.probes.len()];
        let mut energy: Vec<(usize, f64, f64)> = Vec::new();
        let mut energy_ref: Option<f64> = None;
        let mut energy_last: Option<f64> = None;
        let mut last_snapshot: Option<PathBuf> = None;
        let mut snapshots = 0usize;
        let bar = if opts.progress {
            indicatif::ProgressBar::new(steps as u64)
        } else {
            indicatif::ProgressBar::hidden()
        };
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} step {pos}/{len} [{bar:40}] {per_sec} eta {eta}",
            )
            .expect("template")
            .progress_chars("=> "),
        );
        let dt = self.stepper.dt();
        let t_step = Instant::now();
        let mut failure: Option<Error> = None;
        for s in 0..steps {
            if super::interrupted() {
                failure = Some(Error::Interrupted(format!(
                    "interrupted by a signal after step {}",
                    self.stepper.steps()
                )));
                break;
            }
            let n = self.stepper.steps();
            let quiet_from_here = n as f64 * dt > self.drives_end + dt;
            let want_energy = (energy_every > 0 && n % energy_every == 0)
                || (quiet_from_here && energy_ref.is_none())
                || s + 1 == steps;
            let res = if want_energy {
                self.stepper.step_with_energy().map(Some)
            } else {
                self.stepper.step().map(|_| None)
            };
            match res {
                Err(e) => {
                    failure = Some(e);
                    break;
                }
                Ok(Some(u)) => {
                    if energy_every > 0 && n % energy_every == 0 {
                        energy.push((n, n as f64 * dt, u));
                    }
                    if quiet_from_here {
                        if energy_ref.is_none() {
                            energy_ref = Some(u);
                        }
                        energy_last = Some(u);
                    }
                }
                Ok(None) => {}
            }
            let done = self.stepper.steps();
            if !self.dft.is_empty() {
                let st = &self.stepper;
                self.dft
                    .accumulate(st.e(), st.h(), st.time_e(), st.time_h(), dt);
            }
            if done % probe_every == 0 && !self.probes.is_empty() {
                let (e, h) = (self.stepper.e(), self.stepper.h());
                let (te, th) = (self.stepper.time_e(), self.stepper.time_h());
                let time = |p: &Probe| if p.component.is_electric() { te } else { th };
                for ((p, r), &k) in self.probes.iter().zip(records.iter_mut()).zip(&keep) {
                    if k && r.t.len() < MAX_PHASE_SAMPLES {
                        r.t.push(time(p));
                        r.v.push(p.read(e, h));
                    }
                }
                if let Some(w) = stream.as_mut() {
                    let row = self.probes.iter().map(|p| (time(p), p.read(e, h)));
                    if let Err(e) = w.row(done, row) {
                        failure = Some(e);
                        break;
                    }
                }
            }
            if let Some(dir) = &snap_dir {
                if (snap_every > 0 && done % snap_every == 0)
                    || snap_steps.contains(&done)
                    || s + 1 == steps
                {
                    let written = self.write_snapshot(dir, &comps).and_then(|p| {
                        if let Some(w) = stream.as_mut() {
                            w.flush()?;
                        }
                        Ok(p)
                    });
                    match written {
                        Ok(p) => {
                            snapshots += 1;
                            last_snapshot = Some(p);
                        }
                        Err(e) => {
                            failure = Some(e);
                            break;
                        }
                    }
                }
            }
            bar.inc(1);
        }
        bar.finish_and_clear();
        let step_s = t_step.elapsed().as_secs_f64();
        if let Some(f) = &folder {
            let dir = f.path();
            let mut tail = || -> Result<()> {
                if let Some(w) = stream.as_mut() {
                    w.flush()?;
                }
                files.extend(self.dft.write(dir)?);
                if !energy.is_empty() {
                    let mut text = String::from("step,t,energy\n");
                    for (n, t, u) in &energy {
                        text.push_str(&format!("{n},{t:e},{u:e}\n"));
                    }
                    write_atomic(&dir.join("energy.csv"), text.as_bytes())?;
                    files.push("energy.csv".into());
                }
                Ok(())
            };
            if let Err(e) = tail() {
                failure.get_or_insert(e);
            }
        }
        let relative = |p: &Path| {
            opts.out_dir
                .as_ref()
                .and_then(|d| p.strip_prefix(d).ok())
                .unwrap_or(p)
                .display()
                .to_string()
        };
        if let Some(e) = failure {
            let kept = match &last_snapshot {
                Some(p) => format!("; last good snapshot: {}", p.display()),
                None => String::new(),
            };
            if let Some(f) = &folder {
                let failed = FailedRun {
                    status: "failed".into(),
                    scene: self.scene.name.clone(),
                    reason: e.to_string(),
                    steps_requested: steps,
                    last_good_step: self.stepper.steps().saturating_sub(match e {
                        Error::NonFinite(_) => 1,
                        _ => 0,
                    }),
                    snapshots,
                    last_snapshot: last_snapshot.as_deref().map(relative),
                    probe_rows: stream.as_ref().map_or(0, ProbeStream::rows),
                    files: files.clone(),
                };
                let text = serde_json::to_string_pretty(&failed).expect("summary serialises");
                // The run's own error is the one to report; a full disk may refuse this.
                let _ = write_atomic(&f.path().join("summary.json"), text.as_bytes());
            }
            return Err(match e {
                Error::NonFinite(m) => Error::NonFinite(format!("{m}{kept}")),
                Error::Interrupted(m) => Error::Interrupted(format!("{m}{kept}")),
                other => other,
            });
        }
        let error = self.error_now();
        let probe_phase = self.probe_phases(&records);
        let energy_drift = match (energy_ref, energy_last) {
            (Some(a), Some(b)) if a != 0.0 => Some((b - a) / a),
            _ => None,
        };
        let ops = self.stepper.operators();
        if folder.is_some() {
            files.push("summary.json".into());
        }
        let summary = RunSummary {
            status: "completed".into(),
            scene: self.scene.name.clone(),
            steps: self.stepper.steps(),
            dt,
            dt_max: self.stability.dt_max,
            courant: dt / self.stability.dt_max,
            particles: self.arrangement.particle_count(),
            unknowns: ops.e_len() + ops.h_len(),
            nnz: ops.nnz(),
            kernel: self.kernel_name.clone(),
            b_over_dx: self.b_over_dx,
            layout: self
                .arrangement
                .layout
                .map(|l| l.name().to_string())
                .unwrap_or_else(|| "file".into()),
            polarization: self.scene.domain.polarization.name().into(),
            consistency_grad1: self.report.as_ref().map(|r| r.worst_interior_grad1()),
            wall_s: self.build_seconds + t0.elapsed().as_secs_f64(),
            build_s: self.build_seconds,
            step_s,
            energy_drift,
            error_component: error.as_ref().map(|(_, c)| c.name().to_string()),
            error: error.map(|(e, _)| e),
            probe_phase,
            output_dir: opts.out_dir.as_ref().map(|d| d.display().to_string()),
            global_correction: self.global_correction.clone(),
            scattering_error: mie_error(
                &self.scene,
                &self.arrangement,
                self.stepper.operators(),
                &self.dft,
                self.incident.as_ref(),
            )?,
            pml: self.pml.clone(),
            lossy_rows: self.stepper.lossy_rows().into(),
            files,
            snapshots,
            last_snapshot: last_snapshot.as_deref().map(relative),
        };
        if let Some(f) = &folder {
            let text = serde_json::to_string_pretty(&summary).expect("summary serialises");
            write_atomic(&f.path().join("summary.json"), text.as_bytes())?;
        }
        Ok(summary)
    }

    /// Whether the summary reports a phase error for `p` (so its samples are kept).
    fn wants_phase(&self, p: &Probe) -> bool {
        let Some((_, c)) = &self.exact else {
            return false;
        };
        p.component == *c
            && self
                .scene
                .sources
                .first()
                .and_then(|s| profile_frequency(&s.profile))
                .is_some()
    }

    /// Phase errors of the probes that record the reference component.
    fn probe_phases(&self, records: &[ProbeRecord]) -> Vec<ProbePhase> {
        let Some((exact, c)) = &self.exact else {
            return Vec::new();
        };
        let Some(f) = self
            .scene
            .sources
            .first()
            .and_then(|s| profile_frequency(&s.profile))
        else {
            return Vec::new();
        };
        self.probes
            .iter()
            .zip(records)
            .filter(|(p, r)| p.component == *c && r.t.len() >= 3)
            .filter_map(|(p, r)| {
                let ex: Vec<f64> =
                    r.t.iter()
                        .map(|&t| exact.value(*c, &p.position, t))
                        .collect();
                crate::metrics::phase_error(&r.t, &r.v, &ex, f)
                    .ok()
                    .map(|pe| ProbePhase {
                        probe: p.name.clone(),
                        shift_s: pe.shift,
                        periods: pe.periods,
                    })
            })
            .collect()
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
