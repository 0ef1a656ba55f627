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
    psi: Vec<f64>,
}

impl PmlTerm {
    /// A term with zero auxiliary field.
    pub fn new(rows: Vec<u32>, d: SparseMatrix, b: Vec<f64>, c: Vec<f64>) -> Self {
        assert_eq!(rows.len(), d.rows(), "pml: rows");
        assert_eq!(rows.len(), b.len(), "pml: b");
        assert_eq!(rows.len(), c.len(), "pml: c");
        let psi = vec![0.0; rows.len()];
        PmlTerm { rows, d, b, c, psi }
    }

    /// The auxiliary field ψ per row.
    pub fn psi(&self) -> &[f64] {
        &self.psi
    }

    fn apply(&mut self, source: &[f64], target: &mut [f64]) {
        let indptr = self.d.indptr();
        let ptr = indptr.raw_storage();
        let idx = self.d.indices();
        let val = self.d.data();
        for k in 0..self.rows.len() {
            let mut s = 0.0;
            for p in ptr[k]..ptr[k + 1] {
                s += val[p] * source[idx[p] as usize];
            }
            let psi = self.b[k] * self.psi[k] + self.c[k] * s;
            self.psi[k] = psi;
            target[self.rows[k] as usize] += psi;
        }
    }
}

/// The PML terms of one field update (E or H).
#[derive(Debug, Clone, Default)]
pub struct PmlStage {
    /// Terms, applied in order.
    pub terms: Vec<PmlTerm>,
}

impl PmlStage {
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
        for t in &mut self.terms {
            t.apply(source, target);
        }
    }
}
