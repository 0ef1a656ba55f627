//! Consistency residuals of one arrangement on a small lattice patch.

use crate::error::Result;
use crate::kernel::KernelKind;
use crate::maxwell::{e_terms, h_terms};
use crate::operator::{
    gradient_residuals, interior_rows, interpolation_residuals, OperatorBuilder, ResidualStats,
};
use crate::particles::{Arrangement, Layout, Polarization};

/// Residuals of conditions (7)–(9) for every operator a scene of the given layout uses,
/// worst case over the operators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchResiduals {
    /// (7), k = 0, on each target ← source pair of the curl terms.
    pub order0: ResidualStats,
    /// (8) on each derivative the curl terms take.
    pub grad0: ResidualStats,
    /// (9) on each derivative the curl terms take, all r.
    pub grad1: ResidualStats,
    /// Signed (9) residual `Σ_j (x_j − x_i)_a ∂_a W V_j − 1` of the first E-update term,
    /// averaged over interior rows (its zeros are the roots reported by the scan).
    pub diagonal: f64,
}

/// The polarization used for a patch of dimension `dim` (1-D Ex/Hy, 2-D TMz or 3-D).
pub fn patch_polarization(dim: usize) -> Polarization {
    match dim {
        1 => Polarization::OneD,
        2 => Polarization::TMz,
        _ => Polarization::ThreeD,
    }
}

/// Residuals on a lattice patch with Δx = 1 large enough that its central rows see the
/// whole support of the kernel at `b = ratio · Δx`.
pub fn patch_residuals(
    kernel: KernelKind,
    layout: Layout,
    dim: usize,
    ratio: f64,
) -> Result<PatchResiduals> {
    let k = kernel.kernel();
    let reach = (k.support() * ratio).ceil() as usize;
    let cells = vec![2 * reach + 4; dim];
    let pol = patch_polarization(dim);
    let arr = Arrangement::lattice(layout, pol, &cells, 1.0, &vec![0.0; dim])?;
    let builder = OperatorBuilder::new(k.as_ref(), ratio);
    let radius = builder.radius();
    let mut order0 = ResidualStats::default();
    let mut grad0 = ResidualStats::default();
    let mut grad1 = ResidualStats::default();
    let mut diagonal = f64::NAN;
    let mut seen_pairs: Vec<(usize, usize)> = Vec::new();
    for (n, term) in e_terms(pol).iter().chain(h_terms(pol)).enumerate() {
        let (ts, ss) = (arr.set_of(term.target), arr.set_of(term.source));
        let (target, source) = (&arr.sets[ts], &arr.sets[ss]);
        let interior = interior_rows(target, source, radius);
        if !seen_pairs.contains(&(ts, ss)) {
            seen_pairs.push((ts, ss));
            let (w, _) = builder.interpolation(target, source);
            let r = interpolation_residuals(&w);
            order0 = order0.worst(ResidualStats::from_rows(&r, 1, &interior));
        }
        let g = builder.gradient(target, source, &[term.axis]);
        let res = gradient_residuals(&g.matrices[0], term.axis, target, source);
        grad0 = grad0.worst(ResidualStats::from_rows(&res.order0, 1, &interior));
        grad1 = grad1.worst(ResidualStats::from_rows(&res.order1, dim, &interior));
        if n == 0 {
            let (mut sum, mut count) = (0.0, 0usize);
            for (i, &inside) in interior.iter().enumerate() {
                if inside {
                    sum += res.order1[i * dim + term.axis];
                    count += 1;
                }
            }
            diagonal = sum / count.max(1) as f64;
        }
    }
    Ok(PatchResiduals {
        order0,
        grad0,
        grad1,
        diagonal,
    })
}
