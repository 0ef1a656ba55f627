//! Subpixel averaging of the materials over one particle's cell.
//!
//! After A. Farjadpour, D. Roundy, A. Rodriguez, M. Ibanescu, P. Bermel,
//! J. D. Joannopoulos, S. G. Johnson, G. W. Burr, *Improving accuracy by subpixel
//! smoothing in the finite-difference time domain*, Opt. Lett. 31 (2006) 2972,
//! doi:10.1364/OL.31.002972 (the scheme of MEEP). Over a cell with interface normal
//! n̂ the effective permittivity tensor is
//!
//! ```text
//! ε_eff⁻¹ = P ⟨ε⁻¹⟩ + (1 − P) ⟨ε⟩⁻¹,   P = n̂ n̂ᵀ
//! ```
//! (the field component normal to the interface sees the harmonic mean, the
//! tangential ones the arithmetic mean). We keep the diagonal only:
//! `1/ε_aa = n_a² ⟨1/ε⟩ + (1 − n_a²)/⟨ε⟩`; the off-diagonal terms `n_a n_b (⟨1/ε⟩ −
//! 1/⟨ε⟩)` would couple components that live on different particles and are dropped.
//! μ is averaged the same way for the H components.
//!
//! The same formula serves every dimension, per axis of the component: in 3-D a cell
//! is a cube and n̂ has three components, so Ex, Ey, Ez (Hx, Hy, Hz) each take
//! `n_a²` of the harmonic mean ⟨1/ε⟩⁻¹ and `1 − n_a²` of the arithmetic mean ⟨ε⟩ (an
//! interface ⊥ z: Ex, Ey arithmetic, Ez harmonic); in 2-D the out-of-plane Ez (Hz) is
//! parallel to every interface and takes ⟨ε⟩; in 1-D both components do.

use super::region::{Material, Region};
use crate::geometry::Point;

/// Sub-samples per axis of a cell: 8 × 8 × 8 midpoints in 3-D, 8 × 8 in 2-D, 8 in
/// 1-D, so a plane interface is resolved to Δx/8 and ⟨ε⟩ is exact when it cuts the
/// cell at a multiple of 1/8.
pub const SUBPIXEL_SAMPLES: usize = 8;

/// The material statistics of one particle's cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellAverage {
    /// ⟨ε_r⟩.
    pub eps: f64,
    /// ⟨1/ε_r⟩.
    pub inv_eps: f64,
    /// ⟨μ_r⟩.
    pub mu: f64,
    /// ⟨1/μ_r⟩.
    pub inv_mu: f64,
    /// ⟨σ⟩ (S/m).
    pub sigma: f64,
    /// ⟨σ_m⟩ (Ω/m).
    pub sigma_m: f64,
    /// Unit normal of the interface through the cell; `None` for a uniform cell.
    pub normal: Option<Point>,
    /// Whether any object owns part of the cell (or the particle position).
    pub touched: bool,
}

impl CellAverage {
    /// A uniform cell of material `m`.
    pub fn uniform(m: Material, touched: bool) -> CellAverage {
        CellAverage {
            eps: m.eps_r,
            inv_eps: 1.0 / m.eps_r,
            mu: m.mu_r,
            inv_mu: 1.0 / m.mu_r,
            sigma: m.sigma,
            sigma_m: m.sigma_m,
            normal: None,
            touched,
        }
    }

    /// The arithmetic means of ε, 1/ε, μ, 1/μ, σ and σ_m over `samples` (at least one),
    /// with the interface normal `normal`.
    pub fn mean_of(samples: &[Material], normal: Option<Point>, touched: bool) -> CellAverage {
        let count = samples.len() as f64;
        let mean =
            |f: &dyn Fn(&Material) -> f64| -> f64 { samples.iter().map(f).sum::<f64>() / count };
        CellAverage {
            eps: mean(&|m| m.eps_r),
            inv_eps: mean(&|m| 1.0 / m.eps_r),
            mu: mean(&|m| m.mu_r),
            inv_mu: mean(&|m| 1.0 / m.mu_r),
            sigma: mean(&|m| m.sigma),
            sigma_m: mean(&|m| m.sigma_m),
            normal,
            touched,
        }
    }

