//! The stepper: operators, field buffers and the fixed stage order of a step.

use super::active_set::ActiveSet;
use super::fused_schedule::FusedSchedule;
use super::fused_step::{FusedPass, TileEntries, TileWork};
use super::loss::LossRows;
use super::operator_rows::StoredRows;
use super::run_length::RunLengthWeights;
use super::{csr_bytes, OperatorStorage, ValueStore};
use super::{SpmvKernel, StencilOperator};
use crate::boundary::PmlStage;
use crate::error::{Error, Result};
use crate::maxwell::{ComponentBlock, CurlOperators, CurlRows};
use crate::operator::{RowEntries, SparseMatrix};
use crate::particles::Component;
use std::borrow::Cow;
use std::sync::{Arc, OnceLock};

/// A time signal s(t).
pub type DriveSignal = Arc<dyn Fn(f64) -> f64 + Send + Sync>;

/// How a drive acts on its entries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveMode {
    /// `f_i = a_i · s(t − τ_i)` (hard source, prescribed field).
    Impose,
    /// `f_i += a_i · s(t − τ_i)` (current source; `a_i` carries `−dt/(ε V_i)`).
    Add,
}

/// A source resolved to vector entries.
///
/// Stage times: an E drive in `Impose` mode is evaluated at t^{n+½} (where E lives),
/// in `Add` mode at t^n (the centre of the E update, as a current J^n); an H drive at
/// t^{n+1} and t^{n+½} respectively.
#[derive(Clone)]
pub struct Drive {
    /// True for the E vector, false for H.
    pub on_e: bool,
    /// `(vector index, amplitude a_i, delay τ_i)`.
    pub entries: Vec<(usize, f64, f64)>,
    /// Impose or add.
    pub mode: DriveMode,
    /// The time signal.
    pub signal: DriveSignal,
    /// The drive acts while the stage time is ≤ this (an imposed node is released
    /// afterwards).
    pub until: f64,
    /// The drive acts only in the first `max_steps` steps, if set.
    pub max_steps: Option<usize>,
}

impl std::fmt::Debug for Drive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Drive")
            .field("on_e", &self.on_e)
            .field("entries", &self.entries.len())
            .field("mode", &self.mode)
            .field("until", &self.until)
            .field("max_steps", &self.max_steps)
            .finish()
    }
}

impl Drive {
    /// Whether the drive acts at stage time `t` of step `step`.
    pub fn acts(&self, t: f64, step: usize) -> bool {
        t <= self.until && self.max_steps.is_none_or(|k| step < k)
    }

    /// The stage time at which the drive is evaluated in step `n` (see the type docs).
    pub fn stage_time(&self, n: usize, dt: f64) -> f64 {
        let offset = match (self.on_e, self.mode) {
            (true, DriveMode::Add) => 0.0,
            (true, DriveMode::Impose) | (false, DriveMode::Add) => 0.5,
            (false, DriveMode::Impose) => 1.0,
        };
        (n as f64 + offset) * dt
    }

    fn apply(&self, field: &mut [f64], t: f64, step: usize) {
        if !self.acts(t, step) {
            return;
        }
        match self.mode {
            DriveMode::Impose => {
                for &(i, a, tau) in &self.entries {
                    field[i] = a * (self.signal)(t - tau);
                }
            }
            DriveMode::Add => {
                for &(i, a, tau) in &self.entries {
                    field[i] += a * (self.signal)(t - tau);
                }
            }
        }
    }
}

