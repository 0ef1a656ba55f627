//! The two products of a leapfrog step and the E-side work between them in one pass
//! over memory, in the order of a [`FusedSchedule`].
//!
//! Per thread, stage by stage: `E ← E + C_EH H` on the rows of tile k, then on those
//! rows the E PML auxiliary fields, the E drives and the E loss, then
//! `H ← H + C_HE E` on the H rows of stage k; after the threads join, the deferred H
//! rows. Every row is summed by the same serial row kernel as the plain step's
//! products ([`ValueStore::rows_add`]), and the per-row work of the PML, the drives
//! and the loss runs with the same arithmetic, after its row's product and before any
//! H row reads it, in the plain step's order on that row; the PML terms read H only
//! at entries of their E row's support, which the schedule counts as read by that
//! row. So the fields are bitwise those of the plain step.

use super::fused_schedule::{FusedSchedule, RowRange};
use super::loss::LossRows;
use super::shared_field::SharedField;
use super::spmv::Gather;
use super::state::{Drive, DriveMode};
use super::ValueStore;
use crate::boundary::{PmlStage, PmlTerm};
use crate::operator::SparseMatrix;
use rayon::prelude::*;

/// An operator as the stepper stores it: the storage and the CSR matrix it may
/// step from (see [`ValueStore::apply`]).
pub(super) type StoredOperator<'a> = (&'a ValueStore, &'a SparseMatrix);

/// Per-row work of the E stage grouped by the tile of its row: pairs `(a, b)` naming
/// the work (a drive and its entry, a PML term and its row, a lossy row), each tile's
/// in the order the plain step does them.
#[derive(Debug, Clone, Default)]
pub(super) struct TileEntries {
    /// Pairs of tile k: `entries[ptr[k] .. ptr[k + 1]]`.
    ptr: Vec<usize>,
    entries: Vec<(u32, u32)>,
}

impl TileEntries {
    /// Groups `(E row, a, b)` by the tile of the row; within a tile the pairs keep the
    /// order of `items`.
    pub(super) fn new(
        schedule: &FusedSchedule,
        items: impl IntoIterator<Item = (usize, u32, u32)>,
    ) -> Self {
        let tiles = schedule.tiles();
        let mut tagged: Vec<(usize, u32, u32)> = items
            .into_iter()
            .map(|(i, a, b)| (schedule.tile_of(i), a, b))
            .collect();
        // Stable: the order of `items` within a tile.
        tagged.sort_by_key(|t| t.0);
        let mut ptr = vec![0usize; tiles + 1];
        for t in &tagged {
            ptr[t.0 + 1] += 1;
        }
        for k in 0..tiles {
            ptr[k + 1] += ptr[k];
        }
        TileEntries {
            ptr,
            entries: tagged.into_iter().map(|t| (t.1, t.2)).collect(),
        }
    }

    /// The E drive entries, drive by drive and each drive's entries in order.
    pub(super) fn of_drives(schedule: &FusedSchedule, drives: &[Drive]) -> Self {
        Self::new(
            schedule,
            drives
                .iter()
                .enumerate()
                .filter(|(_, d)| d.on_e)
                .flat_map(|(d, drive)| {
                    drive
                        .entries
                        .iter()
                        .enumerate()
                        .map(move |(k, &(i, _, _))| (i, d as u32, k as u32))
                }),
        )
    }

    /// The rows of the E PML terms, term by term and each term's rows in order.
    pub(super) fn of_pml(schedule: &FusedSchedule, pml: &PmlStage) -> Self {
        Self::new(
            schedule,
            pml.terms().iter().enumerate().flat_map(|(t, term)| {
                term.rows
                    .iter()
                    .enumerate()
                    .map(move |(k, &i)| (i as usize, t as u32, k as u32))
            }),
        )
    }

    /// The lossy E rows, in order.
    pub(super) fn of_loss(schedule: &FusedSchedule, loss: Option<&LossRows>) -> Self {
        let rows = loss.map_or(&[][..], LossRows::rows);
        Self::new(
            schedule,
            rows.iter()
                .enumerate()
                .map(|(k, &i)| (i as usize, 0, k as u32)),
        )
    }

    /// Whether the grouping was made for a plan (it is empty before).
    pub(super) fn is_made(&self) -> bool {
        !self.ptr.is_empty()
    }

    fn of_tile(&self, k: usize) -> &[(u32, u32)] {
        &self.entries[self.ptr[k]..self.ptr[k + 1]]
    }
}

/// The per-row work of the E stage besides the product, by tile.
#[derive(Debug, Clone, Default)]
pub(super) struct TileWork {
    pub drives: TileEntries,
    pub pml: TileEntries,
    pub loss: TileEntries,
    /// Number of drives the drive grouping was made for.
    pub drive_count: usize,
}

