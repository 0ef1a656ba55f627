//! The auxiliary fields of a convolutional PML on the rows of its layers.
//!
//! In a layer normal to axis a the derivative ∂_a of every curl term is replaced by
//! the stretched one (Roden & Gedney, Microw. Opt. Technol. Lett. 27 (2000) 334;
//! Taflove & Hagness, 3rd ed., §7.9):
//!
//! ```text
//! ∂_a → (1/κ_a) ∂_a + ψ_a,
//! ψ_a^{new} = b_a ψ_a^{old} + c_a (∂_a f),
//! b_a = exp(−(σ_a/κ_a + α_a) dt/ε₀),   c_a = σ_a (b_a − 1) / (σ_a κ_a + κ_a² α_a).
//! ```
//! The 1/κ factor is folded into the operator's entries of the term; the stage holds,
//! per term, the term's entries restricted to the layer rows (`D`, with the curl sign,
//! dt and 1/ε folded in as in the operator) and applies, after the plain update,
//! `ψ ← b ψ + c (D f)` and `row += ψ`. Rows outside every layer are untouched and cost
//! nothing.

use crate::operator::SparseMatrix;

/// One curl term restricted to the rows of a layer.
#[derive(Debug, Clone)]
pub struct PmlTerm {
    /// Target rows (indices into the updated vector).
    pub rows: Vec<u32>,
    /// The term's entries on those rows: `rows.len() × (source vector length)`.
    pub d: SparseMatrix,
    /// b per row.
    pub b: Vec<f64>,
    /// c per row.
    pub c: Vec<f64>,
}

impl PmlTerm {
    /// A term on `rows` with entries `d` and coefficients `b`, `c` per row.
    pub fn new(rows: Vec<u32>, d: SparseMatrix, b: Vec<f64>, c: Vec<f64>) -> Self {
        assert_eq!(rows.len(), d.rows(), "pml: rows");
        assert_eq!(rows.len(), b.len(), "pml: b");
        assert_eq!(rows.len(), c.len(), "pml: c");
        PmlTerm { rows, d, b, c }
    }

    /// The new ψ of row `k`: `b ψ + c (D source)_k`, with `psi` the old value and
    /// `source(j)` the entry j of the source vector; the caller adds it to the target
    /// row `rows[k]`. [`PmlStage::apply`] and the fused step both use it, so their
    /// arithmetic is the same.
    #[inline]
    pub fn advance_row(&self, k: usize, psi: f64, source: impl Fn(usize) -> f64) -> f64 {
        let ptr = self.d.indptr();
        let ptr = ptr.raw_storage();
        let (a, b) = (ptr[k], ptr[k + 1]);
        let mut s = 0.0;
        for (&j, &v) in self.d.indices()[a..b].iter().zip(&self.d.data()[a..b]) {
            s += v * source(j as usize);
        }
        self.b[k] * psi + self.c[k] * s
    }
}

/// The PML terms of one field update (E or H) and their auxiliary fields.
#[derive(Debug, Clone, Default)]
pub struct PmlStage {
    terms: Vec<PmlTerm>,
    /// ψ per term and row, zero at the start.
    psi: Vec<Vec<f64>>,
}

impl PmlStage {
    /// Appends a term (applied after the earlier ones) with a zero auxiliary field.
    pub fn push(&mut self, term: PmlTerm) {
        self.psi.push(vec![0.0; term.rows.len()]);
        self.terms.push(term);
    }

    /// The terms, in the order they are applied.
    pub fn terms(&self) -> &[PmlTerm] {
        &self.terms
    }

    /// The auxiliary field ψ of term `t`, per row.
    pub fn psi(&self, t: usize) -> &[f64] {
        &self.psi[t]
    }

    /// The terms and their auxiliary fields to update (the fused step, which advances
    /// them tile by tile).
    pub fn split_mut(&mut self) -> (&[PmlTerm], &mut [Vec<f64>]) {
        (&self.terms, &mut self.psi)
    }

    /// Whether there is nothing to do.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Rows with an auxiliary field, counted once per term.
    pub fn rows(&self) -> usize {
        self.terms.iter().map(|t| t.rows.len()).sum()
    }

    /// `ψ ← b ψ + c (D source)`, `target[row] += ψ` for every term.
    pub fn apply(&mut self, source: &[f64], target: &mut [f64]) {
        for (t, psi) in self.terms.iter().zip(&mut self.psi) {
            for (k, p) in psi.iter_mut().enumerate() {
                *p = t.advance_row(k, *p, |j| source[j]);
                target[t.rows[k] as usize] += *p;
            }
        }
    }
}