/// Hands the allocator's free heap pages back to the system (glibc keeps the freed
/// small and mid-sized blocks of the assembly and the build, tens of MB on a 1000²
/// lattice, resident otherwise); elsewhere a no-op.
fn release_free_heap() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim has no preconditions; it only returns unused pages.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// Leapfrog stepper over assembled [`CurlOperators`].
///
/// State after `n` steps: `E^{n−½}` (time (n−½)·dt) and `H^n` (time n·dt). One
/// [`Stepper::step`] runs, in this order:
/// 1. `E ← E + C_EH·H` (parallel SpMV), then the PML auxiliary fields of E
///    ([`PmlStage`]);
/// 2. E drives (currents at t^n, imposed fields at t^{n+½}), then the conductive
///    loss of lossy E rows ([`LossRows`]);
/// 3. `H ← H + C_HE·E` and the PML of H;
/// 4. H drives (magnetic currents at t^{n+½}, imposed fields at t^{n+1}) and the
///    magnetic loss;
/// 5. the non-finite guard: the sums of the updated entries, computed inside the
///    products, must be finite.
///
/// When no energy is wanted for the step and no active set is still tracking, stages
/// 1–3 run as one fused pass over memory ([`Stepper::set_fused`], [`FusedSchedule`]):
/// tile by tile, the E rows of a tile with their PML, drives and loss, then the H
/// rows that depend only on tiles already done, with bitwise the fields of the plain
/// order.
///
/// No file is touched per step, and nothing is allocated per step except, with an
/// active set, the growth of its row lists.
///
/// An operator stored as stencil runs ([`OperatorStorage::Stencil`], or chosen by
/// `Auto`) holds all it steps from, so the stepper drops its CSR matrix;
/// [`Stepper::operators`] rebuilds it (bitwise) on first use and keeps it from then
/// on, while [`Stepper::block`], [`Stepper::nnz`] and the other accessors do not.
#[derive(Debug)]
pub struct Stepper {
    /// The operators; a matrix whose storage holds its own rows is replaced by an
    /// empty 0 × 0 matrix.
    ops: CurlOperators,
    /// `(rows, cols, nnz)` of C_EH and C_HE.
    shapes: [(usize, usize, usize); 2],
    /// The full operators, rebuilt by [`Stepper::operators`] when a matrix was dropped.
    full: OnceLock<CurlOperators>,
    ke: SpmvKernel,
    kh: SpmvKernel,
    e: Vec<f64>,
    h: Vec<f64>,
    e_prev: Vec<f64>,
    e_weights: RunLengthWeights,
    h_weights: RunLengthWeights,
    drives: Vec<Drive>,
    n: usize,
    dt_max: Option<f64>,
    active: Option<ActiveSet>,
    active_stale: bool,
    values: (ValueStore, ValueStore),
    scratch: Vec<u32>,
    loss: (Option<LossRows>, Option<LossRows>),
    pml: (PmlStage, PmlStage),
    fused: FusedState,
}

/// The fused step's plan, built on first use (see [`Stepper::set_fused`]).
#[derive(Debug, Default)]
struct FusedState {
    /// Off: every step takes the plain two passes.
    disabled: bool,
    /// `None` before the first fused step; `Some(None)` when the operators are too
    /// small to gain from fusing.
    schedule: Option<Option<FusedSchedule>>,
    /// The E-side per-row work by tile (drives, PML rows, lossy rows).
    work: TileWork,
    acting: Vec<Option<f64>>,
    /// Steps taken by the fused pass.
    steps: usize,
}

impl Stepper {
    /// A stepper with zero fields. `e_weights = ε V` and `h_weights = μ V` per entry
    /// define the discrete energy (kept as runs of equal values,
    /// [`RunLengthWeights`]).
    pub fn new(ops: CurlOperators, e_weights: Vec<f64>, h_weights: Vec<f64>) -> Self {
        assert_eq!(e_weights.len(), ops.e_len(), "stepper: E weights");
        assert_eq!(h_weights.len(), ops.h_len(), "stepper: H weights");
        let ke = SpmvKernel::new(&ops.c_eh);
        let kh = SpmvKernel::new(&ops.c_he);
        let shape = |m: &SparseMatrix| (m.rows(), m.cols(), m.nnz());
        Stepper {
            shapes: [shape(&ops.c_eh), shape(&ops.c_he)],
            full: OnceLock::new(),
            e: vec![0.0; ops.e_len()],
            h: vec![0.0; ops.h_len()],
            e_prev: Vec::new(),
            ke,
            kh,
            ops,
            e_weights: RunLengthWeights::from_slice(&e_weights),
            h_weights: RunLengthWeights::from_slice(&h_weights),
            drives: Vec::new(),
            n: 0,
            dt_max: None,
            active: None,
            active_stale: false,
            values: (ValueStore::F64, ValueStore::F64),
            scratch: Vec::new(),
            loss: (None, None),
            pml: (PmlStage::default(), PmlStage::default()),
            fused: FusedState::default(),
        }
    }

