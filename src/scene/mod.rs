//! Scenes: the TOML description of a run (SI units), its validation and the embedded
//! default.

mod default_scene;
mod load;
mod spec;
mod validate;

pub use default_scene::DEFAULT_SCENE;
pub use load::{load_scene, parse_scene};
pub use spec::{
    AutoTag, DomainSpec, InitialSpec, KernelSpec, MediumSpec, OutputSpec, ProbeSpec, ReferenceKind,
    ReferenceSpec, Scene, SmoothingSpec, SourceKind, SourceSpec, SpatialLaw, TimeSpec,
    ValuePrecision,
};
pub use validate::component_of;
