//! The worst interior consistency residuals of a model's operators, shared by the
//! correction tests.

use sph_op::maxwell::{all_terms, term_residual_stats};
use sph_op::simulation::Model;

/// Worst interior (8) and (9) residuals over every term of both operators, measured
/// on the assembled matrices (rows whose support lies inside the source set's box).
pub fn worst_interior_residuals(model: &Model) -> (f64, f64) {
    let ops = &model.operators;
    let radius = model.kernel.kernel().support() * model.b();
    let (mut g0, mut g1) = (0.0f64, 0.0f64);
    for t in all_terms(ops) {
        let (r0, r1) = term_residual_stats(
            ops,
            &t,
            model.medium.eps,
            model.medium.mu,
            model.arrangement.set(t.target),
            model.arrangement.set(t.source),
            radius,
        );
        assert!(r1.interior_rows > 0, "term {t:?} has interior rows");
        g0 = g0.max(r0.interior_max);
        g1 = g1.max(r1.interior_max);
    }
    (g0, g1)
}