    /// The averages over the cell of side `h` centred on `p` (`dim` = 1, 2 or 3: an
    /// interval along x, a square in the plane `z = p[2]`, a cube), each sub-sample
    /// taking the material of the last region containing it, else `background`.
    ///
    /// PEC regions are left out of the averages (their samples are skipped: their
    /// effect is the staircase E = 0 of [`super::MaterialMap`]); a cell with only PEC
    /// samples takes the background. The interface normal is that of the region,
    /// among those owning a sample of the cell, whose boundary passes nearest to `p`
    /// (so it is the boundary that actually splits the cell, even when the particle
    /// itself lies in a third, enclosing object).
    ///
    /// In 3-D a cell that lies wholly inside the last region meeting it (signed
    /// distance of the centre ≤ −(√3/2) h, so every sub-sample is inside) is uniform
    /// without sampling: the same result as sampling, at the cost of one distance.
    pub fn over_cell(
        regions: &[Region],
        background: Material,
        p: Point,
        h: f64,
        dim: usize,
    ) -> CellAverage {
        let half = h / 2.0;
        let reach = |a: usize| if a < dim { half } else { 0.0 };
        let lo: Point = std::array::from_fn(|a| p[a] - reach(a));
        let hi: Point = std::array::from_fn(|a| p[a] + reach(a));
        let near: Vec<usize> = (0..regions.len())
            .filter(|&k| regions[k].shape.intersects_box(lo, hi))
            .collect();
        let Some(&last) = near.last() else {
            return CellAverage::uniform(background, false);
        };
        if dim == 3 && regions[last].shape.signed_distance(p) <= -(3f64.sqrt() * half) {
            let m = regions[last].material;
            return CellAverage::uniform(if m.pec { background } else { m }, true);
        }
        let n = SUBPIXEL_SAMPLES;
        let offsets: Vec<f64> = (0..n)
            .map(|k| h * ((k as f64 + 0.5) / n as f64 - 0.5))
            .collect();
        let across = |a: usize| -> &[f64] {
            if a < dim {
                &offsets
            } else {
                &[0.0]
            }
        };
        // Owner of every sample (index into `regions`; None = background), x fastest.
        let mut owners: Vec<Option<usize>> = Vec::with_capacity(n.pow(dim as u32));
        for &dz in across(2) {
            for &dy in across(1) {
                for &dx in &offsets {
                    let q = [p[0] + dx, p[1] + dy, p[2] + dz];
                    owners.push(
                        near.iter()
                            .rev()
                            .copied()
                            .find(|&k| regions[k].shape.contains(q)),
                    );
                }
            }
        }
        let touched = owners.iter().any(Option::is_some);
        let material = |o: Option<usize>| o.map_or(background, |k| regions[k].material);
        let kept: Vec<Option<usize>> = owners
            .iter()
            .copied()
            .filter(|&o| !material(o).pec)
            .collect();
        if kept.is_empty() {
            return CellAverage::uniform(background, touched);
        }
        if kept.iter().all(|&o| o == kept[0]) {
            return CellAverage::uniform(material(kept[0]), touched);
        }
        let mut owning: Vec<usize> = kept.iter().flatten().copied().collect();
        owning.sort_unstable();
        owning.dedup();
        let interface = owning
            .iter()
            .copied()
            .min_by(|&a, &b| {
                let da = regions[a].shape.signed_distance(p).abs();
                let db = regions[b].shape.signed_distance(p).abs();
                da.total_cmp(&db)
            })
            .expect("a mixed cell has an owning region");
        let samples: Vec<Material> = kept.iter().map(|&o| material(o)).collect();
        CellAverage::mean_of(&samples, Some(regions[interface].shape.normal(p)), touched)
    }

    /// The effective diagonal entry for a field component along axis `axis` (0, 1, 2;
    /// `None`: the 2-D out-of-plane component or the 1-D transverse one, which are
    /// parallel to every interface): `1/x_aa = n_a² ⟨1/x⟩ + (1 − n_a²)/⟨x⟩`, or `⟨x⟩`
    /// when the component is parallel to the interface. `electric` chooses ε or μ.
    pub fn effective(&self, electric: bool, axis: Option<usize>) -> f64 {
        let (mean, inv_mean) = if electric {
            (self.eps, self.inv_eps)
        } else {
            (self.mu, self.inv_mu)
        };
        match (axis, self.normal) {
            (Some(a), Some(nrm)) => {
                let n2 = nrm[a] * nrm[a];
                let inv = n2 * inv_mean + (1.0 - n2) / mean;
                1.0 / inv
            }
            _ => mean,
        }
    }
}
