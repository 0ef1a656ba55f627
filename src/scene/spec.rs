//! The scene schema. Every field is documented; all but the essentials have defaults.
//! Unknown keys are rejected (`deny_unknown_fields`), so a mistyped key is an error,
//! not a silently ignored setting.

use crate::maxwell::{Correction, CorrectionObjective, Pairing};
use crate::particles::{DualRule, Layout, Polarization, VolumeRule};
use crate::source::TimeProfile;
use serde::{Deserialize, Serialize};

/// A whole scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name; also the default output folder name.
    #[serde(default = "default_name")]
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Particles.
    pub domain: DomainSpec,
    /// Kernel and smoothing length.
    #[serde(default)]
    pub kernel: KernelSpec,
    /// Homogeneous medium.
    #[serde(default)]
    pub medium: MediumSpec,
    /// Time stepping.
    pub time: TimeSpec,
    /// Sources (`[[source]]` tables).
    #[serde(default, rename = "source")]
    pub sources: Vec<SourceSpec>,
    /// Initial field (`[initial]`), 1-D travelling Gaussian pulse.
    #[serde(default)]
    pub initial: Option<InitialSpec>,
    /// Point probes (`[[probe]]` tables).
    #[serde(default, rename = "probe")]
    pub probes: Vec<ProbeSpec>,
    /// Output cadences.
    #[serde(default)]
    pub output: OutputSpec,
    /// The exact solution the run is compared with, if any.
    #[serde(default)]
    pub reference: Option<ReferenceSpec>,
    /// Conditions on the faces of the domain box (`[boundary]`; default: cut box).
    #[serde(default)]
    pub boundary: super::BoundarySpec,
    /// Running DFTs (`[[dft]]` tables).
    #[serde(default, rename = "dft")]
    pub dfts: Vec<super::DftSpec>,
    /// Objects of other material (`[[object]]` tables; later ones override earlier
    /// ones), see [`super::ObjectSpec`].
    #[serde(default, rename = "object")]
    pub objects: Vec<super::ObjectSpec>,
}

fn default_name() -> String {
    "scene".into()
}

/// `[domain]`: where the particles are.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// `"1d"` (Ex, Hy along z), `"tmz"` (Ez, Hx, Hy), `"tez"` (Hz, Ex, Ey) or `"3d"` (all six).
    pub polarization: Polarization,
    /// Particle arrangement; default `staggered` in 1-D, `yee` in 2-D and 3-D.
    #[serde(default)]
    pub layout: Option<Layout>,
    /// Extent per axis (m); the lattice has `round(size/dx)` cells per axis.
    pub size: Vec<f64>,
    /// Lattice spacing Δx (m).
    pub dx: f64,
    /// Lower corner (m); default zeros.
    #[serde(default)]
    pub origin: Option<Vec<f64>>,
    /// Random displacement of every coordinate by up to `jitter · dx` (default 0).
    #[serde(default)]
    pub jitter: f64,
    /// Seed of the jitter (default 1).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// A graded lattice: the spacing along one axis changes smoothly (geometrically)
    /// by `ratio` from the lower face to the upper one (see
    /// [`crate::particles::Grading`]); applied before the jitter. Default: none.
    #[serde(default)]
    pub grading: Option<GradingSpec>,
    /// Rings of particles conforming to a circle, set into the Yee lattice (2-D,
    /// `layout = "yee"` only): `{ center = [x, y], radius = a, rings = n }` puts node
    /// rings (Ez in TMz, Hz in TEz) at radii a + kΔx, k = −n … n, one on the circle,
    /// and staggered rings (the other two components) at a + (k + ½)Δx, in place of
    /// the lattice within (n + ½)Δx resp. (n + 1)Δx of the circle (see
    /// [`crate::particles::BodyFitted`]). Ring particles take the `[[object]]`
    /// material at their position, the mean of the two sides on an interface.
    /// Default: none.
    #[serde(default)]
    pub body_fitted: Option<BodyFittedSpec>,
    /// Particle volumes: `"nominal"` (Δx^d, default), `"sph"`
    /// (`V_i = 1/Σ_j W(x_i − x_j, b_V)` over the particle's own set, after the jitter;
    /// see [`crate::operator::sph_volumes`]), `"voronoi"` (1-D cell lengths, see
    /// [`crate::particles::voronoi_volumes`]) or `"quadrature"` (1-D weights exact for
    /// degree 2p − 1, p = `kernel.correction_degree`, see
    /// [`crate::particles::quadrature_volumes`]), `"moments"` (any dimension: exact
    /// for linear functions over the box, see
    /// [`crate::particles::moment_fitted_volumes`]) or `"hats"` (the same fit to the
    /// coarse hat functions alone, which leaves lattice cells unchanged).
    #[serde(default)]
    pub volumes: VolumeRule,
    /// b_V/Δx of the `"sph"` volume estimate, with the scene's kernel (default 1).
    #[serde(default = "one")]
    pub volume_b: f64,
    /// Particles from files (CSV or `.npy`: `dim` coordinate columns, then an
    /// optional volume column; default volume Δx^d), relative to the scene file: one
    /// file for every component (`"p.csv"`, layout `same`), or a table per field set
    /// (`{ E = "e.csv", H = "h.csv" }`) or per component (`{ Ez = …, Hx = …, Hy = … }`);
    /// see [`super::ParticleFiles`]. `size` and `dx` still give the domain box and the
    /// nominal spacing.
    #[serde(default)]
    pub particles: Option<super::ParticleFiles>,
    /// The H set generated from the one file of `particles` (`"midpoints"`, 1-D:
    /// the midpoints of consecutive E particles, see [`crate::particles::DualRule`]),
    /// after the jitter and before the volumes of `volumes`. Default: none.
    #[serde(default)]
    pub dual: Option<DualRule>,
    /// Subpixel averaging of the `[[object]]` materials over each particle's cell
    /// (default true; false: the material at the particle position), see
    /// [`crate::materials::MaterialMap::sample`].
    #[serde(default = "yes")]
    pub subpixel: bool,
}

