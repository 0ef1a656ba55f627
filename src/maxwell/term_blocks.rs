//! Recovering the gradient matrix of each curl term from assembled curl operators.

use super::{e_terms, h_terms, CurlOperators, CurlTerm};
use crate::operator::SparseMatrix;

/// The gradient `G_a(T ← S)` of `term`, read back from the block of `C_EH` (or `C_HE`)
/// that the term filled: `block = sign · dt/m · G` with `m = ε` or `μ`.
pub fn term_gradient(ops: &CurlOperators, term: &CurlTerm, eps: f64, mu: f64) -> SparseMatrix {
    let electric = term.target.is_electric();
    let (m, material) = if electric {
        (&ops.c_eh, eps)
    } else {
        (&ops.c_he, mu)
    };
    let rb = ops.block(term.target).expect("target block");
    let cb = ops.block(term.source).expect("source block");
    let scale = material / (f64::from(term.sign) * ops.dt);
    let mut indptr = vec![0usize];
    let mut indices = Vec::new();
    let mut data = Vec::new();
    for i in rb.offset..rb.offset + rb.len {
        let row = m.outer_view(i).expect("row in range");
        for (j, &v) in row.iter() {
            if cb.holds(j) {
                indices.push((j - cb.offset) as u32);
                data.push(v * scale);
            }
        }
        indptr.push(indices.len());
    }
    SparseMatrix::new((rb.len, cb.len), indptr, indices, data)
}

/// All curl terms of the operators' polarization, E update first.
pub fn all_terms(ops: &CurlOperators) -> Vec<CurlTerm> {
    e_terms(ops.polarization)
        .iter()
        .chain(h_terms(ops.polarization))
        .copied()
        .collect()
}

/// Conditions (8) and (9) of the gradient of `term`, read directly from its block in
/// the curl operators (no copy of the block): `(grad0, grad1)` statistics over
/// interior rows (support ball of `radius` inside the source set's box) and boundary
/// rows.
pub fn term_residual_stats(
    ops: &CurlOperators,
    term: &CurlTerm,
    eps: f64,
    mu: f64,
    target: &crate::particles::ParticleSet,
    source: &crate::particles::ParticleSet,
    radius: f64,
) -> (
    crate::operator::ResidualStats,
    crate::operator::ResidualStats,
) {
    term_residual_stats_periodic(
        ops,
        term,
        eps,
        mu,
        target,
        source,
        radius,
        crate::particles::Periodicity::none(),
    )
}

/// [`term_residual_stats`] with minimum-image offsets `(x_j − x_i)` along the periodic
/// axes of `periodicity`, along which every row counts as interior
/// ([`crate::particles::Periodicity::ball_inside`]).
#[allow(clippy::too_many_arguments)]
pub fn term_residual_stats_periodic(
    ops: &CurlOperators,
    term: &CurlTerm,
    eps: f64,
    mu: f64,
    target: &crate::particles::ParticleSet,
    source: &crate::particles::ParticleSet,
    radius: f64,
    periodicity: crate::particles::Periodicity,
) -> (
    crate::operator::ResidualStats,
    crate::operator::ResidualStats,
) {
    use crate::operator::ResidualAccumulator;
    let electric = term.target.is_electric();
    let (m, material) = if electric {
        (&ops.c_eh, eps)
    } else {
        (&ops.c_he, mu)
    };
    let rb = ops.block(term.target).expect("target block");
    let cb = ops.block(term.source).expect("source block");
    let scale = material / (f64::from(term.sign) * ops.dt);
    let dim = target.dim();
    let (lo, hi) = source.bounds().unwrap_or(([0.0; 3], [0.0; 3]));
    let mut g0 = ResidualAccumulator::default();
    let mut g1 = ResidualAccumulator::default();
    let mut buffer = crate::operator::RowBuffer::default();
    for i in 0..rb.len {
        let p = target.position(i);
        let (s0, s1) = row_moments(
            m,
            rb.offset + i,
            p,
            cb,
            scale,
            source,
            &periodicity,
            term.axis,
            &mut buffer,
        );
        let inside = periodicity.ball_inside(p, radius, lo, hi, dim);
        g0.push_row(&[s0], inside);
        g1.push_row(&s1[..dim], inside);
    }
    (g0.finish(), g1.finish())
}

/// The (8)/(9) residuals of one row of a curl term whose target particle sits at `p`:
/// `Σ_j g_ij` and `Σ_j (x_j − x_i) g_ij − e_axis` over the entries of row `row` of `m`
/// in the source block `cb`, with `g_ij = scale · a_ij` the gradient weight (the row
/// scaled back by the material, the term's sign and dt) and minimum-image offsets
/// along the periodic axes of `periodicity`.
#[allow(clippy::too_many_arguments)]
pub fn row_moments(
    m: &dyn crate::operator::RowEntries,
    row: usize,
    p: [f64; 3],
    cb: super::ComponentBlock,
    scale: f64,
    source: &crate::particles::ParticleSet,
    periodicity: &crate::particles::Periodicity,
    axis: usize,
    buffer: &mut crate::operator::RowBuffer,
) -> (f64, [f64; 3]) {
    let (cols, vals) = m.row(row, &mut 0, buffer);
    entry_moments(
        cols.iter().zip(vals).map(|(&j, &v)| (j as usize, v)),
        p,
        cb,
        scale,
        |k| source.position(k),
        source.dim(),
        periodicity,
        axis,
    )
}

/// [`row_moments`] over the entries `(column, value)` of one row, in column order,
/// with the source particle `k` of block `cb` at `source_position(k)` in `dim`
/// dimensions.
#[allow(clippy::too_many_arguments)]
pub fn entry_moments(
    entries: impl Iterator<Item = (usize, f64)>,
    p: [f64; 3],
    cb: super::ComponentBlock,
    scale: f64,
    source_position: impl Fn(usize) -> [f64; 3],
    dim: usize,
    periodicity: &crate::particles::Periodicity,
    axis: usize,
) -> (f64, [f64; 3]) {
    let (mut s0, mut s1) = (0.0, [0.0; 3]);
    for (j, v) in entries {
        if !cb.holds(j) {
            continue;
        }
        let g = v * scale;
        let d = periodicity.displacement(source_position(j - cb.offset), p, dim);
        s0 += g;
        for r in 0..dim {
            s1[r] += d[r] * g;
        }
    }
    s1[axis] -= 1.0;
    (s0, s1)
}
