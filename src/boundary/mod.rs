//! Conditions at the faces of the domain box, acting on assembled curl operators:
//! perfect electric and magnetic walls ([`hold_tangential_zero`]) and the
//! convolutional PML ([`build_cpml`], stepped by [`PmlStage`]); the consistency
//! residuals of the rows at the faces before and after the walls
//! ([`BoundaryResiduals`]).

mod boundary_residuals;
mod cpml;
mod pml_stage;
mod walls;

pub use boundary_residuals::{
    open_boundary_residuals, open_boundary_residuals_of_rows, BoundaryResiduals, HeldRows,
    RowResiduals,
};
pub use cpml::{build_cpml, CpmlReport, PmlProfile};
pub use pml_stage::{PmlStage, PmlTerm};
pub use walls::{hold_tangential_zero, tangential_to, wall_entries, WallFaces, WallReport};