fn default_seed() -> u64 {
    1
}

/// `b` in `[kernel]`: a number (b/Δx) or `"auto"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SmoothingSpec {
    /// b/Δx.
    Ratio(f64),
    /// `"auto"`: see [`crate::scan::SmoothingLength::Auto`].
    Auto(AutoTag),
}

/// The literal `"auto"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AutoTag {
    /// `"auto"`.
    Auto,
}

impl<'de> Deserialize<'de> for SmoothingSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(super::smoothing_de::SmoothingVisitor)
    }
}

impl Default for SmoothingSpec {
    fn default() -> Self {
        SmoothingSpec::Auto(AutoTag::Auto)
    }
}

/// `[kernel]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KernelSpec {
    /// `"cubic"` (default) or `"gaussian"`.
    #[serde(default = "default_kernel")]
    pub name: String,
    /// Gaussian truncation radius in units of b (default 4).
    #[serde(default = "default_sigma")]
    pub sigma: f64,
    /// b/Δx or `"auto"` (default).
    #[serde(default)]
    pub b: SmoothingSpec,
    /// Relative drop threshold of assembled entries (default 0: keep all).
    #[serde(default)]
    pub drop_tolerance: f64,
    /// Row-wise correction of the derivatives: `"none"` (default) or `"linear"`
    /// (exact (8) and diagonal (9) on every row; see [`crate::maxwell::correct_curl`]).
    #[serde(default)]
    pub correction: Correction,
    /// Polynomial degree made exact in both directions by `correction = "global"`:
    /// 1 (default; conditions (8)–(9) on rows and columns), 2 or 3.
    #[serde(default = "default_correction_degree")]
    pub correction_degree: usize,
    /// What `correction = "global"` keeps the operator close to: `"sph"` (default; the
    /// SPH sums, weighted by the kernel) or `"compact"` (the smallest operator in a
    /// steep weight along the derivative's axis, Yee on a lattice); see
    /// [`crate::maxwell::CorrectionObjective`].
    #[serde(default)]
    pub correction_objective: CorrectionObjective,
    /// `"independent"` (default), `"skew"` (C_HE = −M_H⁻¹ C_EHᵀ M_E) or `"skew_mean"`
    /// (the skew-adjoint part of the pair); see [`crate::maxwell::Pairing`].
    #[serde(default)]
    pub pairing: Pairing,
}

fn default_kernel() -> String {
    "cubic".into()
}

fn default_sigma() -> f64 {
    4.0
}

fn default_correction_degree() -> usize {
    1
}

impl Default for KernelSpec {
    fn default() -> Self {
        KernelSpec {
            name: default_kernel(),
            sigma: default_sigma(),
            b: SmoothingSpec::default(),
            drop_tolerance: 0.0,
            correction: Correction::None,
            correction_degree: default_correction_degree(),
            correction_objective: CorrectionObjective::Sph,
            pairing: Pairing::Independent,
        }
    }
}

