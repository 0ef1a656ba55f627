//! Numerical dispersion of the assembled operators on a uniform lattice.

use super::Geometry;
use crate::kernel::KernelKind;
use crate::maxwell::{assemble_curl, Medium};
use crate::particles::{Arrangement, ParticleSet};
use num_complex::Complex;
use serde::Serialize;
use std::f64::consts::PI;

/// The Fourier symbol of the leapfrog pair of an infinite uniform lattice, read from
/// the central rows of the operators assembled on a lattice patch.
///
/// On a lattice the operators are translation invariant away from the edges, so a
/// Bloch wave `E_e(x) = Ê_e e^{i k·x}`, `H_h(y) = Ĥ_h e^{i k·y}` (each component at
/// its own particle positions) is an eigenvector of both products, with symbols
/// ```text
/// Ĉ_EH[e, h](k) = Σ_{j ∈ h} C_EH[i_e, j] e^{i k·(y_j − x_{i_e})},
/// Ĉ_HE[h, e](k) = Σ_{j ∈ e} C_HE[i_h, j] e^{i k·(x_j − y_{i_h})},
/// ```
/// with i_e, i_h the particles nearest the patch centre (their whole support lies
/// inside the patch). These are the eigenvalues of the operators of a periodic patch,
/// computed without assembling one. Eliminating H, the E amplitude of leapfrog obeys
/// `z − 2 + 1/z = −λ(k)`, `λ(k) = −Σ_h Ĉ_EH[0, h] Ĉ_HE[h, 0] · dt²` (one E component:
/// 1-D and TMz), so with `z = e^{iω dt}`
/// ```text
/// sin(ω dt / 2) = (dt/2) √s(k),   s(k) = λ(k)/dt²  (the semi-discrete ω²),
/// ```
/// and the numerical phase velocity is `ω/|k|`. For the nearest-neighbour stencil on
/// the staggered line `√s = (2c/Δx) sin(kΔx/2)`: Yee's relation
/// `sin(ω dt/2) = (c dt/Δx) sin(k Δx/2)`. The lattice's stability limit is
/// `dt_max = 2 / √(max_k s(k))` over the Brillouin zone.
#[derive(Debug, Clone)]
pub struct LatticeSymbol {
    /// Geometry.
    pub geometry: Geometry,
    /// Kernel.
    pub kernel: KernelKind,
    /// b/Δx.
    pub b_over_dx: f64,
    /// Δx (m).
    pub dx: f64,
    /// Speed of light of the medium (m/s).
    pub c: f64,
    /// Central row of the E component: `(offset x_j − x_i, value)` per H block.
    e_row: Vec<Vec<([f64; 2], f64)>>,
    /// Central row of each H component: `(offset, value)` of the E block.
    h_rows: Vec<Vec<([f64; 2], f64)>>,
}

/// One point of a dispersion curve.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DispersionPoint {
    /// Particles per wavelength, 2π/(|k| Δx).
    pub ppw: f64,
    /// Semi-discrete phase velocity √s/|k| over c.
    pub semi_discrete: f64,
    /// Leapfrog phase velocity ω/(|k| c) at the given dt (NaN beyond the limit).
    pub leapfrog: f64,
}

