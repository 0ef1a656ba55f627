//! The run loop: steps, observers at their cadences, outputs and the summary
//! ([`super::summary`]); the run is prepared in [`super::setup`].

use super::dft::DftAccumulator;
use super::exact::ExactSolution;
use super::observers::{Probe, ProbeRecord};
use super::plane_wave::IncidentWave;
use super::probe_stream::ProbeStream;
use super::progress::StepProgress;
use super::run_folder::RunFolder;
use super::scattering_error::mie_error;
use super::summary::{FailedRun, ProbePhase, RunSummary};
use super::vtk_snapshots::VtkSnapshots;
use crate::boundary::{BoundaryResiduals, CpmlReport};
use crate::error::{Error, Result};
use crate::io::{write_atomic, write_coordinates_npy, write_field_npy};
use crate::maxwell::{AssemblyReport, GlobalCorrectionReport};
use crate::metrics::ErrorReport;
use crate::particles::{Arrangement, Component};
use crate::scene::Scene;
use crate::stepper::{StabilityEstimate, Stepper};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Called at the end of a completed run with the output folder (still claimed by the
/// run, probes flushed); returns the files it wrote, relative to the folder, which the
/// summary lists. `sph-op step` draws its pictures here.
pub type RunFinisher =
    std::sync::Arc<dyn Fn(&Simulation, &Path) -> Result<Vec<String>> + Send + Sync>;

/// How to run.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Override of the scene's step count.
    pub steps: Option<usize>,
    /// Folder for outputs (probes, energy, snapshots, summary); none: nothing written.
    pub out_dir: Option<PathBuf>,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Files the run reads (scene, operator file); none may lie inside `out_dir`.
    pub inputs: Vec<PathBuf>,
    /// Last outputs of a completed run with an output folder (none: nothing more).
    pub finish: Option<RunFinisher>,
}

impl std::fmt::Debug for RunOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("steps", &self.steps)
            .field("out_dir", &self.out_dir)
            .field("progress", &self.progress)
            .field("inputs", &self.inputs)
            .field("finish", &self.finish.as_ref().map(|_| "Fn"))
            .finish()
    }
}

/// Samples kept in memory per probe for the phase error (64 MiB per probe); beyond
/// them the probe is still written to `probes.csv` but gets no phase error.
pub const MAX_PHASE_SAMPLES: usize = 1 << 22;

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
    /// (8)/(9) on the rows at the domain faces before and after the walls (absent for
    /// operators read from a file).
    pub boundary_residuals: Option<BoundaryResiduals>,
    /// The incident wave of the first plane-wave source, if any.
    pub incident: Option<IncidentWave>,
    /// Running DFTs of the `[[dft]]` tables.
    pub dft: DftAccumulator,
    pub(super) exact: Option<(ExactSolution, Vec<Component>)>,
    pub(super) drives_end: f64,
    pub(super) build_seconds: f64,
}

impl Simulation {
    /// Error of the current fields against the scene's reference, over the particles
    /// of the reference components inside the `[reference]` radii (one rel. L2 over
    /// all of them when the reference is a vector field), with the name of what was
    /// compared (`Ez`, or `E` for every E component).
    pub fn error_now(&self) -> Option<(ErrorReport, String)> {
        let (exact, comps) = self.exact.as_ref()?;
        let r = self.scene.reference.as_ref()?;
        let center = exact.center();
        let rmax = r.max_radius.unwrap_or(f64::INFINITY);
        let mut num = Vec::new();
        let mut ex = Vec::new();
        for c in comps {
            let blk = self.stepper.block(*c)?;
            let set = &self.arrangement.sets[blk.set];
            let (t, field) = if c.is_electric() {
                (self.stepper.time_e(), self.stepper.e())
            } else {
                (self.stepper.time_h(), self.stepper.h())
            };
            let dim = set.dim();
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
            for (a, b) in pairs {
                num.push(a);
                ex.push(b);
            }
        }
        if num.is_empty() {
            // No particle to compare: no score rather than a perfect one.
            return None;
        }
        let pol = self.scene.domain.polarization;
        let name = if comps.len() > 1 && comps[..] == *pol.e_components() {
            "E".to_string()
        } else if comps.len() > 1 && comps[..] == *pol.h_components() {
            "H".to_string()
        } else {
            comps.iter().map(|c| c.name()).collect::<Vec<_>>().join("+")
        };
        Some((ErrorReport::new(&num, &ex), name))
    }

