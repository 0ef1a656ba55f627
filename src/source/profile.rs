//! The time-profile type s(t) of sources (the "when", separate from the "where", as
//! MEEP's `src_time` is separate from its source volume): its variants and their
//! `kind` tags. The formulas are in `profile_formulas.rs`, the time support (delays,
//! tails, breakpoints) in `profile_support.rs`, the parameter checks in
//! `profile_checks.rs`.

use super::Tabulated;
use serde::{Deserialize, Serialize};

/// A source time profile s(t), SI units (seconds, hertz; the amplitude carries the
/// unit of the driven quantity: V/m for a hard E source, A for a line current).
///
/// Read from TOML with a `kind` tag, e.g.
/// ```toml
/// [source.profile]
/// kind = "ricker"
/// frequency = 20e6
/// ```
///
/// Notation: A = `amplitude` (default 1), f = `frequency`, w = `width`,
/// t0 = `delay`, τ = t − t0, x = τ/w.
///
/// # Causality
/// Every profile is switched on at t = 0: `value(t) = derivative(t) = 0` for t < 0.
/// Profiles whose formula is not zero at t = 0 (a sine with a phase, a Gaussian with a
/// short delay) therefore jump there. With the default delays the jump is at most
/// e^{−25}·A ≈ 1.4e-11·A (Gaussian family) or below 1e-12·A (Ricker).
///
/// # Derivatives
/// `derivative` is the analytic d/dt of `value`; at a kink (half-sine ends, table
/// samples, switch-on) it is the right-hand derivative.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeProfile {
    /// Continuous wave `s = A sin(2π f t + φ)` for t ≥ 0.
    Sine {
        /// f (Hz), > 0.
        frequency: f64,
        /// A, default 1.
        #[serde(default = "one")]
        amplitude: f64,
        /// φ (rad), default 0.
        #[serde(default)]
        phase: f64,
    },
    /// `s = A sin(π f t)` on [0, 1/f], 0 elsewhere: one positive lobe of duration
    /// 1/f. The paper's 1-D pulse, eq. (15) `E_x0(t) = sin(π f0 t)`, read as a
    /// half-sine (see the README, "Conventions and interpretations of the paper").
    HalfSine {
        /// f (Hz), > 0; the lobe lasts 1/f.
        frequency: f64,
        /// A, default 1.
        #[serde(default = "one")]
        amplitude: f64,
    },
    /// `s = A exp(−x²)`, x = (t − t0)/w.
    Gaussian {
        /// w (s), > 0.
        width: f64,
        /// t0 (s), ≥ 0, default 5 w.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        delay: Option<f64>,
        /// A, default 1.
        #[serde(default = "one")]
        amplitude: f64,
    },
    /// `s = −A √(2e) x exp(−x²)`: the time derivative of the Gaussian scaled so
    /// that its peak is +A (at x = −1/√2) and its trough −A (at x = +1/√2).
    GaussianDerivative {
        /// w (s), > 0.
        width: f64,
        /// t0 (s), ≥ 0, default 5 w.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        delay: Option<f64>,
        /// A, default 1.
        #[serde(default = "one")]
        amplitude: f64,
    },
    /// Ricker wavelet `s = A (1 − 2a²) exp(−a²)`, a = π f τ (peak frequency f).
    Ricker {
        /// Peak frequency f (Hz), > 0.
        frequency: f64,
        /// t0 (s), ≥ 0. Default a_c/(π f) ≈ 1.87/f, where a_c solves
        /// (2a² + 4a³) e^{−a²} = 1e-12 (a bound on |s|/A + |ds/da|/A): the wavelet
        /// and its slope start below 1e-12 of A.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        delay: Option<f64>,
        /// A, default 1.
        #[serde(default = "one")]
        amplitude: f64,
    },
    /// `s = A sin(2π f τ) exp(−x²)`: a Gaussian-windowed carrier.
    ModulatedGaussian {
        /// Carrier f (Hz), > 0.
        frequency: f64,
        /// Envelope w (s), > 0.
        width: f64,
        /// t0 (s), ≥ 0, default 5 w.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        delay: Option<f64>,
        /// A, default 1.
        #[serde(default = "one")]
        amplitude: f64,
    },
    /// A continuous wave switched on smoothly: `s = A r(t) sin(2π f t + φ)` with the
    /// raised-cosine ramp r = (1 − cos(π t/T_r))/2 for 0 ≤ t < T_r, r = 1 after,
    /// T_r = n/f (n = `ramp_periods`). r and r' are continuous at both ends, so s and
    /// s' start from 0 at t = 0 whatever φ is and join the plain sine without a kink
    /// at T_r (s'' jumps there). The counterpart of MEEP's
    /// `ContinuousSource(width = w)`, whose envelope (1 + tanh(t/w − 3))/2 never
    /// reaches 1 exactly, and of gprMax's `contsine`, whose linear ramp
    /// min(f t/4, 1) has a kink after 4 periods.
    RampedSine {
        /// f (Hz), > 0.
        frequency: f64,
        /// n, the length of the ramp in periods of f, > 0.
        ramp_periods: f64,
        /// A, default 1.
        #[serde(default = "one")]
        amplitude: f64,
        /// φ (rad), default 0.
        #[serde(default)]
        phase: f64,
    },
    /// Samples from a CSV file, linearly interpolated ([`Tabulated`]). Call
    /// [`TimeProfile::resolve`] to read the file before evaluating.
    Tabulated(Tabulated),
}

fn one() -> f64 {
    1.0
}

impl TimeProfile {
    /// The `kind` tags, in declaration order.
    pub const KINDS: [&'static str; 8] = [
        "sine",
        "half_sine",
        "gaussian",
        "gaussian_derivative",
        "ricker",
        "modulated_gaussian",
        "ramped_sine",
        "tabulated",
    ];

    /// The `kind` tag of this profile.
    pub fn kind(&self) -> &'static str {
        match self {
            TimeProfile::Sine { .. } => "sine",
            TimeProfile::HalfSine { .. } => "half_sine",
            TimeProfile::Gaussian { .. } => "gaussian",
            TimeProfile::GaussianDerivative { .. } => "gaussian_derivative",
            TimeProfile::Ricker { .. } => "ricker",
            TimeProfile::ModulatedGaussian { .. } => "modulated_gaussian",
            TimeProfile::RampedSine { .. } => "ramped_sine",
            TimeProfile::Tabulated(_) => "tabulated",
        }
    }

    /// A characteristic frequency (Hz): the carrier or peak frequency; for the
    /// Gaussian and its derivative 1/(π w), the e⁻¹ point of the Gaussian's spectrum;
    /// `None` for a table.
    pub fn characteristic_frequency(&self) -> Option<f64> {
        match *self {
            TimeProfile::Sine { frequency, .. }
            | TimeProfile::HalfSine { frequency, .. }
            | TimeProfile::Ricker { frequency, .. }
            | TimeProfile::ModulatedGaussian { frequency, .. }
            | TimeProfile::RampedSine { frequency, .. } => Some(frequency),
            TimeProfile::Gaussian { width, .. } | TimeProfile::GaussianDerivative { width, .. } => {
                Some(1.0 / (std::f64::consts::PI * width))
            }
            TimeProfile::Tabulated(_) => None,
        }
    }
}
