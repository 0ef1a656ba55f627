//! The benchmark cases: lattice scenes of given size and kernel width, assembled and
//! stepped with random fields.

use super::{
    peak_rss_bytes, reset_peak_rss, step_throughput, streamed_lattice_stepper, traffic_bytes_of,
    Throughput,
};
use crate::error::Result;
use crate::kernel::KernelKind;
use crate::maxwell::{
    assemble_curl, correct_curl_global, CorrectionObjective, CurlOperators, Medium,
};
use crate::particles::{
    jitter, morton_order, Arrangement, LatticeArrangement, Layout, Polarization,
};
use crate::scan::SmoothingLength;
use crate::simulation::weights;
use crate::stepper::{OperatorStorage, Stepper};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use serde::Serialize;
use std::time::Instant;

/// One benchmark case.
#[derive(Debug, Clone, Serialize)]
pub struct Case {
    /// Name, e.g. `tmz-1000-nearest`.
    pub name: String,
    /// Components.
    pub polarization: Polarization,
    /// Cells per axis.
    pub cells: Vec<usize>,
    /// Kernel.
    pub kernel: KernelKind,
    /// b/Δx (resolved).
    pub b_over_dx: f64,
    /// `nearest` (Yee-equivalent, first (9) root) or `wide`.
    pub width: String,
    /// Operator storage in the stepping kernel: `csr` or `stencil`;
    /// `stencil-unfused` is the stencil storage stepped in two passes
    /// (the fused step off, see [`Stepper::set_fused`]).
    pub storage: String,
    /// Particle jitter as a fraction of Δx (0: the lattice); a jittered case gets the
    /// global correction of degree 1 (`kernel.correction = "global"`).
    pub jitter: f64,
    /// Particle order: `generated` (the generator's), `shuffled` (every set in a fixed
    /// random order, stepped so), `file` (shuffled, then put in scanline order as the
    /// sets of a `domain.particles` scene are, [`Arrangement::into_scanline_order`]) or
    /// `morton` (shuffled, then in Z-order, [`morton_order`] at Δx/2); the reordering
    /// is timed with the assembly.
    pub order: String,
}

impl Case {
    /// The stepper's storage mode for [`Case::storage`].
    pub fn storage_mode(&self) -> OperatorStorage {
        match self.storage.as_str() {
            "stencil" | "stencil-unfused" => OperatorStorage::Stencil,
            _ => OperatorStorage::Csr,
        }
    }

    /// Whether the case takes the fused step where it applies (all but
    /// `stencil-unfused`).
    pub fn fused(&self) -> bool {
        self.storage != "stencil-unfused"
    }

    /// Whether the case steps plain CSR (the scipy and MEEP comparisons run on those).
    pub fn is_csr(&self) -> bool {
        self.storage == "csr"
    }
}

/// Result of one case.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// Particles.
    pub particles: usize,
    /// Unknowns.
    pub unknowns: usize,
    /// Nonzeros of both operators.
    pub nnz: usize,
    /// Traffic model bytes per step.
    pub bytes_per_step: f64,
    /// Neighbour pairs assembled.
    pub pairs: usize,
    /// Assembly wall time (s): search, fill, curl blocks.
    pub assembly_s: f64,
    /// Pairs per second of the assembly.
    pub pairs_per_s: f64,
    /// Stepping speed.
    pub throughput: Throughput,
    /// Peak resident memory of the process (bytes), when run alone in a process:
    /// the whole case, assembly included.
    pub peak_rss: Option<u64>,
    /// Peak resident memory of the stepping phase (bytes): from the end of the build
    /// (operators assembled, stepping storage chosen, CSR dropped where stencil
    /// storage holds the rows) through the timed steps, where the platform lets the
    /// peak be reset.
    pub stepping_peak_rss: Option<u64>,
    /// Bytes the stepper's operator storage holds (both operators, see
    /// [`Stepper::operator_bytes_held`]).
    pub operator_bytes_held: u64,
    /// Ideal bytes: operators (12 B/nnz + 8 B per row pointer), E and H, particles.
    pub ideal_bytes: u64,
}

