//! Moment-fitted volumes in any dimension (scene keys `domain.volumes = "moments"` and `"hats"`): the
//! volumes closest to the nominal ones that integrate every coarse hat function and its
//! first moments exactly over the domain box.
//!
//! # Why
//! The global correction of degree 1 needs E and H volumes that integrate smooth
//! functions alike, to second order, on every stretch of the domain (the compatibility
//! of its two families of conditions, see [`crate::maxwell::correct_curl_global`]). On a
//! jittered set the nominal volumes Δx^d do not. Their error in `Σ_i V_i f(x_i)` is
//! `Σ_i Δx^d ∇f·δ_i`, first order in the jitter δ. In 1-D the Voronoi cells fix this
//! ([`super::voronoi_volumes`]); in 2-D and 3-D they do not, because a Voronoi cell's
//! centroid is not its particle.
//!
//! # The rule
//! Take the tensor-product hat functions φ_n of a coarse grid of spacing H ≈ `spacing`
//! ([`MOMENT_CELL_DX`] Δx in scenes) over the box, and for each the monomials m ∈ {1, (x_a − X_n,a)/H_a}. Among all
//! volumes with
//!
//! ```text
//! Σ_i V_i φ_n(x_i) m(x_i) = ∫_box φ_n m dx      for every n and m,
//! ```
//! take the closest to the nominal ones `V⁰` in `Σ_i (V_i − V⁰_i)² / V⁰_i`
//! (`domain.volumes = "hats"` keeps only the conditions m = 1):
//! `V = V⁰ + D Cᵀ λ`, `D = diag(V⁰)`, `(C D Cᵀ) λ = r − C V⁰`, a sparse SPD system of
//! up to d + 1 unknowns per coarse node (the moments implied by the others are dropped),
//! factored by faer's sparse Cholesky. The hats
//! with these moments span the piecewise-linear functions times linear ones, so the
//! quadrature is exact for every linear function over the box, and for a smooth f its
//! error is O(H²) locally instead of the nominal volumes' O(δ). This is the
//! moment-fitting construction of quadrature weights on point clouds (Müller, Kummer,
//! Oberlack, Int. J. Numer. Meth. Eng. 96 (2013) 512, for cut cells; here on the hat
//! functions of a coarse grid). A volume that comes out ≤ 0 is refused, naming the
//! particle.
//!
//! # Hats alone
//! On a lattice the box-clipped cells are the trapezoid rule (particles on the coarse
//! nodes) or the midpoint rule (particles half a spacing off), both exact for the
//! piecewise-linear hats but not for the piecewise-quadratic `φ_n (x_a − X_n,a)`. So the
//! first moments move lattice volumes: on a 24² lattice to 0.630–1.222 of Δx² in the
//! interior (unit test below), and the corrected operator on that lattice is no longer Yee's
//! (README, *Irregular particles*). The hats alone are met by the lattice cells, leave
//! them unchanged, and still make every linear function exact over the box (the hats
//! reproduce linear functions).

use super::ParticleSet;
use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use std::collections::BTreeMap;

/// Coarse-grid spacing of the scene rule, in units of Δx. At 2 Δx and 3 Δx some fitted
/// volumes of a 20 %-jittered TMz Yee set come out negative (README); at 4 Δx none do
/// at 20 % or 30 % jitter.
pub const MOMENT_CELL_DX: f64 = 4.0;

/// The coarse grid: `nodes[a] + 1` hat nodes along axis a, spacing `h[a]`.
struct CoarseGrid {
    dim: usize,
    lo: [f64; 3],
    h: [f64; 3],
    cells: [usize; 3],
}

impl CoarseGrid {
    fn new(lo: &[f64], hi: &[f64], spacing: f64) -> CoarseGrid {
        let dim = lo.len();
        let mut g = CoarseGrid {
            dim,
            lo: [0.0; 3],
            h: [1.0; 3],
            cells: [0; 3],
        };
        for a in 0..dim {
            let length = hi[a] - lo[a];
            let n = ((length / spacing).round() as usize).max(1);
            g.lo[a] = lo[a];
            g.cells[a] = n;
            g.h[a] = length / n as f64;
        }
        g
    }