    /// A stepper with zero fields that steps from stencil storage built without a
    /// CSR matrix (e.g. rows streamed from
    /// [`crate::maxwell::assemble_curl_streamed`] into [`super::StencilBuilder`]):
    /// `c_eh` and `c_he` scaled for the time step `shell.dt`, the E and H blocks of
    /// `shell` (whose matrices are ignored) and the energy weights as runs. Stepping is bitwise
    /// that of [`Stepper::new`] on the matrices the operators store, in stencil
    /// storage.
    ///
    /// # Panics
    /// If the shapes of the operators, the blocks and the weights disagree.
    pub fn from_stencil(
        shell: CurlOperators,
        c_eh: StencilOperator,
        c_he: StencilOperator,
        e_weights: RunLengthWeights,
        h_weights: RunLengthWeights,
    ) -> Self {
        let block_len = |b: &[ComponentBlock]| b.iter().map(|b| b.len).sum::<usize>();
        let (e_len, h_len) = (block_len(&shell.e_blocks), block_len(&shell.h_blocks));
        assert_eq!(
            (c_eh.rows(), c_eh.cols()),
            (e_len, h_len),
            "stepper: C_EH shape"
        );
        assert_eq!(
            (c_he.rows(), c_he.cols()),
            (h_len, e_len),
            "stepper: C_HE shape"
        );
        assert_eq!(e_weights.len(), e_len, "stepper: E weights");
        assert_eq!(h_weights.len(), h_len, "stepper: H weights");
        let ops = CurlOperators {
            c_eh: SparseMatrix::zero((0, 0)),
            c_he: SparseMatrix::zero((0, 0)),
            ..shell
        };
        Stepper {
            shapes: [
                (c_eh.rows(), c_eh.cols(), c_eh.nnz()),
                (c_he.rows(), c_he.cols(), c_he.nnz()),
            ],
            full: OnceLock::new(),
            e: vec![0.0; e_len],
            h: vec![0.0; h_len],
            e_prev: Vec::new(),
            ke: SpmvKernel::for_stencil(&c_eh),
            kh: SpmvKernel::for_stencil(&c_he),
            ops,
            e_weights,
            h_weights,
            drives: Vec::new(),
            n: 0,
            dt_max: None,
            active: None,
            active_stale: false,
            values: (
                ValueStore::Stencil(Box::new(c_eh)),
                ValueStore::Stencil(Box::new(c_he)),
            ),
            scratch: Vec::new(),
            loss: (None, None),
            pml: (PmlStage::default(), PmlStage::default()),
            fused: FusedState::default(),
        }
    }

    /// Turns the fused step on (the default) or off. The fused step does both
    /// products of a step and the E-side work between them (E PML, E drives, E loss)
    /// in one pass over memory, tile by tile ([`FusedSchedule`]), with bitwise the
    /// fields of the plain step. It is taken when no energy is requested for this
    /// step, no active set is still tracking, and the storage is CSR or stencil.
    pub fn set_fused(&mut self, on: bool) {
        self.fused.disabled = !on;
    }

    /// Steps taken by the fused pass so far.
    pub fn fused_steps(&self) -> usize {
        self.fused.steps
    }

    /// The fused step's plan, if one was built (after the first fused step).
    pub fn fused_schedule(&self) -> Option<&FusedSchedule> {
        self.fused.schedule.as_ref().and_then(Option::as_ref)
    }

