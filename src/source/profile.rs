//! Time profiles s(t) of sources (the "when", separate from the "where", as MEEP's
//! `src_time` is separate from its source volume).

use super::{Signal, Tabulated};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::OnceLock;

/// Relative level below which a tail counts as negligible (for
/// [`TimeProfile::active_until`] and the Ricker default delay).
pub const NEGLIGIBLE: f64 = 1e-12;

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
    /// Samples from a CSV file, linearly interpolated ([`Tabulated`]). Call
    /// [`TimeProfile::resolve`] to read the file before evaluating.
    Tabulated(Tabulated),
}

fn one() -> f64 {
    1.0
}

/// Solves P(x) e^{−x²} = [`NEGLIGIBLE`] for x in [3, 40] by bisection (P e^{−x²} is
/// decreasing there for the polynomials used).
fn tail_cutoff(p: impl Fn(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (3.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if p(mid) * (-mid * mid).exp() > NEGLIGIBLE {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// x_c for the Gaussian and the modulated Gaussian: (1 + 2x) e^{−x²} = 1e-12, ≈ 5.48.
/// Beyond it |s|/A ≤ e^{−x²} and |s'|/S ≤ (1 + 2x) e^{−x²}, with the slope scale
/// S = A/w (Gaussian: |s'| = (2x/w) A e^{−x²}) or S = A max(2πf, 1/w) (modulated:
/// |s'| ≤ A (2πf + 2x/w) e^{−x²}).
fn gaussian_cutoff() -> f64 {
    static X: OnceLock<f64> = OnceLock::new();
    *X.get_or_init(|| tail_cutoff(|x| 1.0 + 2.0 * x))
}

/// x_c for the Gaussian derivative: √(2e)(x + 2x²) e^{−x²} = 1e-12, ≈ 5.72; beyond it
/// |s|/A = √(2e) x e^{−x²} and w|s'|/A = √(2e)|1 − 2x²| e^{−x²} are both below 1e-12.
fn gaussian_derivative_cutoff() -> f64 {
    static X: OnceLock<f64> = OnceLock::new();
    *X.get_or_init(|| tail_cutoff(|x| (2.0 * std::f64::consts::E).sqrt() * (x + 2.0 * x * x)))
}

/// a_c for the Ricker wavelet: (2a² + 4a³) e^{−a²} = 1e-12, ≈ 5.87; beyond it
/// |s|/A = (2a² − 1) e^{−a²} and |s'|/(π f A) = (4a³ − 6a) e^{−a²} are both below 1e-12.
fn ricker_cutoff() -> f64 {
    static X: OnceLock<f64> = OnceLock::new();
    *X.get_or_init(|| tail_cutoff(|a| 2.0 * a * a + 4.0 * a * a * a))
}

/// `prefix.name`, or `name` when the prefix is empty.
fn key(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

fn positive(prefix: &str, name: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::scene(
            key(prefix, name),
            format!("must be a positive finite number ({unit}), got {value}"),
        ))
    }
}

fn finite(prefix: &str, name: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::scene(
            key(prefix, name),
            format!("must be a finite number, got {value}"),
        ))
    }
}

fn non_negative(prefix: &str, name: &str, value: Option<f64>) -> Result<()> {
    match value {
        Some(v) if !(v.is_finite() && v >= 0.0) => Err(Error::scene(
            key(prefix, name),
            format!("must be a finite number ≥ 0 (s), got {v}"),
        )),
        _ => Ok(()),
    }
}

impl TimeProfile {
    /// The `kind` tags, in declaration order.
    pub const KINDS: [&'static str; 7] = [
        "sine",
        "half_sine",
        "gaussian",
        "gaussian_derivative",
        "ricker",
        "modulated_gaussian",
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
            TimeProfile::Tabulated(_) => "tabulated",
        }
    }

    /// Checks a `kind` name; an unknown one is an `Error::Scene` on `key` listing the
    /// valid kinds.
    pub fn parse_kind(name: &str, key: &str) -> Result<&'static str> {
        Self::KINDS
            .iter()
            .copied()
            .find(|&k| k == name)
            .ok_or_else(|| {
                Error::scene(
                    key,
                    format!(
                        "unknown profile kind `{name}` (expected one of: {})",
                        Self::KINDS.join(", ")
                    ),
                )
            })
    }

    /// Reads a profile from a TOML table found at `key_prefix` (e.g.
    /// `source.profile`) and validates its parameters. Errors name the key: a missing
    /// or unknown `kind` lists the valid kinds. A tabulated profile still needs
    /// [`resolve`](Self::resolve) to read its file.
    pub fn from_toml(table: &toml::Table, key_prefix: &str) -> Result<Self> {
        let kind_key = key(key_prefix, "kind");
        match table.get("kind") {
            None => {
                return Err(Error::scene(
                    kind_key,
                    format!("missing (expected one of: {})", Self::KINDS.join(", ")),
                ))
            }
            Some(toml::Value::String(name)) => {
                Self::parse_kind(name, &kind_key)?;
            }
            Some(other) => {
                return Err(Error::scene(
                    kind_key,
                    format!("must be a string, got {}", other.type_str()),
                ))
            }
        }
        let profile: TimeProfile =
            toml::Value::Table(table.clone())
                .try_into()
                .map_err(|e: toml::de::Error| {
                    Error::scene(key_prefix, e.message().trim().to_string())
                })?;
        profile.validate(key_prefix)?;
        Ok(profile)
    }

    /// Checks the parameters: frequencies and widths positive and finite, amplitudes
    /// and phases finite, delays finite and ≥ 0, the tabulated value column ≥ 1 and a
    /// file named unless the samples were given in code. Errors name the key,
    /// `key_prefix.frequency` etc.
    pub fn validate(&self, key_prefix: &str) -> Result<()> {
        let p = key_prefix;
        match self {
            TimeProfile::Sine {
                frequency,
                amplitude,
                phase,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                finite(p, "amplitude", *amplitude)?;
                finite(p, "phase", *phase)
            }
            TimeProfile::HalfSine {
                frequency,
                amplitude,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                finite(p, "amplitude", *amplitude)
            }
            TimeProfile::Gaussian {
                width,
                delay,
                amplitude,
            }
            | TimeProfile::GaussianDerivative {
                width,
                delay,
                amplitude,
            } => {
                positive(p, "width", *width, "s")?;
                non_negative(p, "delay", *delay)?;
                finite(p, "amplitude", *amplitude)
            }
            TimeProfile::Ricker {
                frequency,
                delay,
                amplitude,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                non_negative(p, "delay", *delay)?;
                finite(p, "amplitude", *amplitude)
            }
            TimeProfile::ModulatedGaussian {
                frequency,
                width,
                delay,
                amplitude,
            } => {
                positive(p, "frequency", *frequency, "Hz")?;
                positive(p, "width", *width, "s")?;
                non_negative(p, "delay", *delay)?;
                finite(p, "amplitude", *amplitude)
            }
            TimeProfile::Tabulated(table) => {
                if table.column == 0 {
                    return Err(Error::scene(
                        key(p, "column"),
                        "column 0 holds the times; the value column must be ≥ 1",
                    ));
                }
                if !table.is_loaded() && table.file.as_os_str().is_empty() {
                    return Err(Error::scene(key(p, "file"), "must name a CSV file"));
                }
                Ok(())
            }
        }
    }

    /// Validates, then reads the CSV file of a tabulated profile (relative to
    /// `base_dir`, the scene's directory). Other kinds need no resolving. File errors
    /// name the file and line.
    pub fn resolve(&mut self, base_dir: &Path, key_prefix: &str) -> Result<()> {
        self.validate(key_prefix)?;
        if let TimeProfile::Tabulated(table) = self {
            if !(table.is_loaded() && table.file.as_os_str().is_empty()) {
                table.load(base_dir)?;
            }
        }
        Ok(())
    }

    /// The delay t0 actually used (defaults filled in); 0 for kinds without one.
    pub fn delay(&self) -> f64 {
        match *self {
            TimeProfile::Gaussian { width, delay, .. }
            | TimeProfile::GaussianDerivative { width, delay, .. }
            | TimeProfile::ModulatedGaussian { width, delay, .. } => delay.unwrap_or(5.0 * width),
            TimeProfile::Ricker {
                frequency, delay, ..
            } => delay.unwrap_or(ricker_cutoff() / (PI * frequency)),
            _ => 0.0,
        }
    }

    /// s(t) (formulas in the variant docs); 0 for t < 0.
    pub fn value(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let t0 = self.delay();
        match *self {
            TimeProfile::Sine {
                frequency,
                amplitude,
                phase,
            } => amplitude * (2.0 * PI * frequency * t + phase).sin(),
            TimeProfile::HalfSine {
                frequency,
                amplitude,
            } => {
                if t <= 1.0 / frequency {
                    amplitude * (PI * frequency * t).sin()
                } else {
                    0.0
                }
            }
            TimeProfile::Gaussian {
                width, amplitude, ..
            } => {
                let x = (t - t0) / width;
                amplitude * (-x * x).exp()
            }
            TimeProfile::GaussianDerivative {
                width, amplitude, ..
            } => {
                let x = (t - t0) / width;
                -amplitude * (2.0 * std::f64::consts::E).sqrt() * x * (-x * x).exp()
            }
            TimeProfile::Ricker {
                frequency,
                amplitude,
                ..
            } => {
                let a = PI * frequency * (t - t0);
                let a2 = a * a;
                amplitude * (1.0 - 2.0 * a2) * (-a2).exp()
            }
            TimeProfile::ModulatedGaussian {
                frequency,
                width,
                amplitude,
                ..
            } => {
                let tau = t - t0;
                let x = tau / width;
                amplitude * (2.0 * PI * frequency * tau).sin() * (-x * x).exp()
            }
            TimeProfile::Tabulated(ref table) => table.value(t),
        }
    }

    /// s'(t), analytic:
    /// ```text
    /// sine                 2πf A cos(2πf t + φ)
    /// half_sine            πf A cos(πf t)              0 ≤ t < 1/f
    /// gaussian             −(2x/w) A e^{−x²}
    /// gaussian_derivative  −(A√(2e)/w)(1 − 2x²) e^{−x²}
    /// ricker               πf A (4a³ − 6a) e^{−a²}
    /// modulated_gaussian   A [2πf cos(2πfτ) − (2x/w) sin(2πfτ)] e^{−x²}
    /// tabulated            slope of the segment containing t
    /// ```
    /// and 0 for t < 0.
    pub fn derivative(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let t0 = self.delay();
        match *self {
            TimeProfile::Sine {
                frequency,
                amplitude,
                phase,
            } => {
                let omega = 2.0 * PI * frequency;
                amplitude * omega * (omega * t + phase).cos()
            }
            TimeProfile::HalfSine {
                frequency,
                amplitude,
            } => {
                if t < 1.0 / frequency {
                    amplitude * PI * frequency * (PI * frequency * t).cos()
                } else {
                    0.0
                }
            }
            TimeProfile::Gaussian {
                width, amplitude, ..
            } => {
                let x = (t - t0) / width;
                -2.0 * x / width * amplitude * (-x * x).exp()
            }
            TimeProfile::GaussianDerivative {
                width, amplitude, ..
            } => {
                let x = (t - t0) / width;
                -amplitude * (2.0 * std::f64::consts::E).sqrt() / width
                    * (1.0 - 2.0 * x * x)
                    * (-x * x).exp()
            }
            TimeProfile::Ricker {
                frequency,
                amplitude,
                ..
            } => {
                let a = PI * frequency * (t - t0);
                let a2 = a * a;
                amplitude * PI * frequency * (4.0 * a2 * a - 6.0 * a) * (-a2).exp()
            }
            TimeProfile::ModulatedGaussian {
                frequency,
                width,
                amplitude,
                ..
            } => {
                let tau = t - t0;
                let x = tau / width;
                let phase = 2.0 * PI * frequency * tau;
                amplitude
                    * (2.0 * PI * frequency * phase.cos() - 2.0 * x / width * phase.sin())
                    * (-x * x).exp()
            }
            TimeProfile::Tabulated(ref table) => table.derivative(t),
        }
    }

    /// Time (s) after which s and s' are identically zero or below 1e-12 of their
    /// scales (|s| ≤ 1e-12 A; |s'| ≤ 1e-12 A/w for the Gaussian family,
    /// 1e-12 A max(2πf, 1/w) for the modulated Gaussian, 1e-12 π f A for the Ricker):
    /// `∞` (sine), `1/f` (half-sine), `t0 + x_c w` with x_c solving
    /// P(x) e^{−x²} = 1e-12 for a polynomial bound P of both (x_c ≈ 5.48 for the
    /// Gaussian and the modulated Gaussian, P = 1 + 2x; ≈ 5.72 for the Gaussian
    /// derivative, P = √(2e)(x + 2x²)), `t0 + a_c/(π f)` (Ricker, a_c ≈ 5.87,
    /// P = 2a² + 4a³), the last sample (tabulated).
    pub fn active_until(&self) -> f64 {
        let t0 = self.delay();
        match *self {
            TimeProfile::Sine { .. } => f64::INFINITY,
            TimeProfile::HalfSine { frequency, .. } => 1.0 / frequency,
            TimeProfile::Gaussian { width, .. } | TimeProfile::ModulatedGaussian { width, .. } => {
                t0 + gaussian_cutoff() * width
            }
            TimeProfile::GaussianDerivative { width, .. } => {
                t0 + gaussian_derivative_cutoff() * width
            }
            TimeProfile::Ricker { frequency, .. } => t0 + ricker_cutoff() / (PI * frequency),
            TimeProfile::Tabulated(ref table) => table.active_until(),
        }
    }

    /// Times where quadratures should split ([`Signal::breakpoints`]): the switch-on
    /// t = 0 (all kinds); 1/(2f) and 1/f for the half-sine; t0 and t0 ± (tail
    /// half-width x_c w or a_c/(πf)) for the pulses, where inside [0, ∞); the samples
    /// of a table.
    pub fn breakpoints(&self) -> Vec<f64> {
        let t0 = self.delay();
        let half_width = match *self {
            TimeProfile::HalfSine { frequency, .. } => {
                return vec![0.0, 0.5 / frequency, 1.0 / frequency]
            }
            TimeProfile::Tabulated(ref table) => return table.breakpoints(),
            TimeProfile::Sine { .. } => return vec![0.0],
            TimeProfile::Gaussian { width, .. } | TimeProfile::ModulatedGaussian { width, .. } => {
                gaussian_cutoff() * width
            }
            TimeProfile::GaussianDerivative { width, .. } => gaussian_derivative_cutoff() * width,
            TimeProfile::Ricker { frequency, .. } => ricker_cutoff() / (PI * frequency),
        };
        let mut points = vec![0.0];
        points.extend(
            [t0 - half_width, t0, t0 + half_width]
                .into_iter()
                .filter(|&t| t > 0.0),
        );
        points
    }
}

impl Signal for TimeProfile {
    fn value(&self, t: f64) -> f64 {
        TimeProfile::value(self, t)
    }
    fn derivative(&self, t: f64) -> f64 {
        TimeProfile::derivative(self, t)
    }
    fn active_until(&self) -> f64 {
        TimeProfile::active_until(self)
    }
    fn breakpoints(&self) -> Vec<f64> {
        TimeProfile::breakpoints(self)
    }
}
