//! Skipping rows whose inputs are all still zero.
//!
//! A row of `y ← y + A·x` whose input columns are all zero leaves `y` unchanged, so it
//! can be skipped without changing any result. Before the wave reaches a particle
//! every input of its row is zero; the set of rows worth computing grows with the
//! light cone (plus the kernel support per step). The tracker keeps, for E and for H,
//! which entries have ever been non-zero and which rows read at least one of them.
//! From a new non-zero entry `j` of E it goes to the rows of C_HE that read it: the
//! columns of row `j` of C_EH when C_HE's pattern lies within C_EHᵀ's (checked,
//! [`pattern_within_transpose`]; so for every pair assembled from the same particle
//! pairs), which costs no memory, else the pattern of C_HEᵀ, built once (4 bytes per
//! entry); the same for H. Rows only ever join the set; once a 64th of the rows of a
//! vector are active its tracking stops and it is updated in full ([`FULL_FRACTION`]).
//!
//! The fields are the same as with full stepping (up to the sign of zero: a skipped
//! row keeps a `−0.0` that a full product would turn into `+0.0`).

use super::operator_rows::{pattern_within_transpose, OperatorRows};
use crate::operator::SparseMatrix;
use std::borrow::Cow;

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
    /// For each E entry j, the rows of C_HE that read it.
    e_readers: Readers,
    /// For each H entry j, the rows of C_EH that read it.
    h_readers: Readers,
}

/// Where the tracker finds the rows of the other operator that read an entry `j` of
/// one vector.
#[derive(Debug, Clone)]
enum Readers {
    /// Among the columns of row `j` of the entry's own operator (C_EH for E, C_HE
    /// for H): the other operator's pattern lies within this one's transpose.
    OwnRow,
    /// The pattern of the other operator's transpose.
    Transposed(Pattern),
}