    fn nodes(&self) -> usize {
        (0..self.dim).map(|a| self.cells[a] + 1).product()
    }

    fn index(&self, n: [usize; 3]) -> usize {
        let mut id = 0;
        for a in (0..self.dim).rev() {
            id = id * (self.cells[a] + 1) + n[a];
        }
        id
    }

    /// The 2^d hats of the coarse cell holding `p`: node, value, and the scaled offsets
    /// `(p_a − X_a)/h_a`. A particle a little outside the box (a jittered face particle)
    /// takes the outermost cell's hats extended linearly, so that they still reproduce
    /// linear functions at its true position.
    fn hats(&self, p: [f64; 3], out: &mut Vec<(usize, f64, [f64; 3])>) {
        out.clear();
        let mut base = [0usize; 3];
        let mut frac = [0.0; 3];
        for a in 0..self.dim {
            let t = (p[a] - self.lo[a]) / self.h[a];
            let c = (t.floor().max(0.0) as usize).min(self.cells[a] - 1);
            base[a] = c;
            frac[a] = t - c as f64;
        }
        for corner in 0..(1usize << self.dim) {
            let mut n = [0usize; 3];
            let mut value = 1.0;
            let mut offset = [0.0; 3];
            for a in 0..self.dim {
                let up = (corner >> a) & 1 == 1;
                n[a] = base[a] + usize::from(up);
                value *= if up { frac[a] } else { 1.0 - frac[a] };
                offset[a] = if up { frac[a] - 1.0 } else { frac[a] };
            }
            if value != 0.0 {
                out.push((self.index(n), value, offset));
            }
        }
    }

    /// Multi-index of node `node`.
    fn decode(&self, node: usize) -> [usize; 3] {
        let mut n = [0usize; 3];
        let mut rest = node;
        for (na, &cells) in n.iter_mut().zip(&self.cells).take(self.dim) {
            *na = rest % (cells + 1);
            rest /= cells + 1;
        }
        n
    }

    /// Row of condition `m` (0: the hat, 1 + a: its moment along a) of node `node` in
    /// the system, or `None` for the dropped ones. The hats reproduce linear functions,
    /// `Σ_n φ_n (x_a − X_n,a) ≡ 0`, so along every grid line of axis a the a-moments are
    /// dependent; the moment of the line's last node is implied by the others (also on
    /// the right-hand side, as `∫ Σ_n φ_n (x_a − X_n,a) = 0`) and is dropped.
    fn rows(&self, first_moments: bool) -> (Vec<Option<usize>>, usize) {
        let q = 1 + self.dim;
        let mut map = vec![None; self.nodes() * q];
        let mut next = 0;
        for node in 0..self.nodes() {
            let n = self.decode(node);
            for m in 0..q {
                if m == 0 || (first_moments && n[m - 1] < self.cells[m - 1]) {
                    map[node * q + m] = Some(next);
                    next += 1;
                }
            }
        }
        (map, next)
    }

    /// `∫_box φ_n m` for the node `n`: per axis, a hat integrates to h (interior) or
    /// h/2 (end node), and its first moment in units of h to 0 (interior), +h/6 (lower
    /// end) or −h/6 (upper end).
    fn moments(&self, node: usize, q: usize) -> Vec<f64> {
        let n = self.decode(node);
        let zeroth = |a: usize| {
            if n[a] == 0 || n[a] == self.cells[a] {
                0.5 * self.h[a]
            } else {
                self.h[a]
            }
        };
        let first = |a: usize| {
            if n[a] == 0 {
                self.h[a] / 6.0
            } else if n[a] == self.cells[a] {
                -self.h[a] / 6.0
            } else {
                0.0
            }
        };
        let mut out = vec![0.0; q];
        out[0] = (0..self.dim).map(zeroth).product();
        for a in 0..self.dim {
            out[1 + a] = (0..self.dim)
                .map(|b| if b == a { first(b) } else { zeroth(b) })
                .product();
        }
        out
    }
}