/// The vectors the threads share during the pass.
#[derive(Clone, Copy)]
struct Fields<'f, 'v> {
    e: SharedField<'f>,
    h: SharedField<'f>,
    /// The auxiliary field of each E PML term.
    psi: &'v [SharedField<'f>],
}

/// What the fused pass needs besides the fields.
pub(super) struct FusedPass<'a> {
    pub schedule: &'a FusedSchedule,
    pub c_eh: StoredOperator<'a>,
    pub c_he: StoredOperator<'a>,
    pub drives: &'a [Drive],
    /// Per drive: `Some(stage time)` if it is an E drive acting in this step.
    pub acting: &'a [Option<f64>],
    /// The E PML terms (their auxiliary fields are passed to [`FusedPass::run`]).
    pub pml: &'a [PmlTerm],
    /// The E loss, its old values saved before the pass.
    pub loss: Option<&'a LossRows>,
    pub work: &'a TileWork,
}

impl FusedPass<'_> {
    /// Runs the pass on `e` and `h`; returns the sums of the updated E and H entries
    /// after the products (the non-finite guard of the plain step).
    ///
    /// # Panics
    /// If the shapes do not match.
    pub(super) fn run(&self, e: &mut [f64], h: &mut [f64], psi: &mut [Vec<f64>]) -> (f64, f64) {
        assert_eq!(
            psi.len(),
            self.pml.len(),
            "fused step: PML auxiliary fields"
        );
        let stages = self.schedule.thread_stages();
        let (se, sh) = {
            // SAFETY: the schedule gives each thread disjoint rows to write and lets it
            // read only rows that no other thread writes meanwhile (see
            // `fused_schedule`); the deferred H rows are touched only after the join.
            // A PML auxiliary entry belongs to one E row, so to one tile.
            let (ef, hf) = unsafe { (SharedField::new(e), SharedField::new(h)) };
            let psi: Vec<SharedField<'_>> = psi
                .iter_mut()
                .map(|p| unsafe { SharedField::new(p) })
                .collect();
            let fields = Fields {
                e: ef,
                h: hf,
                psi: &psi,
            };
            self.threads(stages, &fields)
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
    fn threads(&self, bounds: &[usize], fields: &Fields<'_, '_>) -> (f64, f64) {
        if bounds.len() == 2 {
            return self.stages(bounds[0], bounds[1], fields);
        }
        let mid = bounds.len() / 2;
        let (a, b) = rayon::join(
            || self.threads(&bounds[..=mid], fields),
            || self.threads(&bounds[mid..], fields),
        );
        (a.0 + b.0, a.1 + b.1)
    }

    /// Stages `from .. to` on one thread: per tile, the E product, the E PML, the E
    /// drives and the E loss (the plain step's order on each row), then the H rows of
    /// the stage.
    fn stages(&self, from: usize, to: usize, fields: &Fields<'_, '_>) -> (f64, f64) {
        let Fields { e: ef, h: hf, psi } = *fields;
        let (mut se, mut sh) = (0.0, 0.0);
        for k in from..to {
            for &(a, b) in self.schedule.e_rows(k) {
                se += self.update(self.c_eh, &hf, ef, (a, b));
            }
            // SAFETY (this block): every row touched below is in tile k of this thread
            // (TileEntries groups by tile), which no other thread reads or writes
            // during the pass; H is read only at rows the E rows of tile k read, not
            // yet updated (the schedule).
            for &(t, x) in self.work.pml.of_tile(k) {
                let (t, x) = (t as usize, x as usize);
                let term = &self.pml[t];
                let psi = &psi[t];
                let new = term.advance_row(x, psi.at(x), |j| hf.at(j));
                unsafe {
                    psi.update(x, |_| new);
                    ef.update(term.rows[x] as usize, |old| old + new);
                }
            }
            for &(d, x) in self.work.drives.of_tile(k) {
                let d = d as usize;
                let Some(t) = self.acting[d] else { continue };
                let drive = &self.drives[d];
                let (i, amp, tau) = drive.entries[x as usize];
                let v = amp * (drive.signal)(t - tau);
                unsafe {
                    ef.update(i, |old| match drive.mode {
                        DriveMode::Impose => v,
                        DriveMode::Add => old + v,
                    })
                };
            }
            if let Some(loss) = self.loss {
                for &(_, x) in self.work.loss.of_tile(k) {
                    let x = x as usize;
                    unsafe { ef.update(loss.rows()[x] as usize, |plain| loss.lossy(x, plain)) };
                }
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
fn rows<X: Gather + ?Sized>(
    (store, a): StoredOperator<'_>,
    x: &X,
    first: usize,
    ys: &mut [f64],
) -> f64 {
    store.rows_add(a, x, first, ys)
}
