//! 1-D volumes from a sliding-window interpolatory quadrature, exact for polynomials of
//! a chosen degree: the volumes the global correction of degree p needs on irregular
//! particles (scene key `domain.volumes = "quadrature"`).
//!
//! # Why
//! The global correction makes both curl directions exact for polynomials of degree
//! ≤ p ([`crate::maxwell::correct_curl_global`]). Its two families of conditions are
//! compatible in the interior only if the E and H volumes integrate the products of
//! two such polynomials alike, i.e. if both quadratures are exact for degree 2p − 1 on
//! every stretch of the particles. The Voronoi cells are the trapezoidal rule (p = 1);
//! this rule is its extension to any p.
//!
//! # The rule
//! With the positions sorted, x_0 < … < x_(n−1), and s = 2p nodes per window, every gap
//! [x_j, x_(j+1)] is integrated by the interpolatory rule on the s nodes nearest to it
//! (nodes j − p + 1 … j + p; within p gaps of an end the window narrows symmetrically,
//! down to the trapezoidal rule on the outermost gap):
//!
//! ```text
//! ∫_(x_j)^(x_(j+1)) f dx ≈ Σ_m w_m^(j) f(x_m),     Σ_m w_m^(j) x_m^r = ∫_(x_j)^(x_(j+1)) x^r dx,  r < s,
//! V_m = Σ_j w_m^(j),
//! ```
//! plus the half gaps beyond the outermost particles (the extent the Voronoi cells
//! give), added to the outermost particles. Σ V_m f(x_m) is then exact for every
//! polynomial of degree ≤ 2p − 1 over every stretch of gaps at least p from the ends,
//! and for a smooth f its error there is O(h^(2p)) per gap; near the ends, where the
//! correction leaves its rows free, the degree drops. For p = 1 it is the Voronoi cell length
//! ([`super::voronoi_volumes`]) to rounding. Interpolatory weights are the
//! Newton–Cotes construction on unequal nodes (Davis & Rabinowitz, *Methods of
//! Numerical Integration*, 2nd ed., 1984, §2.5).