/// The standard cases; `quick` keeps the small ones.
pub fn standard_cases(quick: bool) -> Result<Vec<Case>> {
    let mut out = Vec::new();
    let nearest = |kernel: KernelKind, layout: Layout, dim: usize| {
        SmoothingLength::Auto.ratio(kernel, layout, dim)
    };
    let cubic = KernelKind::Cubic;
    let n1 = if quick { 100_000 } else { 1_000_000 };
    out.push(Case {
        name: format!("1d-{n1}-nearest"),
        polarization: Polarization::OneD,
        cells: vec![n1],
        kernel: cubic,
        b_over_dx: nearest(cubic, Layout::Staggered, 1)?,
        width: "nearest".into(),
        storage: "csr".into(),
        jitter: 0.0,
        order: "generated".into(),
    });
    out.push(Case {
        name: format!("1d-{n1}-wide"),
        polarization: Polarization::OneD,
        cells: vec![n1],
        kernel: cubic,
        b_over_dx: 1.0,
        width: "wide".into(),
        storage: "csr".into(),
        jitter: 0.0,
        order: "generated".into(),
    });
    let sizes: &[usize] = if quick {
        &[200, 400]
    } else {
        &[400, 1000, 2000]
    };
    for &n in sizes {
        out.push(Case {
            name: format!("tmz-{n}-nearest"),
            polarization: Polarization::TMz,
            cells: vec![n, n],
            kernel: cubic,
            b_over_dx: nearest(cubic, Layout::Yee, 2)?,
            width: "nearest".into(),
            storage: "csr".into(),
            jitter: 0.0,
            order: "generated".into(),
        });
        out.push(Case {
            name: format!("tmz-{n}-wide"),
            polarization: Polarization::TMz,
            cells: vec![n, n],
            kernel: cubic,
            // Second root of the (9) residual on the Yee layout (see `sph-op scan`).
            b_over_dx: 0.902892,
            width: "wide".into(),
            storage: "csr".into(),
            jitter: 0.0,
            order: "generated".into(),
        });
    }
    // 3-D Yee cubes (six components), nearest neighbours: the 200³ (48 M unknowns)
    // case is the scale target of the 3-D solver.
    let cubes: &[usize] = if quick { &[40] } else { &[100, 200] };
    for &n in cubes {
        out.push(Case {
            name: format!("3d-{n}-nearest"),
            polarization: Polarization::ThreeD,
            cells: vec![n, n, n],
            kernel: cubic,
            b_over_dx: nearest(cubic, Layout::Yee, 3)?,
            width: "nearest".into(),
            storage: "csr".into(),
            jitter: 0.0,
            order: "generated".into(),
        });
    }
    // A 20 %-jittered Yee set with the global correction (cubic, b = 0.8 Δx, the
    // irregular validation scene's operator), on the first 2-D size.
    let n = sizes[0];
    out.push(Case {
        name: format!("tmz-{n}-jitter20-global"),
        polarization: Polarization::TMz,
        cells: vec![n, n],
        kernel: cubic,
        b_over_dx: 0.8,
        width: "global".into(),
        storage: "csr".into(),
        jitter: 0.2,
        order: "generated".into(),
    });
    // Stencil storage on every case; its unfused A/B on the nearest-neighbour 2-D and
    // 3-D cases up to 4 M cells (not the 200³ cube, whose assembly alone takes
    // minutes).
    let variants: Vec<Case> = out
        .iter()
        .flat_map(|c| {
            let mut v = vec![Case {
                name: format!("{}-stencil", c.name),
                storage: "stencil".into(),
                ..c.clone()
            }];
            let cells: usize = c.cells.iter().product();
            if c.cells.len() >= 2 && c.width == "nearest" && cells <= 4_000_000 {
                v.push(Case {
                    name: format!("{}-stencil-unfused", c.name),
                    storage: "stencil-unfused".into(),
                    ..c.clone()
                });
            }
            v
        })
        .collect();
    out.extend(variants);
    // A particle file in a random order, stepped as given, as a `domain.particles`
    // scene steps it, and in Z-order: the lattice on the second 2-D size (1000², the
    // headline grid; stencil storage where runs form) and the jittered set above.
    let jittered = out
        .iter()
        .find(|c| c.jitter > 0.0)
        .expect("the jittered case")
        .clone();
    let n = sizes[1];
    let lattice = out
        .iter()
        .find(|c| c.name == format!("tmz-{n}-nearest"))
        .expect("the lattice case")
        .clone();
    for order in ["shuffled", "file", "morton"] {
        out.push(Case {
            name: format!("{}-{order}", lattice.name),
            storage: if order == "shuffled" {
                "csr"
            } else {
                "stencil"
            }
            .into(),
            order: order.into(),
            ..lattice.clone()
        });
        out.push(Case {
            name: format!("{}-{order}", jittered.name),
            order: order.into(),
            ..jittered.clone()
        });
    }
    Ok(out)
}

