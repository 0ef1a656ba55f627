//! # sph-op
//!
//! A meshless time-domain solver for Maxwell's curl equations built on Smoothed
//! Particle Hydrodynamics (SPH) interpolation, after G. Ala, E. Francomano,
//! A. Tortorici, E. Toscano, F. Viola, *Properties determining parameters choice in
//! meshless solver for electromagnetic transients*, ICAR-CNR RT-ICAR-PA-06-08 (2006).
//!
//! The SPH gradient sums are assembled once as sparse matrices between the E
//! particles and the H particles; the consistency conditions (7)–(9) of the paper are
//! checked as row sums of those matrices to select the smoothing length b; the fields
//! are then advanced by leapfrog, two sparse matrix–vector products per step.
//!
//! ## Conventions (used everywhere)
//! - Kernel `W(x, b) = α_d K(|x|/b)` ([`kernel`]).
//! - Gradient operator from a source set S (columns) to a target set T (rows), axis a:
//!   `G_a[i, j] = V_j ∂W(x_i − x_j, b)/∂x_{i,a}` — the derivative with respect to the
//!   *target*, so `(G_a f)_i ≈ ∂f/∂x_a(x_i)` with no minus sign. The paper's (4) and
//!   (7)–(9) take the derivative with respect to the source x_j; in our convention
//!   (9) reads `Σ_j (x_j − x_i)_r ∂_a W(x_i − x_j) V_j = δ_ar`.
//! - Signs of the updates come from the PDEs (paper eqs. 11, 12), see [`maxwell`].
//! - The paper's 2-D "TE" case (Ez, Hx, Hy) is called TMz here, as in FDTD codes.
//!
//! ## Features
//! - `tools` (default): the studies ([`analysis`]), the benchmark helpers ([`perf`]),
//!   the figures ([`plot`], plotters) and the terminal progress bar (indicatif) — what
//!   the `sph-op` binary needs beyond the core. Without it (`--no-default-features`)
//!   the library keeps scenes, operators, stepping, runs and files.

#![warn(missing_docs)]

#[cfg(feature = "tools")]
pub mod analysis;
pub mod boundary;
pub mod error;
pub mod geometry;
pub mod io;
pub mod kernel;
pub mod materials;
pub mod maxwell;
pub mod memory;
pub mod metrics;
pub mod model;
#[cfg(test)]
mod module_order;
pub mod neighbours;
pub mod operator;
pub mod particles;
#[cfg(feature = "tools")]
pub mod perf;
#[cfg(feature = "tools")]
pub mod plot;
pub mod reference;
pub mod scan;
pub mod scene;
pub mod simulation;
pub mod source;
pub mod stepper;
pub mod store;
pub mod units;

pub use error::{show_number, Error, Result};
