//! The memory estimate of a scene, checked before anything large is allocated.
//!
//! Particles per component come from the lattice (or the particle files and a
//! generated dual, [`ParticleCounts`]), neighbours per row from the kernel's support,
//! b and the density of the differentiated component's set, nonzeros from the curl
//! terms and the rows of their components.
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
use crate::particles::{interior_term_entries, Arrangement, Component};

/// The real sizes of particle sets read from files, known before the operators are
/// allocated.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleCounts {
    /// Particles of every component's set.
    pub components: Vec<(Component, usize)>,
    /// Particles of every distinct set.
    pub sets: Vec<usize>,
}

impl ParticleCounts {
    /// The sizes of `arrangement`'s sets.
    pub fn of(arrangement: &Arrangement) -> Self {
        ParticleCounts {
            components: arrangement
                .component_set
                .iter()
                .map(|&(c, s)| (c, arrangement.sets[s].len()))
                .collect(),
            sets: arrangement.sets.iter().map(|s| s.len()).collect(),
        }
    }

    /// The sizes once every H component is on a new set of `n` particles (a generated
    /// dual; see [`Arrangement::with_h_set`]). The sets left without a component are
    /// still counted: they are held while the dual is generated.
    pub fn with_h_set(mut self, n: usize) -> Self {
        for (c, k) in self.components.iter_mut() {
            if !c.is_electric() {
                *k = n;
            }
        }
        self.sets.push(n);
        self
    }

    fn of_component(&self, c: Component) -> f64 {
        self.components
            .iter()
            .find(|(k, _)| *k == c)
            .map_or(0.0, |&(_, n)| n as f64)
    }
}

/// What a scene will allocate, roughly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneEstimate {
    /// Particles per component (of the largest set, with particle files).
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
/// the more demanding storage (stencil runs, `stepper::StencilOperator`; plain CSR
/// needs less):
/// - 4 B per row for the value-row starts, 10 B per row for the pieces (20 B each: a
///   run of L ≥ 8 rows is at most L/8 uniform pieces and L/8 + 1 ≤ 2L/8 mixed ones,
///   and there is at most one CSR piece per run, so at most half a piece per row);
/// - 9 B per nonzero for the stored values (8 B: every run row distinct at worst)
///   and offset patterns (1 B: one pattern per run of ≥ 8 rows);
/// - the build's maps of distinct value rows and patterns: 9 B per nonzero of key
///   copies and at most `rows / 8 + 16` entries of each map at 112 B (a 32 B slot,
///   buckets up to 2.3× the entries, old and new table while it grows), 28 B per row.
///
/// The CSR remainder is compacted in place (no second copy), and after the build the
/// CSR arrays covered by runs are freed.
pub fn stepping_storage_bytes(rows: f64, nonzeros: f64) -> f64 {
    42.0 * rows + 18.0 * nonzeros + 2.0 * 16.0 * 112.0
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
/// `file_particles` are the sizes of the sets read from `domain.particles` (and a
/// generated dual), if any.
///
/// Every curl term `∂_a source → target` has a row per `target` particle and, per
/// row, the `source` particles within the support: on a generated lattice that no
/// jitter, grading or body fitting moves, exactly the entries of an interior row
/// ([`interior_term_entries`]); otherwise `unit_ball · (R/Δx + ½)^d · density`, R the
/// support radius widened by the jitter, density the `source` set's particles per
/// Δx^d (at least 1: a file may be denser than the nominal spacing).
pub fn estimate(
    scene: &Scene,
    kernel: KernelKind,
    b_over_dx: f64,
    file_particles: Option<&ParticleCounts>,
) -> SceneEstimate {
    let dim = scene.dim();
    let dx = scene.domain.dx;
    let pol = scene.domain.polarization;
    let lattice: f64 = scene.domain.size.iter().map(|s| s / dx + 1.0).product();
    let volume: f64 = scene.domain.size.iter().product();
    let count = |c: Component| file_particles.map_or(lattice, |f| f.of_component(c));
    let density = |c: Component| match file_particles {
        Some(_) => (count(c) * dx.powi(dim as i32) / volume).max(1.0),
        None => 1.0,
    };
    let radius = kernel.kernel().support() * b_over_dx + 2.0 * scene.domain.jitter;
    let ball = unit_ball(dim) * (radius + 0.5).powi(dim as i32);
    // A generated lattice that nothing moves has its interior rows counted exactly.
    let plain_lattice = file_particles.is_none()
        && scene.domain.jitter == 0.0
        && scene.domain.grading.is_none()
        && scene.domain.body_fitted.is_none();
    let layout = scene.layout();
    let entries_of = |t: &crate::maxwell::CurlTerm| {
        if plain_lattice {
            interior_term_entries(layout, dim, t.target, t.source, t.axis, radius).max(1) as f64
        } else {
            (ball * density(t.source)).max(1.0)
        }
    };
    let terms = crate::maxwell::e_terms(pol)
        .iter()
        .chain(crate::maxwell::h_terms(pol));
    // Rows of all gradient blocks, and their nonzeros.
    let (mut rows, mut nonzeros, mut neighbours) = (0.0, 0.0, 0.0f64);
    for t in terms {
        rows += count(t.target);
        let entries = entries_of(t);
        nonzeros += count(t.target) * entries;
        neighbours = neighbours.max(entries);
    }
    let components = pol.components();
    let unknowns: f64 = components.iter().map(|&c| count(c)).sum();
    let per_component = components.iter().map(|&c| count(c)).fold(0.0, f64::max);
    let set_particles = match file_particles {
        Some(f) => f.sets.iter().map(|&n| n as f64).sum(),
        None => lattice * components.len() as f64,
    };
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
    // computed); for sets from files, the order they were given in (one index per
    // particle, `Arrangement::into_scanline_order`).
    let csr = 12.0 * nonzeros + 8.0 * rows;
    let operators = (factor * csr).max(csr + stepping_storage_bytes(unknowns, nonzeros));
    let given_order = if file_particles.is_some() { 8.0 } else { 0.0 };
    let bytes = operators + 96.0 * unknowns + (64.0 + given_order) * set_particles;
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
