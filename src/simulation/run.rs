//! The run loop: steps, with the observers (energy, DFTs, probes, snapshots) at their
//! cadences, then the summary ([`super::summary`]); the run is prepared in
//! [`super::setup`].

use super::dft::DftAccumulator;
use super::energy_log::EnergyLog;
use super::exact::ExactSolution;
use super::observers::Probe;
use super::plane_wave::IncidentWave;
use super::probe_phase::PhaseSamples;
use super::probe_stream::ProbeStream;
use super::progress::StepProgress;
use super::run_folder::RunFolder;
use super::run_options::RunOptions;
use super::snapshots::SnapshotWriter;
use super::summary::{CompletedRun, FailedRun, RunSummary};
use crate::boundary::{BoundaryResiduals, CpmlReport};
use crate::error::{Error, Result};
use crate::io::write_atomic;
use crate::maxwell::{AssemblyReport, GlobalCorrectionReport};
use crate::particles::{Arrangement, Component};
use crate::scene::Scene;
use crate::stepper::{StabilityEstimate, Stepper};
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    /// How the operators were built (the summary's `assembly`).
    pub(super) assembly: &'static str,
    /// Wall time of [`Simulation::from_model`] (s).
    pub(super) setup_seconds: f64,
}

impl Simulation {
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
        let probe_every = out.probe_every.unwrap_or(1);
        let mut energy = EnergyLog::new(out.energy_every);
        let mut inputs = opts.inputs.clone();
        if let Some(files) = &self.scene.domain.particles {
            inputs.extend(files.paths().into_iter().map(std::path::Path::to_path_buf));
        }
        let folder = match &opts.out_dir {
            Some(dir) => Some(RunFolder::claim(dir, &inputs)?),
            None => None,
        };
        let mut snapshots = SnapshotWriter::new(self, folder.is_some());
        let mut files: Vec<String> = Vec::new();
        let mut stream = None;
        if let Some(f) = &folder {
            let dir = f.path();
            files.extend(snapshots.write_coordinates(self, dir)?);
            if !self.probes.is_empty() {
                let names: Vec<String> = self.probes.iter().map(|p| p.name.clone()).collect();
                stream = Some(ProbeStream::create(&dir.join("probes.csv"), &names)?);
                files.push("probes.csv".into());
            }
        }
        let mut phase_samples = PhaseSamples::new(self);
        // (time, value) of every probe at the current step, reused across steps.
        let mut samples: Vec<(f64, f64)> = Vec::with_capacity(self.probes.len());
        let mut last_snapshot: Option<PathBuf> = None;
        let mut snapshot_count = 0usize;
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
            let quiet = n as f64 * dt > self.drives_end + dt;
            let res = if energy.wanted(n, quiet, s + 1 == steps) {
                self.stepper.step_with_energy().map(Some)
            } else {
                self.stepper.step().map(|_| None)
            };
            match res {
                Err(e) => {
                    failure = Some(e);
                    break;
                }
                Ok(Some(u)) => energy.record(n, n as f64 * dt, u, quiet),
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
                samples.clear();
                samples.extend(self.probes.iter().map(|p| (time(p), p.read(e, h))));
                phase_samples.push(&samples);
                if let Some(w) = stream.as_mut() {
                    if let Err(e) = w.row(done, samples.iter().copied()) {
                        failure = Some(e);
                        break;
                    }
                }
            }
            let snapshot_due = (snap_every > 0 && done.is_multiple_of(snap_every))
                || snap_steps.contains(&done)
                || s + 1 == steps;
            if let (Some(run_dir), true) = (&opts.out_dir, snapshot_due) {
                let written = snapshots.write(self, run_dir).and_then(|last| {
                    if let Some(w) = stream.as_mut() {
                        w.flush()?;
                    }
                    Ok(last)
                });
                match written {
                    Ok(p) => {
                        snapshot_count += 1;
                        last_snapshot = Some(p);
                    }
                    Err(e) => {
                        failure = Some(e);
                        break;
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
                files.extend(snapshots.series_files());
                files.extend(self.dft.write(dir, |c| self.given_order(c))?);
                files.extend(energy.write_csv(dir)?.map(String::from));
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
                    snapshots: snapshot_count,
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
        if folder.is_some() {
            files.push("summary.json".into());
        }
        let summary = self.completed_summary(CompletedRun {
            wall_s: t0.elapsed().as_secs_f64(),
            step_s,
            energy_drift: energy.drift(),
            probe_phase: self.probe_phases(&phase_samples),
            output_dir: opts.out_dir.as_ref().map(|d| d.display().to_string()),
            files,
            snapshots: snapshot_count,
            last_snapshot: last_snapshot.as_deref().map(relative),
        })?;
        if let Some(f) = &folder {
            let text = serde_json::to_string_pretty(&summary).expect("summary serialises");
            write_atomic(&f.path().join("summary.json"), text.as_bytes())?;
        }
        Ok(summary)
    }
}
