//! The model: particles, kernel, smoothing length and the assembled curl operators —
//! what an operator file (`store`) saves and a run (`simulation`) steps, so it sits
//! below both.

use crate::boundary::{
    hold_tangential_zero, open_boundary_residuals, wall_entries, WallFaces, WallReport,
};
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::materials::MaterialMap;
use crate::maxwell::{
    assemble_curl, correct_curl, correct_curl_global, pair_operators, AssemblyReport,
    ComponentBlock, Correction, CorrectionObjective, CurlOperators, GlobalCorrectionReport, Medium,
    Pairing,
};
use crate::operator::sph_volumes_periodic;
use crate::particles::{
    jitter, moment_fitted_volumes, quadrature_volumes, voronoi_volumes, Arrangement, BodyFitted,
    VolumeRule, MOMENT_CELL_DX,
};
use crate::scan::SmoothingLength;
use crate::scene::{ObjectSpec, ParticleCounts, Scene, SmoothingSpec};
use crate::stepper::{stable_dt, RunLengthWeights, StabilityEstimate};
use std::time::Instant;

/// Everything that is built once per scene geometry: particles, operators (time step
/// 1, i.e. the continuous-time operators), their consistency and stability.
#[derive(Debug, Clone)]
pub struct Model {
    /// Particles.
    pub arrangement: Arrangement,
    /// Kernel.
    pub kernel: KernelKind,
    /// b/Δx.
    pub b_over_dx: f64,
    /// Medium.
    pub medium: Medium,
    /// Operators with dt folded in (`operators.dt`).
    pub operators: CurlOperators,
    /// Consistency of the assembled derivatives (absent for operators read from a
    /// file that did not store it).
    pub report: Option<AssemblyReport>,
    /// dt_max and how it was found.
    pub stability: StabilityEstimate,
    /// What the global correction did, when `kernel.correction = "global"`.
    pub global_correction: Option<GlobalCorrectionReport>,
    /// What the PEC and PMC faces hold at zero, if there are any.
    pub walls: Option<WallReport>,
    /// Wall time of assembly and stability analysis (s).
    pub build_seconds: f64,
    /// The sampled `[[object]]` materials, already folded into `operators` (absent for
    /// a scene without objects).
    pub materials: Option<MaterialMap>,
}

/// The `[[object]]` regions an assembly folds into its operators (see
/// [`Model::assemble_with_objects`]).
#[derive(Debug, Clone, Copy)]
pub struct ObjectOptions<'a> {
    /// The objects, in override order.
    pub objects: &'a [ObjectSpec],
    /// Subpixel averaging (`domain.subpixel`).
    pub subpixel: bool,
    /// The body-fitted rings (`domain.body_fitted`), whose particles are sampled at
    /// their positions ([`MaterialMap::sample_with_points`]).
    pub fitted: Option<BodyFitted>,
}

/// How the operator pair is built from the SPH sums.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatorOptions {
    /// Relative drop threshold of assembled entries.
    pub drop_tolerance: f64,
    /// Correction of the derivatives.
    pub correction: Correction,
    /// Polynomial degree made exact by [`Correction::Global`].
    pub correction_degree: usize,
    /// Objective of [`Correction::Global`].
    pub correction_objective: CorrectionObjective,
    /// How C_HE is related to C_EH (ignored by [`Correction::Global`], which is skew by
    /// construction).
    pub pairing: Pairing,
    /// PEC and PMC faces of the domain box, applied after the correction.
    pub walls: Option<WallFaces>,
}

impl Default for OperatorOptions {
    fn default() -> Self {
        OperatorOptions {
            drop_tolerance: 0.0,
            correction: Correction::None,
            correction_degree: 1,
            correction_objective: CorrectionObjective::Sph,
            pairing: Pairing::Independent,
            walls: None,
        }
    }
}

/// Energy weights `ε V` (E) and `μ V` (H) per vector entry.
pub fn weights(arr: &Arrangement, blocks: &[ComponentBlock], material: f64) -> Vec<f64> {
    let mut w = Vec::new();
    for b in blocks {
        w.extend(arr.sets[b.set].volumes().iter().map(|v| v * material));
    }
    w
}

/// [`weights`] as runs of equal values ([`RunLengthWeights`]), bitwise the same
/// entries, without the vector ever being formed.
pub fn run_weights(
    arr: &Arrangement,
    blocks: &[ComponentBlock],
    material: f64,
) -> RunLengthWeights {
    RunLengthWeights::from_runs(blocks.iter().flat_map(|b| {
        arr.sets[b.set]
            .volumes()
            .iter()
            .map(move |v| (1, v * material))
    }))
}

