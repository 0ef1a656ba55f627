//! The phase error of the probes that record the reference component: their samples
//! are kept in memory during the run (only theirs), then compared with the exact
//! solution at the source's characteristic frequency ([`crate::metrics::phase_error`]).

use super::observers::{Probe, ProbeRecord};
use super::run::Simulation;
use super::summary::ProbePhase;

/// Samples kept in memory per probe for the phase error (64 MiB per probe); beyond
/// them the probe is still written to `probes.csv` but gets no phase error.
pub(super) const MAX_PHASE_SAMPLES: usize = 1 << 22;

/// The in-memory samples of the probes whose phase error the summary reports.
pub(super) struct PhaseSamples {
    keep: Vec<bool>,
    records: Vec<ProbeRecord>,
}

impl PhaseSamples {
    /// Keeps the samples of the probes of `sim` that have a phase error.
    pub(super) fn new(sim: &Simulation) -> Self {
        PhaseSamples {
            keep: sim.probes.iter().map(|p| sim.wants_phase(p)).collect(),
            records: vec![ProbeRecord::default(); sim.probes.len()],
        }
    }

    /// Adds the kept probes' entries of `samples` (time, value; one per probe) up to
    /// [`MAX_PHASE_SAMPLES`] each.
    pub(super) fn push(&mut self, samples: &[(f64, f64)]) {
        for ((&(t, v), r), &k) in samples.iter().zip(self.records.iter_mut()).zip(&self.keep) {
            if k && r.t.len() < MAX_PHASE_SAMPLES {
                r.t.push(t);
                r.v.push(v);
            }
        }
    }
}

impl Simulation {
    /// The frequency of the phase error: the first source's characteristic frequency.
    fn phase_frequency(&self) -> Option<f64> {
        self.scene
            .sources
            .first()
            .and_then(|s| s.profile.characteristic_frequency())
    }

    /// Whether the summary reports a phase error for `p` (so its samples are kept).
    fn wants_phase(&self, p: &Probe) -> bool {
        let Some((_, cs)) = &self.exact else {
            return false;
        };
        cs.contains(&p.component) && self.phase_frequency().is_some()
    }

    /// Phase errors of the probes that record the reference component.
    pub(super) fn probe_phases(&self, samples: &PhaseSamples) -> Vec<ProbePhase> {
        let (Some((exact, cs)), Some(f)) = (&self.exact, self.phase_frequency()) else {
            return Vec::new();
        };
        self.probes
            .iter()
            .zip(&samples.records)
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
