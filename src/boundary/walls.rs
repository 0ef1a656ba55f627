//! Perfect electric (PEC) and magnetic (PMC) walls on faces of the domain box.
//!
//! A PEC face holds the tangential E components on the face at zero; a PMC face the
//! tangential H components. An entry "on the face" is a particle of a tangential
//! component within Δx/4 of the face plane. Holding entries at zero removes their rows
//! from the update and their columns from the other operator: with `W` the held
//! entries, `C_EH ← (I − P_W) C_EH` and `C_HE ← C_HE (I − P_W)`, which keeps
//! `M_E C_EH = −(M_H C_HE)ᵀ` (the restriction of a skew-adjoint pair to a subspace is
//! skew-adjoint), so the discrete energy stays conserved. On the Yee lattice, where
//! Ez (TMz) sits on the node faces, a PEC face is exactly the FDTD wall.

use crate::error::{Error, Result};
use crate::maxwell::{ComponentBlock, CurlOperators};
use crate::operator::SparseMatrix;
use crate::particles::{Arrangement, Component};
use crate::scene::{BoundarySpec, FaceKind};
use serde::Serialize;

/// What the walls hold at zero.
#[derive(Debug, Clone, Default, Serialize)]
pub struct WallReport {
    /// E entries held at zero (PEC faces).
    pub e_entries: usize,
    /// H entries held at zero (PMC faces).
    pub h_entries: usize,
    /// (8)/(9) on the rows at the faces before and after the walls (filled by the
    /// assembly of a scene; absent where the walls were applied on their own).
    pub boundary_residuals: Option<super::BoundaryResiduals>,
}

/// Whether component `c` is tangential to a face normal to `axis` in a `dim`-D scene
/// (axis 0 is z in 1-D; in 2-D, z components are out of plane and tangential to every
/// face; in 3-D a component is tangential to the faces not normal to it).
pub fn tangential_to(c: Component, dim: usize, axis: usize) -> bool {
    if dim == 1 {
        return true;
    }
    // A 2-D scene has no z face, so its z components are tangential to every face.
    c.axis() != axis
}

/// The E and H vector entries that PEC and PMC faces hold at zero.
///
/// # Errors
/// A PEC (PMC) face on which no tangential E (H) particle lies (the layout puts those
/// components half a cell inside): the wall cannot be imposed there; the error names
/// `boundary.<axis>`.
pub fn wall_entries(
    arr: &Arrangement,
    ops: &CurlOperators,
    walls: &WallFaces,
) -> Result<(Vec<usize>, Vec<usize>)> {
    let dim = arr.polarization.dim();
    let (lo, hi) = (&walls.lo, &walls.hi);
    let tol = 0.25 * arr.dx;
    let mut e = Vec::new();
    let mut h = Vec::new();
    for axis in 0..dim {
        for (side, kind) in walls.faces[axis].into_iter().enumerate() {
            let electric = match kind {
                FaceKind::Pec => true,
                FaceKind::Pmc => false,
                _ => continue,
            };
            let plane = if side == 0 { lo[axis] } else { hi[axis] };
            let blocks: &[ComponentBlock] = if electric {
                &ops.e_blocks
            } else {
                &ops.h_blocks
            };
            let out = if electric { &mut e } else { &mut h };
            let before = out.len();
            for b in blocks
                .iter()
                .filter(|b| tangential_to(b.component, dim, axis))
            {
                let set = &arr.sets[b.set];
                for i in 0..set.len() {
                    let x = set.position(i)[axis];
                    let outside = if side == 0 { x < plane } else { x > plane };
                    if outside || (x - plane).abs() <= tol {
                        out.push(b.offset + i);
                    }
                }
            }
            if out.len() == before {
                let axis_name = crate::maxwell::axis_name(dim, axis);
                return Err(Error::scene(
                    format!("boundary.{axis_name}"),
                    format!(
                        "no tangential {} particle lies on the {} face at {} = {} m with this \
                         layout, so a {} wall cannot be held there; use the other wall \
                         type or a layout with those components on the face",
                        if electric { "E" } else { "H" },
                        if side == 0 { "low" } else { "high" },
                        axis_name,
                        plane,
                        kind.name()
                    ),
                ));
            }
        }
    }
    e.sort_unstable();
    e.dedup();
    h.sort_unstable();
    h.dedup();
    Ok((e, h))
}

/// Zeroes the rows of `m` listed in `rows` (sorted).
fn zero_rows(m: &mut SparseMatrix, rows: &[usize]) {
    for &r in rows {
        if let Some(mut row) = m.outer_view_mut(r) {
            row.iter_mut().for_each(|(_, v)| *v = 0.0);
        }
    }
}

/// Zeroes the columns of `m` listed in `cols` (no pass over `m` when there are none).
fn zero_cols(m: &mut SparseMatrix, cols: &[usize]) {
    if cols.is_empty() {
        return;
    }
    let mut mask = vec![false; m.cols()];
    cols.iter().for_each(|&j| mask[j] = true);
    for mut row in m.outer_iterator_mut() {
        for (j, v) in row.iter_mut() {
            if mask[j] {
                *v = 0.0;
            }
        }
    }
}

/// Holds E entries `e_zero` and H entries `h_zero` at zero (see the module docs).
pub fn hold_tangential_zero(
    ops: &mut CurlOperators,
    e_zero: &[usize],
    h_zero: &[usize],
) -> WallReport {
    zero_rows(&mut ops.c_eh, e_zero);
    zero_cols(&mut ops.c_he, e_zero);
    zero_rows(&mut ops.c_he, h_zero);
    zero_cols(&mut ops.c_eh, h_zero);
    WallReport {
        e_entries: e_zero.len(),
        h_entries: h_zero.len(),
        boundary_residuals: None,
    }
}

/// The faces and box of a scene, as the operator builder needs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallFaces {
    /// `[low, high]` per axis (unused axes `none`).
    pub faces: [[FaceKind; 2]; 3],
    /// Lower corner of the domain box.
    pub lo: [f64; 3],
    /// Upper corner.
    pub hi: [f64; 3],
}

impl WallFaces {
    /// The faces of `spec` for a `dim`-D box `[lo, hi]`.
    pub fn new(spec: &BoundarySpec, dim: usize, lo: &[f64], hi: &[f64]) -> Self {
        let mut w = WallFaces {
            faces: [[FaceKind::None; 2]; 3],
            lo: [0.0; 3],
            hi: [0.0; 3],
        };
        for a in 0..dim {
            w.faces[a] = spec.faces(dim, a);
            w.lo[a] = lo[a];
            w.hi[a] = hi[a];
        }
        w
    }

    /// Whether any face is a PEC or PMC wall.
    pub fn any(&self) -> bool {
        self.faces
            .iter()
            .flatten()
            .any(|k| matches!(k, FaceKind::Pec | FaceKind::Pmc))
    }
}