/// Activates in `rows` the rows that read entry `j`, found as `readers` says (`own`:
/// the operator whose row `j` stands in for them).
fn activate_readers(readers: &Readers, own: &dyn OperatorRows, j: usize, rows: &mut ActiveRows) {
    match readers {
        Readers::OwnRow => own.for_each_column(j, &mut 0, &mut |r| rows.activate(r)),
        Readers::Transposed(p) => p.row(j).iter().for_each(|&r| rows.activate(r)),
    }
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
    /// A tracker for `c_eh`, `c_he` with the current fields `e`, `h`. The transposed
    /// pattern of an operator is built only where the other's rows cannot stand in
    /// for it ([`pattern_within_transpose`]); `csr` gives the CSR matrix of C_EH
    /// (`0`) or C_HE (`1`) for it.
    pub fn new<'m>(
        c_eh: &dyn OperatorRows,
        c_he: &dyn OperatorRows,
        e: &[f64],
        h: &[f64],
        csr: &dyn Fn(usize) -> Cow<'m, SparseMatrix>,
    ) -> Self {
        // Entries are distinct, so when C_HE's pattern lies within C_EHᵀ's and both
        // hold as many entries the two are equal, and C_EH's lies within C_HEᵀ's.
        let e_own = pattern_within_transpose(c_he, c_eh);
        let h_own = (e_own && c_eh.nnz() == c_he.nnz()) || pattern_within_transpose(c_eh, c_he);
        let readers = |own: bool, k_other: usize| {
            if own {
                Readers::OwnRow
            } else {
                Readers::Transposed(Pattern::transpose_of(&csr(k_other)))
            }
        };
        let mut s = ActiveSet {
            e: ActiveRows::new(c_eh.rows()),
            h: ActiveRows::new(c_he.rows()),
            e_seen: vec![false; e.len()],
            h_seen: vec![false; h.len()],
            e_readers: readers(e_own, 1),
            h_readers: readers(h_own, 0),
        };
        s.note_e((0..e.len()).map(|i| i as u32), e, c_eh);
        s.note_h((0..h.len()).map(|i| i as u32), h, c_he);
        s.e.settle(&|i| c_eh.row_len(i));
        s.h.settle(&|i| c_he.row_len(i));
        s
    }

    /// Whether the readers of E (`0`) or H (`1`) entries come from a transposed
    /// pattern (rather than from the rows of the entry's own operator).
    pub fn holds_transposed_pattern(&self, k: usize) -> bool {
        let r = if k == 0 {
            &self.e_readers
        } else {
            &self.h_readers
        };
        matches!(r, Readers::Transposed(_))
    }

    /// Records E entries among `candidates` that turned non-zero: the H rows reading
    /// them become active. `c_eh` is the operator whose rows are E.
    pub fn note_e(
        &mut self,
        candidates: impl Iterator<Item = u32>,
        e: &[f64],
        c_eh: &dyn OperatorRows,
    ) {
        if self.h.all {
            return;
        }
        for j in candidates {
            let ju = j as usize;
            if !self.e_seen[ju] && e[ju] != 0.0 {
                self.e_seen[ju] = true;
                activate_readers(&self.e_readers, c_eh, ju, &mut self.h);
            }
        }
    }

    /// Records H entries among `candidates` that turned non-zero (`c_he`: the operator
    /// whose rows are H).
    pub fn note_h(
        &mut self,
        candidates: impl Iterator<Item = u32>,
        h: &[f64],
        c_he: &dyn OperatorRows,
    ) {
        if self.e.all {
            return;
        }
        for j in candidates {
            let ju = j as usize;
            if !self.h_seen[ju] && h[ju] != 0.0 {
                self.h_seen[ju] = true;
                activate_readers(&self.h_readers, c_he, ju, &mut self.e);
            }
        }
    }

    /// After an E update: records the E entries that turned non-zero among the rows
    /// just updated (all rows once E is fully active) and the `driven` entries.
    pub fn note_e_updated(&mut self, e: &[f64], driven: &[u32], c_eh: &dyn OperatorRows) {
        if self.h.all {
            return;
        }
        if self.e.all {
            self.note_e(0..e.len() as u32, e, c_eh);
        } else {
            for k in 0..self.e.rows.len() {
                let j = self.e.rows[k];
                self.note_e(std::iter::once(j), e, c_eh);
            }
        }
        self.note_e(driven.iter().copied(), e, c_eh);
    }

    /// After an H update: the counterpart of [`ActiveSet::note_e_updated`].
    pub fn note_h_updated(&mut self, h: &[f64], driven: &[u32], c_he: &dyn OperatorRows) {
        if self.e.all {
            return;
        }
        if self.h.all {
            self.note_h(0..h.len() as u32, h, c_he);
        } else {
            for k in 0..self.h.rows.len() {
                let j = self.h.rows[k];
                self.note_h(std::iter::once(j), h, c_he);
            }
        }
        self.note_h(driven.iter().copied(), h, c_he);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stepper::operator_rows::tests::csr;

    /// An n × n matrix whose first rows have the columns `rows` and the rest none.
    fn padded(n: usize, rows: &[&[u32]]) -> SparseMatrix {
        let mut all = rows.to_vec();
        all.resize(n, &[]);
        csr((n, n), &all)
    }

    /// The H rows made active by E entries `nonzero`, for the pair `c_eh`, `c_he`.
    fn h_rows_reading(c_eh: &SparseMatrix, c_he: &SparseMatrix, nonzero: &[usize]) -> Vec<u32> {
        let mut e = vec![0.0; c_eh.rows()];
        nonzero.iter().for_each(|&j| e[j] = 1.0);
        let h = vec![0.0; c_he.rows()];
        let set = ActiveSet::new(c_eh, c_he, &e, &h, &|k| {
            Cow::Borrowed(if k == 0 { c_eh } else { c_he })
        });
        let mut rows = set.h.rows.clone();
        rows.sort_unstable();
        rows
    }

    #[test]
    fn mirrored_patterns_need_no_transpose_and_activate_the_reading_rows() {
        // 4 E entries, 3 H entries; C_HE's pattern is C_EHᵀ's. The tracker must stay
        // below the full fraction, so pad with rows that read nothing.
        let n = 4 * FULL_FRACTION;
        let c_eh = padded(n, &[&[0], &[0, 1], &[1, 2], &[2]]);
        let c_he = padded(n, &[&[0, 1], &[1, 2], &[2, 3]]);
        let set = ActiveSet::new(&c_eh, &c_he, &vec![0.0; n], &vec![0.0; n], &|_| {
            unreachable!("no transpose is needed")
        });
        assert!(!set.holds_transposed_pattern(0) && !set.holds_transposed_pattern(1));
        // E entry 1 is read by H rows 0 and 1; entry 3 by H row 2.
        assert_eq!(h_rows_reading(&c_eh, &c_he, &[1]), vec![0, 1]);
        assert_eq!(h_rows_reading(&c_eh, &c_he, &[3]), vec![2]);
    }

    #[test]
    fn a_pattern_outside_the_transpose_falls_back_to_it() {
        // As above, but H row 0 also reads E entry 3, which C_EH's row 3 does not
        // list (as when a wall empties a row of one operator only).
        let n = 4 * FULL_FRACTION;
        let c_eh = padded(n, &[&[0], &[0, 1], &[1, 2], &[2]]);
        let c_he = padded(n, &[&[0, 1, 3], &[1, 2], &[2, 3]]);
        let set = ActiveSet::new(&c_eh, &c_he, &vec![0.0; n], &vec![0.0; n], &|k| {
            Cow::Borrowed(if k == 0 { &c_eh } else { &c_he })
        });
        assert!(set.holds_transposed_pattern(0), "E readers need C_HEᵀ");
        assert!(
            !set.holds_transposed_pattern(1),
            "C_EH's pattern is still within C_HEᵀ's"
        );
        assert_eq!(h_rows_reading(&c_eh, &c_he, &[3]), vec![0, 2]);
    }
}
