//! Scenes: the TOML description of a run (SI units), its validation and the embedded
//! default.

mod body_fitted_checks;
mod boundary_checks;
mod boundary_spec;
mod budget;
mod default_scene;
mod dft_spec;
mod limits;
mod load;
mod object_spec;
mod particle_checks;
mod particle_files;
mod particle_files_de;
mod periodic_checks;
mod smoothing_de;
mod spec;
mod validate;

pub use body_fitted_checks::body_fitted;
pub use boundary_checks::pml_free_box;
pub use boundary_spec::{AxisFaces, BoundarySpec, FaceKind, PmlSpec};
pub use budget::{estimate, ParticleCounts, SceneEstimate};
pub use default_scene::DEFAULT_SCENE;
pub use dft_spec::DftSpec;
pub use limits::{check_dx, MAX_DX, MAX_MATERIAL, MIN_DX, MIN_MATERIAL};
pub use load::{load_scene, load_scene_with, parse_scene, parse_scene_with};
pub use object_spec::{object_shapes, owner_of, scene_warnings, ObjectSpec};
pub use particle_checks::COINCIDENT_FRACTION;
pub use particle_files::{matching_layout, read_particle_sets, FileAssignment, ParticleFiles};
pub use periodic_checks::check_periodic_particles;
pub use spec::{
    AutoTag, BodyFittedSpec, DomainSpec, InitialSpec, KernelSpec, MediumSpec, OutputSpec,
    ProbeSpec, ReferenceKind, ReferenceSpec, Scene, SliceSpec, SmoothingSpec, SourceKind,
    SourceSpec, SpatialLaw, TimeSpec, ValuePrecision,
};
pub use validate::{component_of, grading, slice_axis};