/// The set with moment-fitted volumes over the box `[lo, hi]` on a coarse grid of about
/// `spacing` (see the module docs), with the hats' first moments (`first_moments`) or
/// the hats alone. The starting volumes V⁰ are the particles' cells of
/// side `dx` clipped to the box (a particle on a face starts from half a cell, on an
/// edge or corner from a quarter or an eighth). Errors name `domain.volumes`.
pub fn moment_fitted_volumes(
    set: &ParticleSet,
    lo: &[f64],
    hi: &[f64],
    dx: f64,
    spacing: f64,
    first_moments: bool,
) -> Result<ParticleSet> {
    let key = "domain.volumes";
    let dim = set.dim();
    let grid = CoarseGrid::new(lo, hi, spacing);
    let q = 1 + dim;
    let (row_of, n) = grid.rows(first_moments);
    let v0: Vec<f64> = (0..set.len())
        .map(|i| {
            let p = set.position(i);
            (0..dim)
                .map(|a| {
                    ((p[a] + 0.5 * dx).min(hi[a]) - (p[a] - 0.5 * dx).max(lo[a])).max(0.25 * dx)
                })
                .product()
        })
        .collect();
    let v0 = &v0[..];
    // Per particle: its (row, coefficient) entries of C.
    let mut columns: Vec<Vec<(usize, f64)>> = Vec::with_capacity(set.len());
    let mut hats = Vec::new();
    for i in 0..set.len() {
        grid.hats(set.position(i), &mut hats);
        let mut col = Vec::with_capacity(hats.len() * q);
        for &(node, value, offset) in &hats {
            for m in 0..q {
                if let Some(r) = row_of[node * q + m] {
                    col.push((r, if m == 0 { value } else { value * offset[m - 1] }));
                }
            }
        }
        columns.push(col);
    }
    let mut rhs = vec![0.0; n];
    for node in 0..grid.nodes() {
        for (m, v) in grid.moments(node, q).into_iter().enumerate() {
            if let Some(r) = row_of[node * q + m] {
                rhs[r] = v;
            }
        }
    }
    for (col, &v) in columns.iter().zip(v0) {
        for &(r, c) in col {
            rhs[r] -= c * v;
        }
    }
    let mut entries: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    for (col, &v) in columns.iter().zip(v0) {
        for &(r, cr) in col {
            for &(s, cs) in col {
                if s <= r {
                    *entries.entry((r, s)).or_insert(0.0) += v * cr * cs;
                }
            }
        }
    }
    let triplets: Vec<Triplet<usize, usize, f64>> = entries
        .into_iter()
        .map(|((r, s), v)| Triplet::new(r, s, v))
        .collect();
    let system = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
        .map_err(|e| Error::scene(key, format!("moment-fitted volumes: {e:?}")))?;
    let llt = system.sp_cholesky(faer::Side::Lower).map_err(|_| {
        Error::scene(
            key,
            format!(
                "\"moments\" volumes: a coarse cell of {spacing:e} m holds too few particles \
                 for its moment conditions; use fewer, larger cells (a larger spacing) or \
                 \"nominal\""
            ),
        )
    })?;
    let mut lambda = faer::Mat::<f64>::from_fn(n, 1, |r, _| rhs[r]);
    llt.solve_in_place(&mut lambda);
    let mut volumes = Vec::with_capacity(set.len());
    for (i, (col, &v)) in columns.iter().zip(v0).enumerate() {
        let t: f64 = col.iter().map(|&(r, c)| c * lambda[(r, 0)]).sum();
        let vi = v + v * t;
        if vi.is_nan() || vi <= 0.0 {
            return Err(Error::scene(
                key,
                format!(
                    "the moment-fitted volume of the particle at {:?} is {vi:e} (not positive); \
                     the particles are too irregular for \"moments\", use \"nominal\"",
                    &set.position(i)[..dim]
                ),
            ));
        }
        volumes.push(vi);
    }
    let coords = (0..dim).map(|a| set.axis(a).to_vec()).collect();
    Ok(ParticleSet::new(coords, volumes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jittered_2d(n: usize, seed: u64, jitter: f64) -> ParticleSet {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for i in 0..=n {
            for j in 0..=n {
                x.push((i as f64 + 2.0 * jitter * next()).clamp(0.0, n as f64));
                y.push((j as f64 + 2.0 * jitter * next()).clamp(0.0, n as f64));
            }
        }
        let count = x.len();
        ParticleSet::new(vec![x, y], vec![1.0; count])
    }

    #[test]
    fn linear_functions_are_integrated_exactly_over_the_box() {
        let n = 20;
        let set = jittered_2d(n, 3, 0.2);
        let v = moment_fitted_volumes(&set, &[0.0, 0.0], &[n as f64, n as f64], 1.0, 2.0, true)
            .unwrap();
        assert_linear_functions_exact(&v, n);
    }

    /// Asserts that the volumes of `v` integrate 1, x and y exactly over [0, n]².
    fn assert_linear_functions_exact(v: &ParticleSet, n: usize) {
        let area = (n * n) as f64;
        let sum: f64 = v.volumes().iter().sum();
        let exact_m = area * n as f64 / 2.0;
        assert!((sum - area).abs() < 1e-9 * area, "{sum} vs {area}");
        for a in 0..2 {
            let m: f64 = (0..v.len())
                .map(|i| v.volumes()[i] * v.position(i)[a])
                .sum();
            assert!(
                (m - exact_m).abs() < 1e-9 * exact_m,
                "axis {a}: {m} vs {exact_m}"
            );
        }
    }

    #[test]
    fn hats_alone_keep_lattice_cells_and_integrate_linear_functions_on_jittered_sets() {
        let n = 24;
        for (set, lattice) in [
            (jittered_2d(n, 3, 0.0), true),
            (jittered_2d(n, 3, 0.2), false),
        ] {
            // Start from the box-clipped cells (`dx` = 1): the lattice is already exact.
            let v =
                moment_fitted_volumes(&set, &[0.0, 0.0], &[n as f64, n as f64], 1.0, 4.0, false)
                    .unwrap();
            assert_linear_functions_exact(&v, n);
            if lattice {
                for i in 0..v.len() {
                    let p = v.position(i);
                    let cell: f64 = (0..2)
                        .map(|a| (p[a] + 0.5).min(n as f64) - (p[a] - 0.5).max(0.0))
                        .product();
                    assert!(
                        (v.volumes()[i] - cell).abs() < 1e-12,
                        "{i}: {}",
                        v.volumes()[i]
                    );
                }
            }
        }
        // With the first moments the same lattice's interior cells (Δx² = 1) move.
        let set = jittered_2d(n, 3, 0.0);
        let v = moment_fitted_volumes(&set, &[0.0, 0.0], &[n as f64, n as f64], 1.0, 4.0, true)
            .unwrap();
        let interior: Vec<f64> = (0..v.len())
            .filter(|&i| {
                let p = v.position(i);
                (0..2).all(|a| p[a] >= 1.0 && p[a] <= n as f64 - 1.0)
            })
            .map(|i| v.volumes()[i])
            .collect();
        let (lo, hi) = interior
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        println!("moments on a {n}² lattice: interior volumes {lo:.3}..{hi:.3} of Δx²");
        assert!(lo < 0.9 && hi > 1.1, "{lo} {hi}");
    }

    #[test]
    fn a_smooth_function_is_integrated_better_than_with_nominal_volumes() {
        let n = 40;
        let set = jittered_2d(n, 9, 0.2);
        let v = moment_fitted_volumes(&set, &[0.0, 0.0], &[n as f64, n as f64], 1.0, 2.0, true)
            .unwrap();
        // A Gaussian well inside the box: ∫ = π s².
        let s = 6.0;
        let f = |p: [f64; 3]| (-((p[0] - 20.0).powi(2) + (p[1] - 20.0).powi(2)) / (s * s)).exp();
        let exact = std::f64::consts::PI * s * s;
        let err = |set: &ParticleSet| {
            let sum: f64 = (0..set.len())
                .map(|i| set.volumes()[i] * f(set.position(i)))
                .sum();
            (sum - exact).abs() / exact
        };
        let (nominal, fitted) = (err(&set), err(&v));
        assert!(
            fitted < 0.1 * nominal,
            "nominal {nominal:e}, fitted {fitted:e}"
        );
    }
}