    /// Whether this step can be fused (see [`Stepper::set_fused`]).
    fn fusable(&self, energy: bool) -> bool {
        !energy
            && !self.fused.disabled
            && self.active.as_ref().is_none_or(|a| a.e.all && a.h.all)
            && !matches!(self.fused.schedule, Some(None))
    }

    /// Builds the fused plan on first use; false if the operators are too small.
    fn prepare_fused(&mut self) -> bool {
        if self.fused.schedule.is_none() {
            let (ve, vh) = (&self.values.0, &self.values.1);
            let (ae, ah) = (&self.ops.c_eh, &self.ops.c_he);
            let pml = &self.pml.0;
            let schedule = FusedSchedule::build(
                &self.ops.e_blocks,
                self.h.len(),
                self.shapes[0].2,
                4 * rayon::current_num_threads(),
                |f| {
                    ve.for_each_entry(ae, &mut *f);
                    // The E PML terms read H like their E row's product.
                    for term in pml.terms() {
                        for (k, row) in term.d.outer_iterator().enumerate() {
                            for &j in row.indices() {
                                f(term.rows[k] as usize, j as usize);
                            }
                        }
                    }
                },
                |f| vh.for_each_entry(ah, f),
            );
            self.fused.work = match &schedule {
                Some(s) => TileWork {
                    drives: TileEntries::default(),
                    pml: TileEntries::of_pml(s, &self.pml.0),
                    loss: TileEntries::of_loss(s, self.loss.0.as_ref()),
                    drive_count: 0,
                },
                None => TileWork::default(),
            };
            self.fused.schedule = Some(schedule);
        }
        let Some(Some(schedule)) = &self.fused.schedule else {
            return false;
        };
        let work = &mut self.fused.work;
        if !work.drives.is_made() || work.drive_count != self.drives.len() {
            work.drives = TileEntries::of_drives(schedule, &self.drives);
            work.drive_count = self.drives.len();
        }
        true
    }

    /// One fused step (see [`Stepper::set_fused`]); the same stages as
    /// [`Stepper::advance`] without energy.
    fn advance_fused(&mut self) -> Result<()> {
        let dt = self.ops.dt;
        let n = self.n;
        self.fused.acting.clear();
        self.fused.acting.extend(self.drives.iter().map(|d| {
            let t = d.stage_time(n, dt);
            (d.on_e && d.acts(t, n)).then_some(t)
        }));
        if let Some(l) = &mut self.loss.0 {
            l.save(&self.e);
        }
        if let Some(l) = &mut self.loss.1 {
            l.save(&self.h);
        }
        let schedule = self
            .fused
            .schedule
            .as_ref()
            .and_then(Option::as_ref)
            .expect("fused plan prepared");
        let (e_pml, e_psi) = self.pml.0.split_mut();
        let pass = FusedPass {
            schedule,
            c_eh: (&self.values.0, &self.ops.c_eh),
            c_he: (&self.values.1, &self.ops.c_he),
            drives: &self.drives,
            acting: &self.fused.acting,
            pml: e_pml,
            loss: self.loss.0.as_ref(),
            work: &self.fused.work,
        };
        let (se, sh) = pass.run(&mut self.e, &mut self.h, e_psi);
        self.after_h_product();
        self.fused.steps += 1;
        self.finish_step(se, sh)
    }

    /// Stage 3's PML of H and stage 4 (H drives, magnetic loss), after `H ← H + C_HE E`
    /// of step `n`; the same for the plain and the fused step.
    fn after_h_product(&mut self) {
        let (n, dt) = (self.n, self.ops.dt);
        self.pml.1.apply(&self.e, &mut self.h);
        for d in self.drives.iter().filter(|d| !d.on_e) {
            d.apply(&mut self.h, d.stage_time(n, dt), n);
        }
        if let Some(l) = &self.loss.1 {
            l.apply(&mut self.h);
        }
    }