/// `[medium]`: relative permittivity and permeability (default vacuum).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MediumSpec {
    /// ε_r (default 1).
    #[serde(default = "one")]
    pub eps_r: f64,
    /// μ_r (default 1).
    #[serde(default = "one")]
    pub mu_r: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for MediumSpec {
    fn default() -> Self {
        MediumSpec {
            eps_r: 1.0,
            mu_r: 1.0,
        }
    }
}

/// `[time]`: exactly one of `steps` and `duration`; dt from `courant · dt_max` unless
/// `dt` is given.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Number of leapfrog steps.
    #[serde(default)]
    pub steps: Option<usize>,
    /// Simulated time (s); steps = round(duration / dt).
    #[serde(default)]
    pub duration: Option<f64>,
    /// Fraction of dt_max (default 0.99: every skew-adjoint pair is stable there by its
    /// exact spectrum, dt_max is certified from above, and the Yee-equivalent stencil's
    /// dispersion error falls towards Courant 1; README, "Stability and run time
    /// against error").
    #[serde(default = "default_courant")]
    pub courant: f64,
    /// Fixed time step (s); refused above dt_max unless `allow_unstable`.
    #[serde(default)]
    pub dt: Option<f64>,
    /// Accept a fixed dt above dt_max.
    #[serde(default)]
    pub allow_unstable: bool,
    /// Skip rows whose inputs are all still zero (default true; the fields are the
    /// same either way).
    #[serde(default = "yes")]
    pub active_set: bool,
    /// How the stepping kernel stores the operators: `"auto"` (default: stencil runs
    /// where they cut the matrix traffic, else CSR), `"csr"` (alias `"f64"`) or
    /// `"stencil"`; all give bitwise the same fields (see `sph-op bench`). The former
    /// `"f32"` and `"dictionary"` are refused with the reason (they stepped slower
    /// than the stencil storage, and f32 was lossy).
    #[serde(default)]
    pub operator_values: ValuePrecision,
}

/// Storage of the operators in the stepping kernel (`time.operator_values`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", try_from = "String")]
pub enum ValuePrecision {
    /// Stencil runs per operator where they cut its matrix bytes by a quarter, else
    /// CSR.
    #[default]
    Auto,
    /// CSR with 8-byte values (12 bytes per nonzero with the index).
    Csr,
    /// Runs of rows sharing one (relative offsets, values) stencil, stored once, and
    /// a CSR remainder (bitwise the same fields).
    Stencil,
}

impl TryFrom<String> for ValuePrecision {
    type Error = String;

    fn try_from(name: String) -> std::result::Result<Self, String> {
        match name.as_str() {
            "auto" => Ok(ValuePrecision::Auto),
            "csr" | "f64" => Ok(ValuePrecision::Csr),
            "stencil" => Ok(ValuePrecision::Stencil),
            "f32" | "dictionary" => Err(format!(
                "\"{name}\" was retired: it stepped 6-7x slower than the stencil storage \
                 (and f32 was not lossless); use \"auto\" (the default), \"stencil\" or \"csr\""
            )),
            other => Err(format!(
                "unknown storage \"{other}\": expected \"auto\", \"csr\" (or \"f64\") or \"stencil\""
            )),
        }
    }
}

fn default_courant() -> f64 {
    0.99
}

/// How a source acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceKind {
    /// The field at the nearest particle is imposed, `f = s(t)`, while the profile is
    /// active; the particle is released afterwards.
    Hard,
    /// A line (2-D), sheet (1-D) or point (3-D: a Hertzian dipole of current moment
    /// I(t) in A·m) current at the nearest particle: E gets `−(dt/ε)·I/V` (H
    /// components: a magnetic current, `−(dt/μ)·M/V`).
    Current,
    /// A prescribed field `A(r)·s(t − r/c)` over a disc/interval around `center`,
    /// imposed during the first `steps` steps (the paper's 2-D source).
    Region,
    /// A plane wave `A p s(t − k̂·(x − position)/c − t₀)` injected on the faces of
    /// `total_field_box` (total-field/scattered-field), travelling at `angle`
    /// (degrees from +x; in 1-D 0 = +z, 180 = −z); `component` is the reference
    /// component (Ex in 1-D, Ez in TMz, Hz in TEz) and `position` the phase origin.
    #[serde(rename = "plane_wave")]
    PlaneWave,
}

