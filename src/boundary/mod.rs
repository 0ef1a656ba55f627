//! Conditions at the faces of the domain box, acting on assembled curl operators:
//! perfect electric and magnetic walls ([`hold_tangential_zero`]) and the
//! convolutional PML ([`build_cpml`], stepped by [`PmlStage`]).

mod cpml;
mod pml_stage;
mod walls;

pub use cpml::{build_cpml, CpmlReport, PmlProfile};
pub use pml_stage::{PmlStage, PmlTerm};
pub use walls::{hold_tangential_zero, tangential_to, wall_entries, WallFaces, WallReport};