    /// Counts the step and applies the non-finite guard to the sums of the updated
    /// entries.
    fn finish_step(&mut self, se: f64, sh: f64) -> Result<()> {
        let dt = self.ops.dt;
        self.n += 1;
        if !(se.is_finite() && sh.is_finite()) {
            let ratio = match self.dt_max {
                Some(m) => format!("; dt/dt_max = {:.4}", dt / m),
                None => String::new(),
            };
            return Err(Error::NonFinite(format!(
                "fields became non-finite at step {} (t = {:.6e} s){ratio}",
                self.n,
                self.n as f64 * dt
            )));
        }
        Ok(())
    }

    /// Semi-implicit conductive loss on the rows of E and H that have one (see
    /// [`LossRows`]); the factors must have been made for the stepper's dt.
    pub fn set_loss(&mut self, e: Option<LossRows>, h: Option<LossRows>) {
        self.loss = (e, h);
        self.fused.schedule = None;
    }

    /// Lossy rows `(E, H)`.
    pub fn lossy_rows(&self) -> (usize, usize) {
        (
            self.loss.0.as_ref().map_or(0, LossRows::len),
            self.loss.1.as_ref().map_or(0, LossRows::len),
        )
    }

    /// The auxiliary PML fields of the E and H updates (see [`PmlStage`]); their
    /// coefficients must have been made for the stepper's dt.
    pub fn set_pml(&mut self, e: PmlStage, h: PmlStage) {
        self.pml = (e, h);
        self.fused.schedule = None;
    }

    /// The PML stages `(E, H)`.
    pub fn pml(&self) -> (&PmlStage, &PmlStage) {
        (&self.pml.0, &self.pml.1)
    }

    /// Adds a drive.
    pub fn add_drive(&mut self, d: Drive) {
        let len = if d.on_e { self.e.len() } else { self.h.len() };
        assert!(
            d.entries.iter().all(|e| e.0 < len),
            "drive entry out of range"
        );
        self.drives.push(d);
    }

    /// Skips rows whose inputs are all still zero from now on (see
    /// [`ActiveSet`]); call after setting initial fields. The fields stay the
    /// same as with full stepping.
    pub fn enable_active_set(&mut self) {
        // The tracker needs the patterns once; a dropped matrix is rebuilt for it and
        // freed again.
        let active = {
            let (eh, he) = (self.stored_rows(0), self.stored_rows(1));
            ActiveSet::new(&eh, &he, &self.e, &self.h, &|k| self.csr_of(k))
        };
        self.active = Some(active);
    }