/// b/Δx of `scene` with `kernel`: `kernel.b` as given, or the automatic choice of
/// [`SmoothingLength::Auto`] (from the layout alone, no particles).
///
/// # Errors
/// `kernel.b` when the automatic choice finds no admissible b.
pub fn b_over_dx(scene: &Scene, kernel: KernelKind) -> Result<f64> {
    let choice = match scene.kernel.b {
        SmoothingSpec::Ratio(r) => SmoothingLength::Ratio(r),
        SmoothingSpec::Auto(_) => SmoothingLength::Auto,
    };
    choice
        .ratio(kernel, scene.layout(), scene.dim())
        .map_err(|e| Error::scene("kernel.b", e.to_string()))
}

impl Model {
    /// Builds the particles and operators of `scene`.
    pub fn build(scene: &Scene) -> Result<Model> {
        let t0 = Instant::now();
        let kernel = scene.kernel_kind()?;
        if scene.kernel.correction_objective != CorrectionObjective::Sph
            && scene.kernel.correction != Correction::Global
        {
            return Err(Error::scene(
                "kernel.correction_objective",
                format!(
                    "\"{}\" is an objective of the global correction; set kernel.correction = \"global\" (it is \"{}\")",
                    scene.kernel.correction_objective.name(),
                    scene.kernel.correction.name()
                ),
            ));
        }
        let layout = scene.layout();
        let dim = scene.dim();
        // b first: the memory estimate needs it, and it needs no particles.
        let b_over_dx = b_over_dx(scene, kernel)?;
        let mut arrangement = match &scene.domain.particles {
            Some(_) => {
                let arrangement = crate::scene::read_particle_sets(scene)?;
                let mut counts = ParticleCounts::of(&arrangement);
                if let Some(rule) = scene.domain.dual {
                    let periodic = arrangement.periodicity.is_periodic(0);
                    counts = counts.with_h_set(rule.count(arrangement.sets[0].len(), periodic));
                }
                crate::scene::estimate(scene, kernel, b_over_dx, Some(&counts)).check(true)?;
                arrangement
            }
            None => {
                crate::scene::estimate(scene, kernel, b_over_dx, None).check(false)?;
                Arrangement::periodic_lattice(
                    layout,
                    scene.domain.polarization,
                    &scene.cells(),
                    scene.domain.dx,
                    &scene.origin(),
                    &scene.periodic_axes(),
                )
                .map_err(|e| Error::scene("domain", e.to_string()))?
            }
        };
        let fitted = crate::scene::body_fitted(scene)?;
        if let Some(f) = &fitted {
            arrangement = f.apply(&arrangement);
        }
        if let Some(g) = crate::scene::grading(scene)? {
            for set in arrangement.sets.iter_mut() {
                *set = g.apply(set, scene.domain.dx);
            }
        }
        if scene.domain.jitter > 0.0 {
            for (k, set) in arrangement.sets.iter_mut().enumerate() {
                *set = jitter(
                    set,
                    scene.domain.jitter,
                    scene.domain.dx,
                    scene.domain.seed.wrapping_add(k as u64),
                );
                arrangement.periodicity.wrap_set(set);
            }
        }
        if let Some(rule) = scene.domain.dual {
            // From the one file's set, after its jitter: the midpoints of the particles
            // as they are stepped.
            let volume = scene.domain.dx.powi(dim as i32);
            let h = rule.generate(&arrangement.sets[0], arrangement.periodicity, volume);
            arrangement = arrangement.with_h_set(h);
        }
        if scene.domain.volumes == VolumeRule::Voronoi {
            if arrangement.periodicity.any() {
                return Err(Error::scene(
                    "domain.volumes",
                    "\"voronoi\" volumes are not implemented on a periodic axis; use \"nominal\" or \"sph\"",
                ));
            }
            if dim != 1 {
                return Err(Error::scene(
                    "domain.volumes",
                    "\"voronoi\" volumes are implemented in 1-D only; use \"nominal\" or \"sph\"",
                ));
            }
            for set in arrangement.sets.iter_mut() {
                if set.len() < 2 {
                    return Err(Error::scene(
                        "domain.volumes",
                        "\"voronoi\" volumes need at least two particles per set",
                    ));
                }
                *set = voronoi_volumes(set);
            }
        }
        if scene.domain.volumes == VolumeRule::Quadrature {
            if arrangement.periodicity.any() {
                return Err(Error::scene(
                    "domain.volumes",
                    "\"quadrature\" volumes are not implemented on a periodic axis; use \"nominal\" or \"sph\"",
                ));
            }
            for set in arrangement.sets.iter_mut() {
                *set = quadrature_volumes(set, scene.kernel.correction_degree)?;
            }
        }
        if let Some(first_moments) = scene.domain.volumes.moment_fit() {
            if arrangement.periodicity.any() {
                return Err(Error::scene(
                    "domain.volumes",
                    format!(
                        "\"{}\" volumes are not implemented on a periodic axis; use \"nominal\" or \"sph\"",
                        scene.domain.volumes.name()
                    ),
                ));
            }
            let lo = scene.origin();
            let hi: Vec<f64> = lo
                .iter()
                .zip(&scene.domain.size)
                .map(|(o, s)| o + s)
                .collect();
            for set in arrangement.sets.iter_mut() {
                *set = moment_fitted_volumes(
                    set,
                    &lo,
                    &hi,
                    scene.domain.dx,
                    MOMENT_CELL_DX * scene.domain.dx,
                    first_moments,
                )?;
            }
        }
        if scene.domain.volumes == VolumeRule::Sph {
            let k = kernel.kernel();
            let b_v = scene.domain.volume_b * scene.domain.dx;
            let periodicity = arrangement.periodicity;
            let radius = k.support() * b_v;
            if let Some((a, l)) = periodicity.shortest().filter(|&(_, l)| l < 2.0 * radius) {
                return Err(Error::scene(
                    "domain.volume_b",
                    format!(
                        "the volume kernel's support radius {radius} m is more than half \
                         the period {l} m of periodic axis {a} (domain.size[{a}]): the \
                         minimum image is ambiguous; reduce domain.volume_b"
                    ),
                ));
            }
            for set in arrangement.sets.iter_mut() {
                *set = sph_volumes_periodic(set, k.as_ref(), b_v, periodicity);
            }
        }
        if scene.domain.particles.is_some() {
            // Last, so that every rule above sees the sets in the order given and the
            // reordering changes nothing but the order (outputs come back in it).
            arrangement = arrangement.into_scanline_order();
        }
        let medium = Medium::relative(scene.medium.eps_r, scene.medium.mu_r);
        Self::assemble_with_objects(
            arrangement,
            kernel,
            b_over_dx,
            medium,
            OperatorOptions {
                drop_tolerance: scene.kernel.drop_tolerance,
                correction: scene.kernel.correction,
                correction_degree: scene.kernel.correction_degree,
                correction_objective: scene.kernel.correction_objective,
                pairing: scene.kernel.pairing,
                // Always given, so that the face rows' residuals are reported even
                // where no face is a wall.
                walls: {
                    let (lo, hi) = scene.bounds();
                    Some(WallFaces::new(&scene.boundary, dim, &lo, &hi))
                },
            },
            ObjectOptions {
                objects: &scene.objects,
                subpixel: scene.domain.subpixel,
                fitted,
            },
            t0,
        )
    }

