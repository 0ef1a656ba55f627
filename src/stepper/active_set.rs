//! Skipping rows whose inputs are all still zero.
//!
//! A row of `y ← y + A·x` whose input columns are all zero leaves `y` unchanged, so it
//! can be skipped without changing any result. Before the wave reaches a particle
//! every input of its row is zero; the set of rows worth computing grows with the
//! light cone (plus the kernel support per step). The tracker keeps, for E and for H,
//! which entries have ever been non-zero and which rows read at least one of them,
//! using the transposed patterns to go from a new non-zero entry to the rows that
//! read it. Rows only ever join the set; once a 64th of the rows of a vector are
//! active its tracking stops and it is updated in full ([`FULL_FRACTION`]).
//!
//! The fields are the same as with full stepping (up to the sign of zero: a skipped
//! row keeps a `−0.0` that a full product would turn into `+0.0`).

use crate::operator::SparseMatrix;

/// Active fraction of a vector's rows from which it is updated in full: a listed
/// product with its tracking costs about 8–16× a full product per row on the stencil
/// storage, and a full step is one fused pass ([`super::FusedSchedule`]) while a
/// tracked one is two listed passes, so it pays only while the wave covers a small
/// part of the domain. Measured with `sph-op step bench/scenes/tmz_n1000.toml --steps
/// 1000` (with and without `--no-active-set`): with the switch at 1/16 the active set
/// made the 1000 steps slower than full stepping (2.66–2.76 s against 2.68–3.14 s,
/// end to end 4.23 s against 4.00 s, medians of 5), at 1/64 faster (2.47–2.51 s
/// against 2.59–3.02 s).
pub const FULL_FRACTION: usize = 64;

/// Active rows of one operator (rows of `C_EH` for E, of `C_HE` for H).
#[derive(Debug, Clone)]
pub struct ActiveRows {
    /// Every row is active; no more tracking.
    pub all: bool,
    /// Active rows, ascending.
    pub rows: Vec<u32>,
    /// Chunk boundaries of `rows` for the parallel product.
    pub cuts: Vec<usize>,
    flag: Vec<bool>,
    dirty: bool,
}

impl ActiveRows {
    fn new(n: usize) -> Self {
        ActiveRows {
            all: false,
            rows: Vec::new(),
            cuts: vec![0, 0],
            flag: vec![false; n],
            dirty: false,
        }
    }

    fn activate(&mut self, r: u32) {
        if !self.flag[r as usize] {
            self.flag[r as usize] = true;
            self.rows.push(r);
            self.dirty = true;
        }
    }

    /// Sorts new rows in and recomputes the chunks (only when rows were added);
    /// `row_len(i)` is the number of stored entries of row `i` of the operator.
    fn settle(&mut self, row_len: &dyn Fn(usize) -> usize) {
        if self.all || !self.dirty {
            return;
        }
        self.dirty = false;
        if self.rows.len() * FULL_FRACTION >= self.flag.len() {
            self.all = true;
            self.rows = Vec::new();
            self.flag = Vec::new();
            return;
        }
        self.rows.sort_unstable();
        let nnz: usize = self.rows.iter().map(|&r| row_len(r as usize)).sum();
        let parts = (nnz / (1 << 16)).clamp(1, 64).min(self.rows.len().max(1));
        self.cuts.clear();
        for p in 0..=parts {
            self.cuts.push(self.rows.len() * p / parts);
        }
        self.cuts.dedup();
        if self.cuts.len() < 2 {
            self.cuts = vec![0, self.rows.len()];
        }
    }
}

/// The active-set tracker of a leapfrog pair.
#[derive(Debug, Clone)]
pub struct ActiveSet {
    /// Rows of C_EH.
    pub e: ActiveRows,
    /// Rows of C_HE.
    pub h: ActiveRows,
    e_seen: Vec<bool>,
    h_seen: Vec<bool>,
    /// For each E entry j, the rows of C_HE that read it (the pattern of C_HEᵀ).
    e_readers: Pattern,
    /// For each H entry j, the rows of C_EH that read it.
    h_readers: Pattern,
}

/// Stored entries of row `i` of `a`.
fn row_len(a: &SparseMatrix, i: usize) -> usize {
    let ptr = a.indptr();
    let ptr = ptr.raw_storage();
    ptr[i + 1] - ptr[i]
}

/// A CSR sparsity pattern without values (4 bytes per entry).
#[derive(Debug, Clone)]
struct Pattern {
    ptr: Vec<usize>,
    idx: Vec<u32>,
}