/// Spatial amplitude law of a region source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SpatialLaw {
    /// A(r) = amplitude.
    #[default]
    Uniform,
    /// A(r) = amplitude / max(r, radius_min) (paper's 2-D eq. 15, `10/‖x‖`).
    InverseR,
}

/// `[[source]]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceSpec {
    /// Driven component (`Ez`, `Hx`, ...).
    pub component: String,
    /// `hard`, `current`, `region` or `plane_wave`.
    #[serde(rename = "type")]
    pub kind: SourceKind,
    /// Position (m) of a hard or current source; the centre of a region source.
    pub position: Vec<f64>,
    /// Time profile s(t).
    pub profile: TimeProfile,
    /// Region: amplitude law (default uniform).
    #[serde(default)]
    pub law: SpatialLaw,
    /// Region and plane wave: amplitude factor (default 1).
    #[serde(default = "one")]
    pub amplitude: f64,
    /// Region: inner radius (m); default Δx. Inside it the inverse-r law is capped.
    #[serde(default)]
    pub radius_min: Option<f64>,
    /// Region: outer radius (m); default the whole domain.
    #[serde(default)]
    pub radius_max: Option<f64>,
    /// Region: delay the profile by r/c (an outgoing wave, default true).
    #[serde(default = "yes")]
    pub retarded: bool,
    /// Region: number of initial steps during which the field is imposed (default 2).
    #[serde(default = "two")]
    pub steps: usize,
    /// Plane wave: direction of travel in degrees from +x (default 0).
    #[serde(default)]
    pub angle: f64,
    /// Plane wave: the total-field region `[[min...], [max...]]` (m), strictly inside
    /// the domain and clear of the PML on each axis, or spanning the whole of an axis
    /// without PML.
    #[serde(default)]
    pub total_field_box: Option<Vec<Vec<f64>>>,
}

fn yes() -> bool {
    true
}

fn two() -> usize {
    2
}

/// `[initial]`: a 1-D Gaussian pulse `E = A exp(−((z − z0)/w)²)` travelling in
/// `direction` (±1), with the matching `H = ±E/η`; E is set at t = −dt/2 and H at
/// t = 0, so the staggering is exact.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Centre z0 (m) at t = 0.
    pub center: f64,
    /// Width w (m).
    pub width: f64,
    /// +1 (towards +z, default) or −1.
    #[serde(default = "plus")]
    pub direction: f64,
    /// A (V/m), default 1.
    #[serde(default = "one")]
    pub amplitude: f64,
}

fn plus() -> f64 {
    1.0
}

/// `[[probe]]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Column name in `probes.csv`; default `<component>@<position>`.
    #[serde(default)]
    pub name: Option<String>,
    /// Recorded component.
    pub component: String,
    /// Position (m).
    pub position: Vec<f64>,
    /// SPH interpolation `Σ_j f_j W(x − x_j) V_j` (eq. 3) instead of the nearest
    /// particle (default false).
    #[serde(default)]
    pub interpolate: bool,
}

/// `[output]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Snapshot every N steps (0 = never; default 0).
    #[serde(default)]
    pub snapshot_every: usize,
    /// Extra steps at which to write snapshots (the last step is always written).
    #[serde(default)]
    pub snapshot_steps: Vec<usize>,
    /// Components in snapshots (default: all of the polarization).
    #[serde(default)]
    pub components: Vec<String>,
    /// Discrete energy every N steps (0 = only what the summary needs; default 0).
    #[serde(default)]
    pub energy_every: usize,
    /// Probe sampling every N steps (default 1).
    #[serde(default)]
    pub probe_every: Option<usize>,
    /// Write snapshots (and their `coords_<C>.npy`) only on one plane (3-D) or line
    /// (2-D) instead of every particle.
    #[serde(default)]
    pub slice: Option<SliceSpec>,
    /// File formats of the snapshots (default `["npy"]`): `"npy"` writes
    /// `snapshots/<C>_<step>.npy` and `coords_<C>.npy`; `"vtk"` writes one VTK
    /// unstructured grid per particle set and snapshot (`snapshots/<set>_<step>.vtu`,
    /// the particles as vertex cells with one point array per component) and a
    /// ParaView time series `<set>.pvd` per set.
    #[serde(default = "default_formats")]
    pub format: Vec<String>,
}

/// The snapshot formats `output.format` accepts.
pub const SNAPSHOT_FORMATS: [&str; 2] = ["npy", "vtk"];

fn default_formats() -> Vec<String> {
    vec!["npy".into()]
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            snapshot_every: 0,
            snapshot_steps: Vec::new(),
            components: Vec::new(),
            energy_every: 0,
            probe_every: None,
            slice: None,
            format: default_formats(),
        }
    }
}