    /// Assembles the operators of an arrangement and finds dt_max.
    pub fn assemble(
        arrangement: Arrangement,
        kernel: KernelKind,
        b_over_dx: f64,
        medium: Medium,
        drop_tolerance: f64,
        t0: Instant,
    ) -> Model {
        Self::assemble_with(
            arrangement,
            kernel,
            b_over_dx,
            medium,
            OperatorOptions {
                drop_tolerance,
                ..OperatorOptions::default()
            },
            t0,
        )
        .expect("plain SPH assembly fails only on a period below twice the support")
    }

    /// [`Model::assemble`] followed by the `correction` of the derivatives (row-wise,
    /// [`correct_curl`], or global, [`correct_curl_global`]) and the `pairing` of C_HE
    /// with C_EH ([`pair_operators`]), before dt_max is found. The consistency report
    /// describes the plain SPH sums; the global correction reports its own residuals.
    ///
    /// # Errors
    /// A period shorter than twice the support radius is refused (naming
    /// `domain.size[a]`). The global correction refuses particle sets on which its
    /// constraints cannot be met (a row with too few neighbours), naming the row.
    pub fn assemble_with(
        arrangement: Arrangement,
        kernel: KernelKind,
        b_over_dx: f64,
        medium: Medium,
        options: OperatorOptions,
        t0: Instant,
    ) -> Result<Model> {
        let none = ObjectOptions {
            objects: &[],
            subpixel: false,
            fitted: None,
        };
        Self::assemble_with_objects(arrangement, kernel, b_over_dx, medium, options, none, t0)
    }

