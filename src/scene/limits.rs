//! Ranges of the scene's lengths and materials outside which the arithmetic of the
//! operators degenerates, with the reason for each.
//!
//! - Δx in [[`MIN_DX`], [`MAX_DX`]] m: the operator entries scale as 1/Δx and dt_max as
//!   Δx/c; far outside this range their squares (in the energy and the dt_max
//!   estimate) overflow or underflow double precision.
//! - |origin| ≤ [`MAX_ORIGIN_CELLS`] · Δx: beyond that, coordinates keep fewer than
//!   four significant digits of their spacing and neighbours become coincident.
//! - ε_r, μ_r in [[`MIN_MATERIAL`], [`MAX_MATERIAL`]]: the same overflow through
//!   c = 1/√(εμ).

use crate::error::{show_number, Error, Result};

/// Smallest Δx (m).
pub const MIN_DX: f64 = 1e-9;
/// Largest Δx (m).
pub const MAX_DX: f64 = 1e9;
/// Largest |origin| in cells.
pub const MAX_ORIGIN_CELLS: f64 = 1e12;
/// Smallest relative ε or μ.
pub const MIN_MATERIAL: f64 = 1e-6;
/// Largest relative ε or μ.
pub const MAX_MATERIAL: f64 = 1e9;

/// Checks `domain.dx`.
pub fn check_dx(dx: f64) -> Result<()> {
    if (MIN_DX..=MAX_DX).contains(&dx) {
        Ok(())
    } else {
        Err(Error::scene(
            "domain.dx",
            format!(
                "{} m is outside [{MIN_DX:e}, {MAX_DX:e}] m (the operators scale as 1/dx \
                 and their squares would leave double precision)",
                show_number(dx)
            ),
        ))
    }
}

/// Checks `domain.origin` against the spacing.
pub fn check_origin(origin: &[f64], dx: f64) -> Result<()> {
    for (a, o) in origin.iter().enumerate() {
        if o.abs() > MAX_ORIGIN_CELLS * dx {
            return Err(Error::scene(
                format!("domain.origin[{a}]"),
                format!(
                    "{} m is more than {MAX_ORIGIN_CELLS:e} cells of dx = {} m from 0: \
                     coordinates would lose their spacing in double precision",
                    show_number(*o),
                    show_number(dx)
                ),
            ));
        }
    }
    Ok(())
}

/// Checks `medium.eps_r` or `medium.mu_r`.
pub fn check_material(key: &str, v: f64) -> Result<()> {
    if (MIN_MATERIAL..=MAX_MATERIAL).contains(&v) {
        Ok(())
    } else {
        Err(Error::scene(
            key,
            format!(
                "{} is outside [{MIN_MATERIAL:e}, {MAX_MATERIAL:e}] (the speed of light \
                 1/√(εμ) and dt_max would leave double precision)",
                show_number(v)
            ),
        ))
    }
}
