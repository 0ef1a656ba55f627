//! `[[dft]]`: running discrete Fourier transforms of field components.

use serde::{Deserialize, Serialize};

/// `[[dft]]`: components transformed at frequencies during the whole run,
/// `F(x_i, f) = Σ_n u_i(t_n) e^{2πi f t_n} Δt` (the e^{−iωt} convention of the
/// references), written to `dft/<component>_<index>.npy` (complex128, one value per
/// particle of the component, in the order of `coords_<component>.npy`); see
/// `dft/index.json` for the frequency of each index.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DftSpec {
    /// Frequencies (Hz), each > 0.
    pub frequencies: Vec<f64>,
    /// Components (`"Ez"`, ...); default: all of the polarization.
    #[serde(default)]
    pub components: Vec<String>,
}