    /// [`Model::assemble_with`] in a scene with `[[object]]` regions: after the
    /// correction and pairing, the objects are sampled on the particles
    /// ([`MaterialMap::sample`], with `medium` as the background) and folded into the
    /// operators and energy weights ([`MaterialMap::apply`]) before dt_max is found.
    /// Without objects this is [`Model::assemble_with`].
    ///
    /// # Errors
    /// As [`Model::assemble_with`].
    pub fn assemble_with_objects(
        arrangement: Arrangement,
        kernel: KernelKind,
        b_over_dx: f64,
        medium: Medium,
        options: OperatorOptions,
        objects: ObjectOptions<'_>,
        t0: Instant,
    ) -> Result<Model> {
        let k = kernel.kernel();
        let b = b_over_dx * arrangement.dx;
        arrangement.periodicity.check_support(k.support() * b)?;
        let (mut operators, report) =
            assemble_curl(&arrangement, k.as_ref(), b, medium, options.drop_tolerance);
        let ew = weights(&arrangement, &operators.e_blocks, medium.eps);
        let hw = weights(&arrangement, &operators.h_blocks, medium.mu);
        let mut global_correction = None;
        match options.correction {
            Correction::None => pair_operators(&mut operators, &ew, &hw, options.pairing),
            Correction::Linear => {
                correct_curl(&mut operators, &arrangement, medium.eps, medium.mu);
                pair_operators(&mut operators, &ew, &hw, options.pairing);
            }
            Correction::Global => {
                global_correction = Some(correct_curl_global(
                    &mut operators,
                    &arrangement,
                    k.as_ref(),
                    b,
                    medium.eps,
                    &ew,
                    &hw,
                    options.correction_degree,
                    options.correction_objective,
                )?);
            }
        }
        let walls = match &options.walls {
            Some(w) => {
                let (e_zero, h_zero) = wall_entries(&arrangement, &operators, w)?;
                let (eps, mu) = (medium.eps, medium.mu);
                let open =
                    open_boundary_residuals(&operators, &arrangement, k.support() * b, eps, mu);
                let mut report = hold_tangential_zero(&mut operators, &e_zero, &h_zero);
                report.boundary_residuals =
                    Some(open.with_walls(&operators, &arrangement, eps, mu, &e_zero, &h_zero));
                Some(report)
            }
            None => None,
        };
        let materials = if objects.objects.is_empty() {
            None
        } else {
            let (eps_bg, mu_bg) = (
                medium.eps / crate::units::EPS0,
                medium.mu / crate::units::MU0,
            );
            let on_a_ring = |p: [f64; 3]| objects.fitted.is_some_and(|f| f.on_a_ring(p));
            let map = MaterialMap::sample_with_points(
                objects.objects,
                eps_bg,
                mu_bg,
                &arrangement,
                &operators.e_blocks,
                &operators.h_blocks,
                objects.subpixel,
                &on_a_ring,
            );
            let (mut ew, mut hw) = (ew.clone(), hw.clone());
            map.apply(&mut operators, &mut ew, &mut hw, eps_bg, mu_bg);
            Some(map)
        };
        let (ew, hw) = match &materials {
            None => (ew, hw),
            Some(map) => material_weights(&arrangement, &operators, map),
        };
        let stability = stable_dt(&operators, &ew, &hw, Some(&arrangement));
        Ok(Model {
            arrangement,
            kernel,
            b_over_dx,
            medium,
            operators,
            report: Some(report),
            stability,
            global_correction,
            walls,
            build_seconds: t0.elapsed().as_secs_f64(),
            materials,
        })
    }

    /// Energy weights of E and H: `ε V`, `μ V` of the medium, or `ε0 ε_r,i V_i`,
    /// `μ0 μ_r,j V_j` of the sampled materials when the scene has objects.
    pub fn energy_weights(&self) -> (Vec<f64>, Vec<f64>) {
        match &self.materials {
            Some(map) => material_weights(&self.arrangement, &self.operators, map),
            None => (
                weights(&self.arrangement, &self.operators.e_blocks, self.medium.eps),
                weights(&self.arrangement, &self.operators.h_blocks, self.medium.mu),
            ),
        }
    }

    /// The largest stable time step (s).
    pub fn dt_max(&self) -> f64 {
        self.stability.dt_max
    }

    /// Smoothing length (m).
    pub fn b(&self) -> f64 {
        self.b_over_dx * self.arrangement.dx
    }
}

/// `ε0 ε_r,i V_i` and `μ0 μ_r,j V_j` per entry (the weights [`MaterialMap::apply`]
/// produces, computed without the background's rounding).
fn material_weights(
    arr: &Arrangement,
    ops: &CurlOperators,
    map: &MaterialMap,
) -> (Vec<f64>, Vec<f64>) {
    let mut ew = weights(arr, &ops.e_blocks, crate::units::EPS0);
    let mut hw = weights(arr, &ops.h_blocks, crate::units::MU0);
    ew.iter_mut().zip(&map.eps_r).for_each(|(w, e)| *w *= e);
    hw.iter_mut().zip(&map.mu_r).for_each(|(w, m)| *w *= m);
    (ew, hw)
}
