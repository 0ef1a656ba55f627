//! The memory estimate of a scene, checked before anything large is allocated.
//!
//! Particles per component come from the lattice (or the particle file), neighbours
//! per row from the kernel's support and b, nonzeros from the number of curl terms.
//! The bytes are those of the operators (12 B per nonzero), the stepping vectors and
//! the particles, times the measured peak-to-ideal ratio of assembly (≤ 1.6, README
//! Performance; 2.5 for the variants that build a second copy of an operator), or,
//! if larger, the operators plus the stepping storage built beside them after the
//! assembly ([`stepping_storage_bytes`]). The estimate is compared with
//! [`crate::memory::memory_limit`].

use super::Scene;
use crate::error::Result;
use crate::kernel::KernelKind;
use crate::maxwell::{Correction, Pairing};
use crate::memory::check_budget;

/// What a scene will allocate, roughly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneEstimate {
    /// Particles per component (or of the one set read from a file).
    pub particles_per_component: f64,
    /// Field unknowns.
    pub unknowns: f64,
    /// Expected neighbours per row and curl term.
    pub neighbours_per_row: f64,
    /// Nonzeros of C_EH + C_HE.
    pub nonzeros: f64,
    /// Bytes at the peak.
    pub bytes: f64,
}

/// Upper bound of what building the stepping storage of operators with `rows` rows
/// (both operators) and `nonzeros` nonzeros allocates beside their CSR arrays, for
/// the most demanding storage (stencil runs, `stepper::StencilOperator`; the f32
/// copy and the value dictionary need less):
/// - 4 B per row for the value-row starts, 4 B per row for the pieces (16 B each, at
///   most one run of ≥ 8 rows and one CSR piece per 8 rows);
/// - 9 B per nonzero for the stored values (8 B: every run row distinct at worst)
///   and offset patterns (1 B: one pattern per run of ≥ 8 rows);
/// - the build's maps of distinct value rows and patterns: 9 B per nonzero of key
///   copies and at most `rows / 8 + 16` entries of each map at 112 B (a 32 B slot,
///   buckets up to 2.3× the entries, old and new table while it grows), 28 B per row.
///
/// The CSR remainder is compacted in place (no second copy), and after the build the
/// CSR arrays covered by runs are freed.
pub fn stepping_storage_bytes(rows: f64, nonzeros: f64) -> f64 {
    36.0 * rows + 18.0 * nonzeros + 2.0 * 16.0 * 112.0
}

/// Volume of the unit ball in d = 1, 2, 3.
fn unit_ball(dim: usize) -> f64 {
    match dim {
        1 => 2.0,
        2 => std::f64::consts::PI,
        _ => 4.0 / 3.0 * std::f64::consts::PI,
    }
}

/// The estimate of `scene` with smoothing length `b_over_dx` and kernel `kernel`;
/// `file_particles` is the size of the set read from `domain.particles`, if any.
pub fn estimate(
    scene: &Scene,
    kernel: KernelKind,
    b_over_dx: f64,
    file_particles: Option<usize>,
) -> SceneEstimate {
    let dim = scene.dim();
    let dx = scene.domain.dx;
    let pol = scene.domain.polarization;
    let (ne, nh) = (pol.e_components().len(), pol.h_components().len());
    // Curl terms (gradient blocks) of both operators: 2 (1-D), 4 (2-D), 12 (3-D).
    let terms = (crate::maxwell::e_terms(pol).len() + crate::maxwell::h_terms(pol).len()) as f64;
    let lattice: f64 = scene.domain.size.iter().map(|s| s / dx + 1.0).product();
    let (per_component, density) = match file_particles {
        Some(n) => {
            let volume: f64 = scene.domain.size.iter().product();
            // Particles per Δx^d; a file may be denser than the nominal spacing.
            (n as f64, (n as f64 * dx.powi(dim as i32) / volume).max(1.0))
        }
        None => (lattice, 1.0),
    };
    let sets = if file_particles.is_some() {
        1.0
    } else {
        (ne + nh) as f64
    };
    let radius = kernel.kernel().support() * b_over_dx + 2.0 * scene.domain.jitter;
    let neighbours = (unit_ball(dim) * (radius + 0.5).powi(dim as i32) * density).max(1.0);
    let unknowns = per_component * (ne + nh) as f64;
    let nonzeros = terms * per_component * neighbours;
    let factor = if scene.kernel.correction != Correction::None
        || scene.kernel.pairing != Pairing::Independent
        || scene.kernel.drop_tolerance > 0.0
    {
        2.5
    } else {
        1.6
    };
    // 12 B per nonzero and 8 B per row pointer, at the assembly's peak or beside the
    // stepping storage as it is built, whichever is larger; fields, energy weights,
    // active-set flags and the Lanczos vectors (≈ 12 f64 per unknown); coordinates
    // and volumes (4 f64 per particle and set, twice while jitter or volumes are
    // computed).
    let csr = 12.0 * nonzeros + 8.0 * terms * per_component;
    let operators = (factor * csr).max(csr + stepping_storage_bytes(unknowns, nonzeros));
    let bytes = operators + 96.0 * unknowns + 64.0 * per_component * sets;
    SceneEstimate {
        particles_per_component: per_component,
        unknowns,
        neighbours_per_row: neighbours,
        nonzeros,
        bytes,
    }
}

impl SceneEstimate {
    /// Refuses when the estimate is above the memory limit; the error names the key
    /// to change (`kernel.b` when the rows are wide, else `domain.dx`).
    pub fn check(&self, from_file: bool) -> Result<()> {
        let key = if self.neighbours_per_row > 64.0 {
            "kernel.b"
        } else if from_file {
            "domain.particles"
        } else {
            "domain.dx"
        };
        let what = format!(
            "the operators of this scene ({:.3e} particles per component, about {:.0} \
             neighbours per row, {:.3e} nonzeros)",
            self.particles_per_component, self.neighbours_per_row, self.nonzeros
        );
        let change = match key {
            "kernel.b" => "kernel.b (or kernel.sigma)",
            "domain.particles" => "domain.particles",
            _ => "domain.dx or domain.size",
        };
        check_budget(self.bytes, &what, change, true).map_err(|e| match e {
            crate::Error::Scene { reason, .. } => crate::Error::scene(key, reason),
            other => other,
        })
    }
}
