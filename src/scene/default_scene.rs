//! The scene `sph-op step` runs when given none.

/// A 2-D TMz scene of the paper's size (Ω = [0, 40 m]², Δx = 0.1 m, 401² Ez
/// particles): a Ricker line current at the centre whose peak frequency gives 20
/// particles per wavelength, cubic B-spline with the automatic b, compared with the
/// exact 2-D Green's function before the wave reaches the edges.
pub const DEFAULT_SCENE: &str = include_str!("../../data/scenes/default_tmz.toml");