impl OutputSpec {
    /// Whether snapshots are written as `.npy` files.
    pub fn writes_npy(&self) -> bool {
        self.format.iter().any(|f| f == "npy")
    }

    /// Whether snapshots are written as VTK files with ParaView time series.
    pub fn writes_vtk(&self) -> bool {
        self.format.iter().any(|f| f == "vtk")
    }
}

/// `output.slice = { axis = "z", position = 0.5 }`: the particles of each snapshot
/// component whose coordinate along `axis` lies in `[position − Δx/2, position + Δx/2)`,
/// i.e. the one lattice layer of that component nearest to the plane (on a Yee lattice
/// the components of one slice sit up to Δx/2 apart, as their lattice does).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SliceSpec {
    /// `x`, `y` or `z` (the axes of the scene; `z` in 1-D).
    pub axis: String,
    /// Coordinate of the plane (m), inside the domain.
    pub position: f64,
}

/// `domain.grading = { axis = "x", ratio = 2.0 }`: a lattice graded along one axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradingSpec {
    /// `x`, `y` or `z` (the axes of the scene; `z` in 1-D).
    pub axis: String,
    /// Spacing at the upper face over the spacing at the lower face, in [1/8, 8].
    pub ratio: f64,
}

/// `domain.body_fitted = { center = [x, y], radius = a, rings = n, on_circle = "e" }`:
/// particle rings conforming to a circle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFittedSpec {
    /// Centre of the circle (m).
    pub center: Vec<f64>,
    /// Radius a of the circle (m), at least (rings + 2)·dx.
    pub radius: f64,
    /// Node rings n on either side of the one on the circle (default 2).
    #[serde(default = "default_rings")]
    pub rings: usize,
    /// Which field's particles lie on the circle: `"e"` or `"h"`. Default: the set of
    /// the lattice nodes (Ez in TMz: `"e"`; Hz in TEz: `"h"`). A PEC circle in TEz needs
    /// `"e"`, so that its tangential E is held at zero on the surface itself.
    #[serde(default)]
    pub on_circle: Option<FieldOnCircle>,
}

/// The field whose particles lie on a body-fitted circle (`domain.body_fitted.on_circle`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FieldOnCircle {
    /// The E components' sets get the node rings (one of them on the circle).
    E,
    /// The H components' sets get the node rings.
    H,
}

fn default_rings() -> usize {
    2
}

/// Which exact solution a scene is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// `E(z, t) = s(t − |z − z0|/c)` of the first (hard) source, before reflections.
    #[serde(rename = "hard_source_1d")]
    HardSource1d,
    /// The travelling pulse of `[initial]`, `E = A g(z − z0 − direction·c t)`.
    #[serde(rename = "pulse_1d")]
    Pulse1d,
    /// 2-D Green's function of the first (current) source: a line current (TMz, Ez)
    /// or a magnetic line current (TEz, Hz).
    LineCurrent,
    /// The formula of the first region source, `A(r) s(t − r/c)`, evaluated at the
    /// final time (what the paper calls the "theoretical" field; not an exact solution
    /// of Maxwell's equations).
    RegionFormula,
    /// The Mie series of the first `[[object]]` (a circle, dielectric or PEC) lit by
    /// the first (plane-wave) source, against the DFT at the first `[[dft]]`
    /// frequency, over the annulus r ∈ [a, a + λ0] and the inside r < a
    /// ([`crate::reference::MieCylinder`]).
    MieCylinder,
    /// The exact field of a Hertzian dipole (3-D): the first source, of type
    /// `current`, as a point current element along its component's axis — electric
    /// on an E component, magnetic on an H component
    /// ([`crate::reference::HertzianDipole`]). Compared on all of E by default.
    Dipole,
}

/// `[reference]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Which solution.
    pub kind: ReferenceKind,
    /// Compared component (default: Ex in 1-D, Ez in TMz and 3-D, Hz in TEz; `E` for
    /// a dipole), or `E` / `H` for the whole vector field: the error is then one rel.
    /// L2 over the particles of every E (H) component.
    #[serde(default)]
    pub component: Option<String>,
    /// Particles closer than this to the source are left out of the error (m,
    /// default 0).
    #[serde(default)]
    pub min_radius: f64,
    /// Particles farther than this are left out (m, default none).
    #[serde(default)]
    pub max_radius: Option<f64>,
}