/// A time step below dt_max without the Lanczos estimate:
/// `ρ(C_HE C_EH) ≤ ‖C_HE‖_∞ ‖C_EH‖_∞` gives `dt_max ≥ 2 dt / √(‖C_HE‖_∞‖C_EH‖_∞)`.
pub fn safe_dt(ops: &CurlOperators) -> f64 {
    let inf = |m: &crate::operator::SparseMatrix| {
        m.outer_iterator()
            .map(|r| r.data().iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    2.0 * ops.dt / (inf(&ops.c_eh) * inf(&ops.c_he)).sqrt()
}

/// Assembles and times one case. `seconds` is the target duration of one timed
/// repeat.
pub fn run_case(case: &Case, seconds: f64, repeats: usize) -> Result<CaseResult> {
    let layout = if case.polarization == Polarization::OneD {
        Layout::Staggered
    } else {
        Layout::Yee
    };
    let generated = case.order == "generated";
    let built =
        if generated && case.jitter == 0.0 && case.storage_mode() == OperatorStorage::Stencil {
            build_streamed(case, layout)?
        } else {
            build_stored(case, layout)?
        };
    let Built {
        mut st,
        particles,
        pairs,
        assembly_s,
        ideal,
    } = built;
    st.set_fused(case.fused());
    let nnz = st.nnz();
    let unknowns = st.e().len() + st.h().len();
    let held = st.operator_bytes_held();
    let bytes = traffic_bytes_of(&st.operator_shapes()) - st.value_bytes_saved();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    st.e_mut()
        .iter_mut()
        .for_each(|v| *v = rng.random_range(-1.0..1.0));
    st.h_mut()
        .iter_mut()
        .for_each(|v| *v = rng.random_range(-1.0..1.0) * 2.6e-3);
    // Rough cost at 8 GB/s decides the steps per repeat.
    let steps = ((seconds * 8e9 / bytes) as usize).clamp(3, 2000);
    let build_peak = peak_rss_bytes();
    let reset = reset_peak_rss();
    let throughput = step_throughput(&mut st, steps, repeats)?;
    let stepping_peak = if reset { peak_rss_bytes() } else { None };
    // The whole-case peak: the larger of the build's and the stepping's.
    let peak_rss = match (build_peak, stepping_peak) {
        (Some(b), Some(s)) => Some(b.max(s)),
        (b, None) if !reset => peak_rss_bytes().or(b),
        (b, _) => b,
    };
    Ok(CaseResult {
        case: case.clone(),
        particles,
        unknowns,
        nnz,
        bytes_per_step: bytes,
        pairs,
        assembly_s,
        pairs_per_s: pairs as f64 / assembly_s,
        throughput,
        peak_rss,
        stepping_peak_rss: stepping_peak,
        operator_bytes_held: (held.0 + held.1) as u64,
        ideal_bytes: ideal,
    })
}

/// A case's stepper, built and ready (fields zero), with what the build did.
struct Built {
    st: Stepper,
    particles: usize,
    pairs: usize,
    assembly_s: f64,
    ideal: u64,
}

/// Ideal bytes: operators (12 B/nnz + 8 B per row pointer), E and H, and the
/// particles' coordinates and volumes (`8 (dim + 1)` B each).
fn ideal_bytes(nnz: usize, unknowns: usize, particles: usize, dim: usize) -> u64 {
    (12 * nnz + 8 * (unknowns + 2) + 8 * unknowns + 8 * (dim + 1) * particles) as u64
}

/// The stored path: the arrangement with its coordinates, the CSR matrices (with
/// the global correction on a jittered set), then the stepper in the case's
/// storage.
fn build_stored(case: &Case, layout: Layout) -> Result<Built> {
    let dim = case.polarization.dim();
    let mut arr =
        Arrangement::lattice(layout, case.polarization, &case.cells, 1.0, &vec![0.0; dim])?;
    for (n, set) in arr.sets.iter_mut().enumerate() {
        *set = jitter(set, case.jitter, 1.0, 7 + n as u64);
    }
    if case.order != "generated" {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for set in arr.sets.iter_mut() {
            let mut order: Vec<usize> = (0..set.len()).collect();
            order.shuffle(&mut rng);
            *set = set.permuted(&order);
        }
    }
    let medium = Medium::vacuum();
    let kernel = case.kernel.kernel();
    let t0 = Instant::now();
    match case.order.as_str() {
        "file" => arr = arr.into_scanline_order(),
        "morton" => {
            for set in arr.sets.iter_mut() {
                let points: Vec<[f64; 3]> = (0..set.len()).map(|i| set.position(i)).collect();
                *set = set.permuted(&morton_order(&points, dim, 0.5));
            }
        }
        _ => {}
    }
    let (mut ops, report) = assemble_curl(&arr, kernel.as_ref(), case.b_over_dx, medium, 0.0);
    let ew = weights(&arr, &ops.e_blocks, medium.eps);
    let hw = weights(&arr, &ops.h_blocks, medium.mu);
    if case.jitter > 0.0 {
        correct_curl_global(
            &mut ops,
            &arr,
            kernel.as_ref(),
            case.b_over_dx,
            medium.eps,
            &ew,
            &hw,
            1,
            CorrectionObjective::Sph,
        )?;
    }
    let assembly_s = t0.elapsed().as_secs_f64();
    let dt = 0.9 * safe_dt(&ops);
    ops.set_dt(dt);
    let ideal = ideal_bytes(
        ops.nnz(),
        ops.e_len() + ops.h_len(),
        arr.particle_count(),
        dim,
    );
    // The stepper needs no particle positions: the arrangement goes before it is
    // built, so the stepping phase's peak is the stepper's own.
    let particles = arr.particle_count();
    drop(arr);
    let mut st = Stepper::new(ops, ew, hw);
    st.set_operator_storage(case.storage_mode());
    Ok(Built {
        st,
        particles,
        pairs: report.stats.pairs,
        assembly_s,
        ideal,
    })
}

/// The streamed path for a lattice in stencil storage
/// ([`streamed_lattice_stepper`]): bitwise the operators, time step and fields of
/// [`build_stored`], without coordinates or CSR matrices.
fn build_streamed(case: &Case, layout: Layout) -> Result<Built> {
    let dim = case.polarization.dim();
    let none = vec![false; dim];
    let lattice = LatticeArrangement::new(
        layout,
        case.polarization,
        &case.cells,
        1.0,
        &vec![0.0; dim],
        &none,
    )?;
    let t0 = Instant::now();
    let (st, report) = streamed_lattice_stepper(
        &lattice,
        case.kernel.kernel().as_ref(),
        case.b_over_dx,
        Medium::vacuum(),
        0.9,
    )?;
    let assembly_s = t0.elapsed().as_secs_f64();
    let particles = lattice.particle_count();
    Ok(Built {
        ideal: ideal_bytes(st.nnz(), st.e().len() + st.h().len(), particles, dim),
        st,
        particles,
        pairs: report.stats.pairs,
        assembly_s,
    })
}
