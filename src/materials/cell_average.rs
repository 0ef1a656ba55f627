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

use super::region::{Material, Region};

/// Sub-samples per axis of a cell: 8 × 8 midpoints in 2-D, 8 in 1-D, so a plane
/// interface is resolved to Δx/8 and ⟨ε⟩ is exact when it cuts the cell at a multiple
/// of 1/8.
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
    pub normal: Option<[f64; 2]>,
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

    /// The averages over the cell of side `h` centred on `p` (`dim` = 1 or 2), each
    /// sub-sample taking the material of the last region containing it, else
    /// `background`.
    ///
    /// PEC regions are left out of the averages (their samples are skipped: their
    /// effect is the staircase E = 0 of [`super::MaterialMap`]); a cell with only PEC
    /// samples takes the background. The interface normal is that of the region,
    /// among those owning a sample of the cell, whose boundary passes nearest to `p`
    /// (so it is the boundary that actually splits the cell, even when the particle
    /// itself lies in a third, enclosing object).
    pub fn over_cell(
        regions: &[Region],
        background: Material,
        p: [f64; 2],
        h: f64,
        dim: usize,
    ) -> CellAverage {
        let half = h / 2.0;
        let (lo, hi) = if dim == 1 {
            ([p[0] - half, p[1]], [p[0] + half, p[1]])
        } else {
            ([p[0] - half, p[1] - half], [p[0] + half, p[1] + half])
        };
        let near: Vec<usize> = (0..regions.len())
            .filter(|&k| regions[k].shape.intersects_box(lo, hi))
            .collect();
        if near.is_empty() {
            return CellAverage::uniform(background, false);
        }
        let n = SUBPIXEL_SAMPLES;
        let offsets: Vec<f64> = (0..n)
            .map(|k| h * ((k as f64 + 0.5) / n as f64 - 0.5))
            .collect();
        let (ny, y_off): (usize, &[f64]) = if dim == 1 { (1, &[0.0]) } else { (n, &offsets) };
        // Owner of every sample (index into `regions`; None = background).
        let mut owners: Vec<Option<usize>> = Vec::with_capacity(n * ny);
        for &dy in &y_off[..ny] {
            for &dx in &offsets {
                let q = [p[0] + dx, p[1] + dy];
                owners.push(
                    near.iter()
                        .rev()
                        .copied()
                        .find(|&k| regions[k].shape.contains(q)),
                );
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
        let count = kept.len() as f64;
        let mean = |f: &dyn Fn(Material) -> f64| -> f64 {
            kept.iter().map(|&o| f(material(o))).sum::<f64>() / count
        };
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
        CellAverage {
            eps: mean(&|m| m.eps_r),
            inv_eps: mean(&|m| 1.0 / m.eps_r),
            mu: mean(&|m| m.mu_r),
            inv_mu: mean(&|m| 1.0 / m.mu_r),
            sigma: mean(&|m| m.sigma),
            sigma_m: mean(&|m| m.sigma_m),
            normal: Some(regions[interface].shape.normal(p)),
            touched,
        }
    }

    /// The effective diagonal entry for a field component along in-plane axis `axis`
    /// (`None`: out of plane, or the 1-D transverse component, which is parallel to
    /// every interface): `1/x_aa = n_a² ⟨1/x⟩ + (1 − n_a²)/⟨x⟩`, or `⟨x⟩` when the
    /// component is parallel to the interface. `electric` chooses ε or μ.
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
