//! Physical constants (SI). One place for all of them.

/// Speed of light in vacuum c0 (m/s), exact.
pub const C0: f64 = 299_792_458.0;

/// Vacuum permeability μ0 (H/m), CODATA 2018 value 1.25663706212e-6.
pub const MU0: f64 = 1.256_637_062_12e-6;

/// Vacuum permittivity ε0 = 1/(μ0 c0²) (F/m).
pub const EPS0: f64 = 1.0 / (MU0 * C0 * C0);

/// Impedance of free space η0 = μ0 c0 (Ω).
pub const ETA0: f64 = MU0 * C0;
