//! The two products of a leapfrog step and the E drives in one pass over memory, in
//! the order of a [`FusedSchedule`].
//!
//! Per thread, stage by stage: `E ← E + C_EH H` on the rows of tile k, the E drives
//! on those rows, then `H ← H + C_HE E` on the H rows of stage k; after the threads
//! join, the deferred H rows. Every row is summed by the same serial row kernel as
//! the plain step's products ([`ValueStore::rows_add`]) and every drive entry is
//! applied after its row's product and before any H row reads it, in the order of
//! the drives, so the fields are bitwise those of the plain step.

use super::fused_schedule::{FusedSchedule, RowRange};
use super::shared_field::SharedField;
use super::state::{Drive, DriveMode};
use super::ValueStore;
use crate::operator::SparseMatrix;
use rayon::prelude::*;

/// An operator as the stepper stores it: the storage and the CSR matrix it may
/// step from (see [`ValueStore::apply`]).
pub(super) type StoredOperator<'a> = (&'a ValueStore, &'a SparseMatrix);

/// The E drive entries of each tile, in the order the plain step applies them.
#[derive(Debug, Clone, Default)]
pub(super) struct TileDrives {
    /// `(drive index, entry index)` of tile k: `entries[ptr[k] .. ptr[k + 1]]`.
    ptr: Vec<usize>,
    entries: Vec<(u32, u32)>,
    /// Number of drives the grouping was made for.
    drives: usize,
}

impl TileDrives {
    /// Groups the entries of the E drives among `drives` by the tile of their row.
    pub(super) fn new(schedule: &FusedSchedule, drives: &[Drive]) -> Self {
        let tiles = schedule.tiles();
        let mut tagged: Vec<(usize, u32, u32)> = Vec::new();
        for (d, drive) in drives.iter().enumerate().filter(|(_, d)| d.on_e) {
            for (k, &(i, _, _)) in drive.entries.iter().enumerate() {
                tagged.push((schedule.tile_of(i), d as u32, k as u32));
            }
        }
        // Stable: within a tile, drives in order and each drive's entries in order.
        tagged.sort_by_key(|t| t.0);
        let mut ptr = vec![0usize; tiles + 1];
        for t in &tagged {
            ptr[t.0 + 1] += 1;
        }
        for k in 0..tiles {
            ptr[k + 1] += ptr[k];
        }
        TileDrives {
            ptr,
            entries: tagged.into_iter().map(|t| (t.1, t.2)).collect(),
            drives: drives.len(),
        }
    }

    /// Whether the grouping was made for `drives` drives.
    pub(super) fn made_for(&self, drives: usize) -> bool {
        self.drives == drives && !self.ptr.is_empty()
    }

    fn of_tile(&self, k: usize) -> &[(u32, u32)] {
        &self.entries[self.ptr[k]..self.ptr[k + 1]]
    }
}

/// What the fused pass needs besides the fields.
pub(super) struct FusedPass<'a> {
    pub schedule: &'a FusedSchedule,
    pub c_eh: StoredOperator<'a>,
    pub c_he: StoredOperator<'a>,
    pub drives: &'a [Drive],
    pub tile_drives: &'a TileDrives,
    /// Per drive: `Some(stage time)` if it is an E drive acting in this step.
    pub acting: &'a [Option<f64>],
}

impl FusedPass<'_> {
    /// Runs the pass on `e` and `h`; returns the sums of the updated E and H entries
    /// after the products (the non-finite guard of the plain step).
    ///
    /// # Panics
    /// If a storage is one [`ValueStore::rows_add`] does not serve, or the shapes do
    /// not match.
    pub(super) fn run(&self, e: &mut [f64], h: &mut [f64]) -> (f64, f64) {
        let stages = self.schedule.thread_stages();
        let (se, sh) = {
            // SAFETY: the schedule gives each thread disjoint rows to write and lets it
            // read only rows that no other thread writes meanwhile (see
            // `fused_schedule`); the deferred H rows are touched only after the join.
            let (ef, hf) = unsafe { (SharedField::new(e), SharedField::new(h)) };
            self.threads(stages, ef, hf)
        };
        let e: &[f64] = e;
        // SAFETY: the deferred ranges are disjoint, and E is only read.
        let hf = unsafe { SharedField::new(h) };
        let deferred: f64 = self
            .schedule
            .deferred()
            .par_iter()
            .map(|&(a, b)| {
                let (a, b) = (a as usize, b as usize);
                // SAFETY: each deferred range is updated by one task only.
                rows(self.c_he, e, a, unsafe { hf.rows_mut(a, b) })
            })
            .sum();
        (se, sh + deferred)
    }

    /// The stage ranges `bounds[0] .. bounds[last]`, halved with `rayon::join`.
    fn threads(&self, bounds: &[usize], ef: SharedField<'_>, hf: SharedField<'_>) -> (f64, f64) {
        if bounds.len() == 2 {
            return self.stages(bounds[0], bounds[1], ef, hf);
        }
        let mid = bounds.len() / 2;
        let (a, b) = rayon::join(
            || self.threads(&bounds[..=mid], ef, hf),
            || self.threads(&bounds[mid..], ef, hf),
        );
        (a.0 + b.0, a.1 + b.1)
    }

    /// Stages `from .. to` on one thread.
    fn stages(
        &self,
        from: usize,
        to: usize,
        ef: SharedField<'_>,
        hf: SharedField<'_>,
    ) -> (f64, f64) {
        let (mut se, mut sh) = (0.0, 0.0);
        for k in from..to {
            for &(a, b) in self.schedule.e_rows(k) {
                se += self.update(self.c_eh, &hf, ef, (a, b));
            }
            for &(d, x) in self.tile_drives.of_tile(k) {
                let d = d as usize;
                let Some(t) = self.acting[d] else { continue };
                let drive = &self.drives[d];
                let (i, amp, tau) = drive.entries[x as usize];
                let v = amp * (drive.signal)(t - tau);
                // SAFETY: row i is in tile k of this thread (TileDrives groups by tile),
                // which no other thread reads or writes during the pass.
                unsafe {
                    ef.update(i, |old| match drive.mode {
                        DriveMode::Impose => v,
                        DriveMode::Add => old + v,
                    })
                };
            }
            for &(a, b) in self.schedule.h_rows(k) {
                sh += self.update(self.c_he, &ef, hf, (a, b));
            }
        }
        (se, sh)
    }

    /// `y ← y + A x` on the rows `range` of `y`.
    fn update(
        &self,
        op: StoredOperator<'_>,
        x: &SharedField<'_>,
        y: SharedField<'_>,
        (a, b): RowRange,
    ) -> f64 {
        let (a, b) = (a as usize, b as usize);
        // SAFETY: the rows are this thread's (the schedule), and `x` is the other
        // vector, so the slice does not overlap what this call reads.
        let ys = unsafe { y.rows_mut(a, b) };
        rows(op, x, a, ys)
    }
}

/// Rows `first ..` of `op` on input `x`, through the storage's serial row kernel.
fn rows<X: super::spmv::Gather + ?Sized>(
    (store, a): StoredOperator<'_>,
    x: &X,
    first: usize,
    ys: &mut [f64],
) -> f64 {
    store
        .rows_add(a, x, first, ys)
        .expect("fused step: a storage with a row kernel")
}