impl Pattern {
    /// The pattern of `aᵀ`: for each column of `a`, the rows that have an entry there.
    fn transpose_of(a: &SparseMatrix) -> Pattern {
        let mut ptr = vec![0usize; a.cols() + 1];
        for &j in a.indices() {
            ptr[j as usize + 1] += 1;
        }
        for c in 0..a.cols() {
            ptr[c + 1] += ptr[c];
        }
        let mut fill = ptr.clone();
        let mut idx = vec![0u32; a.nnz()];
        for (i, row) in a.outer_iterator().enumerate() {
            for &j in row.indices() {
                idx[fill[j as usize]] = i as u32;
                fill[j as usize] += 1;
            }
        }
        Pattern { ptr, idx }
    }

    fn row(&self, j: usize) -> &[u32] {
        &self.idx[self.ptr[j]..self.ptr[j + 1]]
    }
}

impl ActiveSet {
    /// A tracker for `c_eh`, `c_he` with the current fields `e`, `h`.
    pub fn new(c_eh: &SparseMatrix, c_he: &SparseMatrix, e: &[f64], h: &[f64]) -> Self {
        let mut s = ActiveSet {
            e: ActiveRows::new(c_eh.rows()),
            h: ActiveRows::new(c_he.rows()),
            e_seen: vec![false; e.len()],
            h_seen: vec![false; h.len()],
            e_readers: Pattern::transpose_of(c_he),
            h_readers: Pattern::transpose_of(c_eh),
        };
        s.note_e((0..e.len()).map(|i| i as u32), e);
        s.note_h((0..h.len()).map(|i| i as u32), h);
        s.e.settle(&|i| row_len(c_eh, i));
        s.h.settle(&|i| row_len(c_he, i));
        s
    }

    /// Records E entries among `candidates` that turned non-zero: the H rows reading
    /// them become active.
    pub fn note_e(&mut self, candidates: impl Iterator<Item = u32>, e: &[f64]) {
        if self.h.all {
            return;
        }
        for j in candidates {
            let ju = j as usize;
            if !self.e_seen[ju] && e[ju] != 0.0 {
                self.e_seen[ju] = true;
                for &r in self.e_readers.row(ju) {
                    self.h.activate(r);
                }
            }
        }
    }

    /// Records H entries among `candidates` that turned non-zero.
    pub fn note_h(&mut self, candidates: impl Iterator<Item = u32>, h: &[f64]) {
        if self.e.all {
            return;
        }
        for j in candidates {
            let ju = j as usize;
            if !self.h_seen[ju] && h[ju] != 0.0 {
                self.h_seen[ju] = true;
                for &r in self.h_readers.row(ju) {
                    self.e.activate(r);
                }
            }
        }
    }

    /// After an E update: records the E entries that turned non-zero among the rows
    /// just updated (all rows once E is fully active) and the `driven` entries.
    pub fn note_e_updated(&mut self, e: &[f64], driven: &[u32]) {
        if self.h.all {
            return;
        }
        if self.e.all {
            self.note_e(0..e.len() as u32, e);
        } else {
            for k in 0..self.e.rows.len() {
                let j = self.e.rows[k];
                self.note_e(std::iter::once(j), e);
            }
        }
        self.note_e(driven.iter().copied(), e);
    }

    /// After an H update: the counterpart of [`ActiveSet::note_e_updated`].
    pub fn note_h_updated(&mut self, h: &[f64], driven: &[u32]) {
        if self.e.all {
            return;
        }
        if self.h.all {
            self.note_h(0..h.len() as u32, h);
        } else {
            for k in 0..self.h.rows.len() {
                let j = self.h.rows[k];
                self.note_h(std::iter::once(j), h);
            }
        }
        self.note_h(driven.iter().copied(), h);
    }

    /// Brings the E row list up to date before an E product; `row_len(i)` is the
    /// number of stored entries of row `i` of C_EH.
    pub fn settle_e(&mut self, row_len: &dyn Fn(usize) -> usize) {
        self.e.settle(row_len);
    }

    /// Brings the H row list up to date before an H product (`row_len` of C_HE).
    pub fn settle_h(&mut self, row_len: &dyn Fn(usize) -> usize) {
        self.h.settle(row_len);
    }

    /// Total active rows (E + H), counting a fully active side in full.
    pub fn active_rows(&self) -> (usize, usize) {
        (
            if self.e.all {
                self.e_seen.len()
            } else {
                self.e.rows.len()
            },
            if self.h.all {
                self.h_seen.len()
            } else {
                self.h.rows.len()
            },
        )
    }
}