    /// Components written in snapshots (`output.components`, default every component
    /// of the polarization).
    pub fn snapshot_components(&self) -> Vec<Component> {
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

    /// The particles of component `c` in the `output.slice` of the scene (`None`: no
    /// slice, every particle): the indices within its set whose coordinate along the
    /// slice axis lies in `[position − Δx/2, position + Δx/2)`.
    pub fn slice_indices(&self, c: Component) -> Option<Vec<usize>> {
        let slice = self.scene.output.slice.as_ref()?;
        let axis = crate::scene::slice_axis(&self.scene, slice).ok()?;
        let blk = self.stepper.block(c)?;
        let coords = self.arrangement.sets[blk.set].axis(axis);
        let half = 0.5 * self.arrangement.dx;
        let (lo, hi) = (slice.position - half, slice.position + half);
        Some(
            (0..coords.len())
                .filter(|&i| coords[i] >= lo && coords[i] < hi)
                .collect(),
        )
    }

    /// Writes one snapshot of `comps`, each restricted to its slice indices.
    fn write_snapshot(
        &self,
        dir: &Path,
        comps: &[Component],
        slices: &[Option<Vec<usize>>],
    ) -> Result<PathBuf> {
        let mut last = dir.to_path_buf();
        for (&c, slice) in comps.iter().zip(slices) {
            let blk = self.stepper.block(c).expect("component");
            let f = if c.is_electric() {
                self.stepper.e()
            } else {
                self.stepper.h()
            };
            let all = &f[blk.offset..blk.offset + blk.len];
            let name = format!("{}_{:06}", c.name(), self.stepper.steps());
            last = match slice {
                Some(idx) => {
                    let values: Vec<f64> = idx.iter().map(|&i| all[i]).collect();
                    write_field_npy(dir, &name, &values)?
                }
                None => write_field_npy(dir, &name, all)?,
            };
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
        let slices: Vec<Option<Vec<usize>>> =
            comps.iter().map(|&c| self.slice_indices(c)).collect();
        let mut inputs = opts.inputs.clone();
        inputs.extend(self.scene.domain.particles.clone());
        let folder = match &opts.out_dir {
            Some(dir) => Some(RunFolder::claim(dir, &inputs)?),
            None => None,
        };
        let snap_dir = opts.out_dir.as_ref().map(|d| d.join("snapshots"));
        let mut files: Vec<String> = Vec::new();
        let mut stream = None;
        let writes_npy = self.scene.output.writes_npy();
        let mut vtk = match (&folder, self.scene.output.writes_vtk()) {
            (Some(_), true) => Some(VtkSnapshots::new(
                self.scene.domain.polarization,
                &self.arrangement,
                &self.stepper,
                &comps,
                &slices,
            )),
            _ => None,
        };
        if let Some(f) = &folder {
            let dir = f.path();
            for (&c, slice) in comps.iter().zip(&slices).filter(|_| writes_npy) {
                let blk = self.stepper.block(c).expect("component");
                let name = format!("coords_{}", c.name());
                let set = &self.arrangement.sets[blk.set];
                match slice {
                    Some(idx) => write_coordinates_npy(dir, &name, &set.permuted(idx))?,
                    None => write_coordinates_npy(dir, &name, set)?,
                };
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
        let bar = StepProgress::new(steps, opts.progress);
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
            let want_energy = (energy_every > 0 && n.is_multiple_of(energy_every))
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
                    if energy_every > 0 && n.is_multiple_of(energy_every) {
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
            if done.is_multiple_of(probe_every) && !self.probes.is_empty() {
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
            if let (Some(dir), Some(run_dir)) = (&snap_dir, &opts.out_dir) {
                if (snap_every > 0 && done.is_multiple_of(snap_every))
                    || snap_steps.contains(&done)
                    || s + 1 == steps
                {
                    let written = (|| -> Result<PathBuf> {
                        let mut last = dir.clone();
                        if writes_npy {
                            last = self.write_snapshot(dir, &comps, &slices)?;
                        }
                        if let Some(v) = vtk.as_mut() {
                            last = v.write(run_dir, &self.arrangement, &self.stepper)?;
                        }
                        if let Some(w) = stream.as_mut() {
                            w.flush()?;
                        }
                        Ok(last)
                    })();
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
            bar.inc();
        }
        bar.finish();
        let step_s = t_step.elapsed().as_secs_f64();
        if let Some(f) = &folder {
            let dir = f.path();
            let mut tail = || -> Result<()> {
                if let Some(w) = stream.as_mut() {
                    w.flush()?;
                }
                if let Some(v) = &vtk {
                    files.extend(v.series_files());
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
            if let (None, Some(finish)) = (&failure, &opts.finish) {
                match finish(self, dir) {
                    Ok(written) => files.extend(written),
                    Err(e) => failure = Some(e),
                }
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
        let [eh, he] = self.stepper.operator_shapes();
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
            unknowns: eh.0 + he.0,
            nnz: eh.2 + he.2,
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
            error_component: error.as_ref().map(|(_, c)| c.clone()),
            error: error.map(|(e, _)| e),
            probe_phase,
            output_dir: opts.out_dir.as_ref().map(|d| d.display().to_string()),
            global_correction: self.global_correction.clone(),
            // Only a Mie reference reads the operators (which stencil storage would
            // rebuild).
            scattering_error: match self.scene.reference.as_ref().map(|r| r.kind) {
                Some(crate::scene::ReferenceKind::MieCylinder) => mie_error(
                    &self.scene,
                    &self.arrangement,
                    self.stepper.operators(),
                    &self.dft,
                    self.incident.as_ref(),
                )?,
                _ => None,
            },
            pml: self.pml.clone(),
            boundary_residuals: self.boundary_residuals.clone(),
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
        let Some((_, cs)) = &self.exact else {
            return false;
        };
        cs.contains(&p.component)
            && self
                .scene
                .sources
                .first()
                .and_then(|s| s.profile.characteristic_frequency())
                .is_some()
    }

    /// Phase errors of the probes that record the reference component.
    fn probe_phases(&self, records: &[ProbeRecord]) -> Vec<ProbePhase> {
        let Some((exact, cs)) = &self.exact else {
            return Vec::new();
        };
        let Some(f) = self
            .scene
            .sources
            .first()
            .and_then(|s| s.profile.characteristic_frequency())
        else {
            return Vec::new();
        };
        self.probes
            .iter()
            .zip(records)
            .filter(|(p, r)| cs.contains(&p.component) && r.t.len() >= 3)
            .filter_map(|(p, r)| {
                let ex: Vec<f64> =
                    r.t.iter()
                        .map(|&t| exact.value(p.component, &p.position, t))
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
