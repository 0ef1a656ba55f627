//! The energy of a run: the rows of `energy.csv` (every `output.energy_every` steps)
//! and the drift once the drives are off.
//!
//! The energy is the leapfrog's discrete energy ([`crate::stepper::Stepper::step_with_energy`]);
//! the drift is (U_last − U_ref)/U_ref with U_ref the first energy measured after the
//! last drive ended (plus one step) and U_last the last one of the run — zero for a
//! lossless pair up to rounding, since the leapfrog conserves its discrete energy.

use crate::error::Result;
use crate::io::write_csv_atomic;
use std::path::Path;

/// Energy samples of one run.
pub(super) struct EnergyLog {
    every: usize,
    /// (step, time (s), energy) every `every` steps.
    rows: Vec<(usize, f64, f64)>,
    reference: Option<f64>,
    last: Option<f64>,
}

impl EnergyLog {
    /// Samples every `every` steps (0: no `energy.csv`, drift only).
    pub(super) fn new(every: usize) -> Self {
        EnergyLog {
            every,
            rows: Vec::new(),
            reference: None,
            last: None,
        }
    }

    /// Whether step `n` must measure the energy: a row is due, or the drives have just
    /// gone quiet (`quiet`) and the drift has no reference yet, or it is the run's
    /// `last` step (the drift's end point).
    pub(super) fn wanted(&self, n: usize, quiet: bool, last: bool) -> bool {
        self.row_due(n) || (quiet && self.reference.is_none()) || last
    }

    fn row_due(&self, n: usize) -> bool {
        self.every > 0 && n.is_multiple_of(self.every)
    }

    /// Records energy `u` measured at step `n`, time `t`.
    pub(super) fn record(&mut self, n: usize, t: f64, u: f64, quiet: bool) {
        if self.row_due(n) {
            self.rows.push((n, t, u));
        }
        if quiet {
            self.reference.get_or_insert(u);
            self.last = Some(u);
        }
    }

    /// (U_last − U_ref)/U_ref, when both were measured and U_ref ≠ 0.
    pub(super) fn drift(&self) -> Option<f64> {
        match (self.reference, self.last) {
            (Some(a), Some(b)) if a != 0.0 => Some((b - a) / a),
            _ => None,
        }
    }

    /// Writes `energy.csv` (`step,t,energy`) into `dir` if any row was recorded;
    /// returns its name.
    pub(super) fn write_csv(&self, dir: &Path) -> Result<Option<&'static str>> {
        if self.rows.is_empty() {
            return Ok(None);
        }
        let rows = self
            .rows
            .iter()
            .map(|(n, t, u)| [n.to_string(), format!("{t:e}"), format!("{u:e}")]);
        write_csv_atomic(&dir.join("energy.csv"), &["step", "t", "energy"], rows)?;
        Ok(Some("energy.csv"))
    }
}
