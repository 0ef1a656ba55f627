//! The consistency conditions (7)–(9) as plotted quantities of a scan.

use crate::scan::{ScanResult, ScanSample};

/// One of the consistency conditions a [`ScanResult`] tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Condition {
    /// (7), k = 0: `Σ_j W(x_i − x_j) V_j = 1`.
    Order0,
    /// (8): `Σ_j ∂_a W(x_i − x_j) V_j = 0`.
    Grad0,
    /// (9): `Σ_j (x_j − x_i)_r ∂_a W(x_i − x_j) V_j = δ_ar`.
    Grad1,
}

impl Condition {
    /// All three, in the paper's order.
    pub const ALL: [Condition; 3] = [Condition::Order0, Condition::Grad0, Condition::Grad1];

    /// The paper's equation number, e.g. "(9)".
    pub fn number(self) -> &'static str {
        match self {
            Condition::Order0 => "(7)",
            Condition::Grad0 => "(8)",
            Condition::Grad1 => "(9)",
        }
    }

    /// Short legend text with the formula.
    pub fn label(self) -> &'static str {
        match self {
            Condition::Order0 => "(7) ΣW·V = 1",
            Condition::Grad0 => "(8) Σ∇W·V = 0",
            Condition::Grad1 => "(9) Σ(xⱼ−xᵢ)∇W·V = δ",
        }
    }

    /// Max residual over interior rows of one sample.
    pub fn interior(self, s: &ScanSample) -> f64 {
        match self {
            Condition::Order0 => s.order0,
            Condition::Grad0 => s.grad0,
            Condition::Grad1 => s.grad1,
        }
    }

    /// Max residual over boundary rows of one sample.
    pub fn boundary(self, s: &ScanSample) -> f64 {
        match self {
            Condition::Order0 => s.order0_boundary,
            Condition::Grad0 => s.grad0_boundary,
            Condition::Grad1 => s.grad1_boundary,
        }
    }

    /// The admissible b/Δx intervals of the condition in a scan.
    pub fn intervals(self, r: &ScanResult) -> &[[f64; 2]] {
        match self {
            Condition::Order0 => &r.intervals.order0,
            Condition::Grad0 => &r.intervals.grad0,
            Condition::Grad1 => &r.intervals.grad1,
        }
    }
}