use super::ParticleSet;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// The set with its volumes replaced by the sliding-window quadrature weights exact for
/// degree `2·degree − 1` (`degree` = the correction degree p ≥ 1).
///
/// Errors (naming `domain.volumes`): a set that is not 1-D, fewer than 2p particles,
/// two particles at the same position, or a weight ≤ 0 (the particles are too
/// irregular for this degree: the message names the particle).
pub fn quadrature_volumes(set: &ParticleSet, degree: usize) -> Result<ParticleSet> {
    let key = "domain.volumes";
    if set.dim() != 1 {
        return Err(Error::scene(
            key,
            "\"quadrature\" volumes are implemented in 1-D only",
        ));
    }
    let s = 2 * degree.max(1);
    let x = set.axis(0);
    let n = x.len();
    if n < s {
        return Err(Error::scene(
            key,
            format!(
                "\"quadrature\" volumes of degree {} need at least {s} particles per set, got {n}",
                2 * degree - 1
            ),
        ));
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let sorted: Vec<f64> = order.iter().map(|&i| x[i]).collect();
    if let Some(j) = (1..n).find(|&j| sorted[j] <= sorted[j - 1]) {
        return Err(Error::scene(
            key,
            format!("two particles at the same position x = {}", sorted[j]),
        ));
    }
    let mut weights = vec![0.0; n];
    for j in 0..n - 1 {
        // Nodes j − half + 1 … j + half, the window narrowed symmetrically near the ends.
        let half = (s / 2).min(j + 1).min(n - 1 - j);
        let start = j + 1 - half;
        let w = interval_weights(&sorted[start..start + 2 * half], sorted[j], sorted[j + 1]);
        for (m, wm) in w.iter().enumerate() {
            weights[start + m] += wm;
        }
    }
    weights[0] += 0.5 * (sorted[1] - sorted[0]);
    weights[n - 1] += 0.5 * (sorted[n - 1] - sorted[n - 2]);
    let mut volumes = vec![0.0; n];
    for (r, &i) in order.iter().enumerate() {
        if weights[r].is_nan() || weights[r] <= 0.0 {
            return Err(Error::scene(
                key,
                format!(
                    "the quadrature weight of the particle at x = {} is {:e} (not positive): \
                     the particles are too irregular for degree {}; use \"voronoi\" or a \
                     lower kernel.correction_degree",
                    sorted[r],
                    weights[r],
                    2 * degree - 1
                ),
            ));
        }
        volumes[i] = weights[r];
    }
    Ok(ParticleSet::new(vec![x.to_vec()], volumes))
}

/// Weights w of the interpolatory rule on `nodes` for ∫_a^b: `Σ_m w_m u_m^r = ∫ u^r`
/// for r < nodes.len(), solved in the scaled variable u = (x − c)/h (c the middle of
/// [a, b], h the nodes' span) so that the Vandermonde system stays well conditioned.
fn interval_weights(nodes: &[f64], a: f64, b: f64) -> Vec<f64> {
    let s = nodes.len();
    let c = 0.5 * (a + b);
    let h = nodes[s - 1] - nodes[0];
    let u: Vec<f64> = nodes.iter().map(|&x| (x - c) / h).collect();
    let (ua, ub) = ((a - c) / h, (b - c) / h);
    let vandermonde = Mat::<f64>::from_fn(s, s, |r, m| u[m].powi(r as i32));
    let moments = Mat::<f64>::from_fn(s, 1, |r, _| {
        let p = r as i32 + 1;
        (ub.powi(p) - ua.powi(p)) / f64::from(p) * h
    });
    let w = vandermonde.partial_piv_lu().solve(&moments);
    (0..s).map(|m| w[(m, 0)]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jittered(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        (0..n)
            .map(|i| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let r = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                i as f64 + 0.4 * r
            })
            .collect()
    }

    #[test]
    fn every_gap_rule_integrates_polynomials_below_its_node_count_exactly() {
        let x = jittered(8, 11);
        for s in [2usize, 4, 6] {
            let nodes = &x[..s];
            let (a, b) = (x[s / 2 - 1], x[s / 2]);
            let w = interval_weights(nodes, a, b);
            for r in 0..s as i32 {
                let exact = (b.powi(r + 1) - a.powi(r + 1)) / f64::from(r + 1);
                let sum: f64 = nodes.iter().zip(&w).map(|(x, w)| w * x.powi(r)).sum();
                assert!(
                    (sum - exact).abs() <= 1e-11 * exact.abs().max(1.0),
                    "s = {s}, x^{r}"
                );
            }
        }
    }

    #[test]
    fn a_smooth_interior_function_is_integrated_to_order_two_p() {
        // A Gaussian well inside the particles: its integral is known to 1e-16.
        let n = 80;
        let x = jittered(n, 5);
        let set = ParticleSet::new(vec![x.clone()], vec![1.0; n]);
        let f = |t: f64| (-((t - 40.0) / 6.0).powi(2)).exp();
        let exact = 6.0 * std::f64::consts::PI.sqrt();
        let error = |p: usize| {
            let v = quadrature_volumes(&set, p).unwrap();
            let sum: f64 = (0..n).map(|i| v.volumes()[i] * f(x[i])).sum();
            (sum - exact).abs() / exact
        };
        let (e1, e3) = (error(1), error(3));
        assert!(e3 < 1e-2 * e1, "p = 1: {e1:e}, p = 3: {e3:e}");
        let total: f64 = quadrature_volumes(&set, 3).unwrap().volumes().iter().sum();
        let mut sorted = x.clone();
        sorted.sort_by(f64::total_cmp);
        let extent = (sorted[n - 1] - sorted[0])
            + 0.5 * (sorted[1] - sorted[0])
            + 0.5 * (sorted[n - 1] - sorted[n - 2]);
        assert!(
            (total - extent).abs() < 1e-10 * extent,
            "{total} vs {extent}"
        );
    }

    #[test]
    fn degree_one_is_the_voronoi_cell_length() {
        let x = jittered(30, 3);
        let set = ParticleSet::new(vec![x], vec![1.0; 30]);
        let q = quadrature_volumes(&set, 1).unwrap();
        let v = super::super::voronoi_volumes(&set);
        for (a, b) in q.volumes().iter().zip(v.volumes()) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn too_few_particles_are_refused_naming_the_key() {
        let set = ParticleSet::new(vec![vec![0.0, 1.0, 2.0]], vec![1.0; 3]);
        let e = quadrature_volumes(&set, 3).unwrap_err().to_string();
        assert!(
            e.contains("domain.volumes") && e.contains("at least 6"),
            "{e}"
        );
    }
}