impl LatticeSymbol {
    /// Assembles the operators of `geometry` on a lattice patch of Δx = 1 m in vacuum,
    /// large enough (support + 3 cells beyond the centre) that the central rows are
    /// complete, and keeps their central rows.
    ///
    /// # Panics
    /// If the polarization has more than one E component (TEz).
    pub fn new(geometry: Geometry, kernel: KernelKind, b_over_dx: f64) -> Self {
        let k = kernel.kernel();
        let dim = geometry.dim();
        let reach = (k.support() * b_over_dx).ceil() as usize;
        let cells = vec![2 * reach + 6; dim];
        let arr = Arrangement::lattice(
            geometry.layout,
            geometry.polarization,
            &cells,
            1.0,
            &vec![0.0; dim],
        )
        .expect("lattice patch");
        let medium = Medium::vacuum();
        let (ops, _) = assemble_curl(&arr, k.as_ref(), b_over_dx, medium, 0.0);
        assert_eq!(
            ops.e_blocks.len(),
            1,
            "lattice symbol: one E component (1-D, TMz) only"
        );
        let centre = [
            cells[0] as f64 / 2.0,
            cells.get(1).map_or(0.0, |&c| c as f64 / 2.0),
            0.0,
        ];
        let row_of = |m: &crate::operator::SparseMatrix,
                      blocks: &[crate::maxwell::ComponentBlock],
                      target: &ParticleSet,
                      i_local: usize,
                      row: usize| {
            let p = target.position(i_local);
            let view = m.outer_view(row).expect("row");
            blocks
                .iter()
                .map(|cb| {
                    let src = &arr.sets[cb.set];
                    view.iter()
                        .filter(|(j, _)| cb.holds(*j))
                        .map(|(j, &v)| {
                            let q = src.position(j - cb.offset);
                            ([q[0] - p[0], q[1] - p[1]], v)
                        })
                        .collect::<Vec<_>>()
                })
                .collect::<Vec<_>>()
        };
        let central = |blk: &crate::maxwell::ComponentBlock| {
            let set = &arr.sets[blk.set];
            let i = set.nearest(centre).expect("non-empty");
            (set, i, blk.offset + i)
        };
        let eb = ops.e_blocks[0];
        let (eset, ei, erow) = central(&eb);
        let e_row = row_of(&ops.c_eh, &ops.h_blocks, eset, ei, erow);
        let h_rows = ops
            .h_blocks
            .iter()
            .map(|hb| {
                let (hset, hi, hrow) = central(hb);
                row_of(&ops.c_he, &ops.e_blocks, hset, hi, hrow)
                    .pop()
                    .expect("one E block")
            })
            .collect();
        LatticeSymbol {
            geometry,
            kernel,
            b_over_dx,
            dx: 1.0,
            c: medium.c(),
            e_row,
            h_rows,
        }
    }

    /// Stored nonzeros per lattice cell of both operators: the central E row plus the
    /// central row of every H component (each component set has one particle per cell).
    pub fn nnz_per_cell(&self) -> usize {
        self.e_row.iter().map(Vec::len).sum::<usize>()
            + self.h_rows.iter().map(Vec::len).sum::<usize>()
    }

    /// `s(k)` (1/s²), the semi-discrete ω² of wavevector `k` (1/m); complex in general,
    /// real for these symmetric lattices.
    pub fn s(&self, k: [f64; 2]) -> Complex<f64> {
        let sym = |row: &[([f64; 2], f64)]| -> Complex<f64> {
            row.iter()
                .map(|(d, v)| Complex::from_polar(*v, k[0] * d[0] + k[1] * d[1]))
                .sum()
        };
        -self
            .e_row
            .iter()
            .zip(&self.h_rows)
            .map(|(eh, he)| sym(eh) * sym(he))
            .sum::<Complex<f64>>()
    }

    /// `dt_max = 2/√max s(k)` over `n` × `n` samples of the Brillouin zone quadrant
    /// `k_a ∈ [0, π/Δx]` (n samples in 1-D).
    pub fn dt_max(&self, n: usize) -> f64 {
        let n = n.max(2);
        let kmax = PI / self.dx;
        let mut smax: f64 = 0.0;
        let ny = if self.geometry.dim() == 1 { 1 } else { n };
        for a in 0..n {
            for b in 0..ny {
                let kx = kmax * a as f64 / (n - 1) as f64;
                let ky = if ny == 1 {
                    0.0
                } else {
                    kmax * b as f64 / (n - 1) as f64
                };
                smax = smax.max(self.s([kx, ky]).re);
            }
        }
        2.0 / smax.sqrt()
    }

    /// The phase velocities at `ppw` particles per wavelength along direction `theta`
    /// (radians from the x axis; ignored in 1-D), leapfrog with time step `dt`.
    pub fn point(&self, ppw: f64, theta: f64, dt: f64) -> DispersionPoint {
        let kabs = 2.0 * PI / (ppw * self.dx);
        let k = if self.geometry.dim() == 1 {
            [kabs, 0.0]
        } else {
            [kabs * theta.cos(), kabs * theta.sin()]
        };
        let s = self.s(k).re.max(0.0);
        let arg = 0.5 * dt * s.sqrt();
        let omega = if arg <= 1.0 {
            2.0 / dt * arg.asin()
        } else {
            f64::NAN
        };
        DispersionPoint {
            ppw,
            semi_discrete: s.sqrt() / (kabs * self.c),
            leapfrog: omega / (kabs * self.c),
        }
    }
}