    /// The rows of C_EH (`k = 0`) or C_HE (`k = 1`) as stored for stepping.
    fn stored_rows(&self, k: usize) -> StoredRows<'_> {
        stored_rows(&self.values, &self.ops, &self.shapes, k)
    }

    /// The CSR matrix of C_EH (`k = 0`) or C_HE (`k = 1`): the held one, or rebuilt
    /// from the storage that holds its rows.
    fn csr_of(&self, k: usize) -> Cow<'_, SparseMatrix> {
        let (held, store) = match k {
            0 => (&self.ops.c_eh, &self.values.0),
            _ => (&self.ops.c_he, &self.values.1),
        };
        match (store, self.full.get()) {
            (ValueStore::Stencil(_), Some(full)) => {
                Cow::Borrowed(if k == 0 { &full.c_eh } else { &full.c_he })
            }
            (ValueStore::Stencil(op), None) => Cow::Owned(op.to_csr()),
            _ => Cow::Borrowed(held),
        }
    }

    /// Stores the operators for stepping as `mode` says (see [`OperatorStorage`]);
    /// every mode gives bitwise the same fields as plain CSR. An operator
    /// that ends up in stencil storage no longer has its CSR matrix held.
    pub fn set_operator_storage(&mut self, mode: OperatorStorage) {
        // Back to plain CSR first (from the rebuilt operators if there are some).
        let mut full = self.full.take();
        for k in 0..2 {
            let store = std::mem::replace(self.store_mut(k), ValueStore::F64);
            if let ValueStore::Stencil(op) = store {
                let m = match &mut full {
                    Some(f) => std::mem::replace(
                        if k == 0 { &mut f.c_eh } else { &mut f.c_he },
                        SparseMatrix::zero((0, 0)),
                    ),
                    None => op.to_csr(),
                };
                drop(op);
                *self.csr_mut(k) = m;
            }
        }
        drop(full);
        let mut dropped = false;
        for k in 0..2 {
            let a = std::mem::replace(self.csr_mut(k), SparseMatrix::zero((0, 0)));
            let (store, back) = ValueStore::for_mode(mode, a);
            match back {
                Some(a) => *self.csr_mut(k) = a,
                None => dropped = true,
            }
            *self.store_mut(k) = store;
        }
        if dropped {
            release_free_heap();
        }
    }

    fn csr_mut(&mut self, k: usize) -> &mut SparseMatrix {
        match k {
            0 => &mut self.ops.c_eh,
            _ => &mut self.ops.c_he,
        }
    }

    fn store_mut(&mut self, k: usize) -> &mut ValueStore {
        match k {
            0 => &mut self.values.0,
            _ => &mut self.values.1,
        }
    }

    /// Bytes the stepper holds for the operators of `(C_EH, C_HE)`: the CSR arrays
    /// where the storage steps from them, the storage's own arrays (see
    /// [`ValueStore::held_bytes`]), and the matrices [`Stepper::operators`] rebuilt,
    /// if it was called with a matrix dropped.
    pub fn operator_bytes_held(&self) -> (usize, usize) {
        let rebuilt = |k: usize| {
            self.full.get().map_or(0, |f| {
                ValueStore::F64.held_bytes(if k == 0 { &f.c_eh } else { &f.c_he })
            })
        };
        (
            self.values.0.held_bytes(&self.ops.c_eh) + rebuilt(0),
            self.values.1.held_bytes(&self.ops.c_he) + rebuilt(1),
        )
    }

    /// The storage of `(C_EH, C_HE)` in the stepping kernel.
    pub fn operator_storage(&self) -> (&ValueStore, &ValueStore) {
        (&self.values.0, &self.values.1)
    }

    /// Bytes per step the operator storage saves against CSR with f64 values.
    pub fn value_bytes_saved(&self) -> f64 {
        let saved = |s: &ValueStore, m: &SparseMatrix, (rows, _, nnz): (usize, usize, usize)| {
            csr_bytes(rows, nnz) - s.matrix_bytes(m)
        };
        saved(&self.values.0, &self.ops.c_eh, self.shapes[0])
            + saved(&self.values.1, &self.ops.c_he, self.shapes[1])
    }

    /// Rows updated in the last step, `(E rows, H rows)` (all rows without an active
    /// set).
    pub fn active_rows(&self) -> (usize, usize) {
        match &self.active {
            Some(a) => a.active_rows(),
            None => (self.e.len(), self.h.len()),
        }
    }

    /// The drives, in the order they are applied.
    pub fn drives(&self) -> &[Drive] {
        &self.drives
    }

    /// Energy weights `(ε V per E entry, μ V per H entry)`, expanded from their runs.
    pub fn energy_weights(&self) -> (Vec<f64>, Vec<f64>) {
        (self.e_weights.to_vec(), self.h_weights.to_vec())
    }

    /// Bytes held by the energy weights' runs (E, H).
    pub fn energy_weight_bytes(&self) -> (usize, usize) {
        (self.e_weights.bytes(), self.h_weights.bytes())
    }

    /// Records dt_max, quoted in the non-finite error.
    pub fn set_dt_max(&mut self, dt_max: f64) {
        self.dt_max = Some(dt_max);
    }

    /// The operators. Where a matrix was dropped (stencil storage) they are rebuilt
    /// from the storage on the first call, bitwise, and kept from then on: code that
    /// needs only the blocks or the counts uses [`Stepper::block`],
    /// [`Stepper::e_blocks`], [`Stepper::h_blocks`] and [`Stepper::nnz`].
    pub fn operators(&self) -> &CurlOperators {
        if !(self.values.0.needs_csr() && self.values.1.needs_csr()) {
            return self.full.get_or_init(|| CurlOperators {
                polarization: self.ops.polarization,
                e_blocks: self.ops.e_blocks.clone(),
                h_blocks: self.ops.h_blocks.clone(),
                c_eh: self.csr_of(0).into_owned(),
                c_he: self.csr_of(1).into_owned(),
                dt: self.ops.dt,
            });
        }
        &self.ops
    }

    /// The operators as rows ([`CurlRows`]), read from the storage the stepper steps
    /// from: no matrix is rebuilt (unlike [`Stepper::operators`]).
    pub fn operator_rows(&self) -> CurlRows<'_> {
        let rows = |k: usize| -> &dyn RowEntries {
            let (store, csr) = match k {
                0 => (&self.values.0, &self.ops.c_eh),
                _ => (&self.values.1, &self.ops.c_he),
            };
            match store {
                ValueStore::Stencil(op) => &**op,
                ValueStore::F64 => csr,
            }
        };
        self.ops.rows_with(rows(0), rows(1))
    }

    /// E components in the E vector.
    pub fn e_blocks(&self) -> &[ComponentBlock] {
        &self.ops.e_blocks
    }

    /// H components in the H vector.
    pub fn h_blocks(&self) -> &[ComponentBlock] {
        &self.ops.h_blocks
    }

    /// The block of component `c`, if carried.
    pub fn block(&self, c: Component) -> Option<ComponentBlock> {
        self.ops.block(c)
    }

    /// `(rows, cols, nnz)` of C_EH and C_HE.
    pub fn operator_shapes(&self) -> [(usize, usize, usize); 2] {
        self.shapes
    }

    /// Nonzeros of both operators.
    pub fn nnz(&self) -> usize {
        self.shapes[0].2 + self.shapes[1].2
    }

    /// Time step.
    pub fn dt(&self) -> f64 {
        self.ops.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.n
    }

    /// Time of the H field, n·dt.
    pub fn time_h(&self) -> f64 {
        self.n as f64 * self.ops.dt
    }

    /// Time of the E field, (n − ½)·dt.
    pub fn time_e(&self) -> f64 {
        (self.n as f64 - 0.5) * self.ops.dt
    }

    /// E vector (`E^{n−½}`).
    pub fn e(&self) -> &[f64] {
        &self.e
    }

    /// H vector (`H^n`).
    pub fn h(&self) -> &[f64] {
        &self.h
    }

    /// Mutable E vector (initial conditions). With an active set, the set is rebuilt
    /// from the fields before the next step.
    pub fn e_mut(&mut self) -> &mut [f64] {
        self.active_stale = true;
        &mut self.e
    }

    /// Mutable H vector (initial conditions); see [`Stepper::e_mut`].
    pub fn h_mut(&mut self) -> &mut [f64] {
        self.active_stale = true;
        &mut self.h
    }

    /// One leapfrog step (see the type docs).
    pub fn step(&mut self) -> Result<()> {
        self.advance(false).map(|_| ())
    }

    /// One step that also returns the discrete energy at time n·dt (before the step's
    /// H update),
    ///
    /// ```text
    /// U^n = ½ (H^n · M_H H^n + E^{n−½} · M_E E^{n+½}),
    /// ```
    /// which leapfrog conserves exactly when `C_HE = −M_H⁻¹ C_EHᵀ M_E` and no drive
    /// acts. Costs one copy of E on top of the step.
    pub fn step_with_energy(&mut self) -> Result<f64> {
        self.advance(true).map(|u| u.expect("energy requested"))
    }

    fn advance(&mut self, energy: bool) -> Result<Option<f64>> {
        if self.active_stale && self.active.is_some() {
            self.enable_active_set();
        }
        self.active_stale = false;
        if self.fusable(energy) && self.prepare_fused() {
            return self.advance_fused().map(|_| None);
        }
        let dt = self.ops.dt;
        let n = self.n;
        if energy {
            self.e_prev.clear();
            self.e_prev.extend_from_slice(&self.e);
        }
        if let Some(act) = &mut self.active {
            let (store, a) = (&self.values.0, &self.ops.c_eh);
            act.settle_e(&|i| store.row_len(a, i));
        }
        let listed = match &self.active {
            Some(act) if !act.e.all => Some((&act.e.rows[..], &act.e.cuts[..])),
            _ => None,
        };
        if let Some(l) = &mut self.loss.0 {
            l.save(&self.e);
        }
        let se = self
            .values
            .0
            .apply(&self.ke, &self.ops.c_eh, &self.h, &mut self.e, listed);
        self.pml.0.apply(&self.h, &mut self.e);
        for d in self.drives.iter().filter(|d| d.on_e) {
            d.apply(&mut self.e, d.stage_time(n, dt), n);
        }
        if let Some(l) = &self.loss.0 {
            l.apply(&mut self.e);
        }
        if let Some(act) = &mut self.active {
            if !act.h.all {
                // Only the driven entries need collecting; the updated rows are
                // read in place.
                self.scratch.clear();
                for d in self.drives.iter().filter(|d| d.on_e) {
                    if d.acts(d.stage_time(n, dt), n) {
                        self.scratch.extend(d.entries.iter().map(|x| x.0 as u32));
                    }
                }
                let eh = stored_rows(&self.values, &self.ops, &self.shapes, 0);
                act.note_e_updated(&self.e, &self.scratch, &eh);
            }
        }
        let u = if energy {
            let hh: f64 = self
                .h
                .iter()
                .zip(self.h_weights.iter())
                .map(|(h, w)| h * h * w)
                .sum();
            let ee: f64 = self
                .e_prev
                .iter()
                .zip(&self.e)
                .zip(self.e_weights.iter())
                .map(|((a, b), w)| a * b * w)
                .sum();
            Some(0.5 * (hh + ee))
        } else {
            None
        };
        if let Some(act) = &mut self.active {
            let (store, a) = (&self.values.1, &self.ops.c_he);
            act.settle_h(&|i| store.row_len(a, i));
        }
        let listed = match &self.active {
            Some(act) if !act.h.all => Some((&act.h.rows[..], &act.h.cuts[..])),
            _ => None,
        };
        if let Some(l) = &mut self.loss.1 {
            l.save(&self.h);
        }
        let sh = self
            .values
            .1
            .apply(&self.kh, &self.ops.c_he, &self.e, &mut self.h, listed);
        self.after_h_product();
        if let Some(act) = &mut self.active {
            if !act.e.all {
                // Only the driven entries need collecting; the updated rows are
                // read in place.
                self.scratch.clear();
                for d in self.drives.iter().filter(|d| !d.on_e) {
                    if d.acts(d.stage_time(n, dt), n) {
                        self.scratch.extend(d.entries.iter().map(|x| x.0 as u32));
                    }
                }
                let he = stored_rows(&self.values, &self.ops, &self.shapes, 1);
                act.note_h_updated(&self.h, &self.scratch, &he);
            }
        }
        self.finish_step(se, sh)?;
        Ok(u)
    }
}

/// The rows of C_EH (`k = 0`) or C_HE (`k = 1`) of `ops` as stored for stepping in
/// `values`, with the (rows, columns, entries) `shapes` of the two operators (a free
/// function, so that it borrows these fields alone).
fn stored_rows<'a>(
    values: &'a (ValueStore, ValueStore),
    ops: &'a CurlOperators,
    shapes: &[(usize, usize, usize); 2],
    k: usize,
) -> StoredRows<'a> {
    let (store, csr) = if k == 0 {
        (&values.0, &ops.c_eh)
    } else {
        (&values.1, &ops.c_he)
    };
    StoredRows::new(store, csr, shapes[k].0, shapes[k].2)
}
