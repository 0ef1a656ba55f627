//! The time support of the profiles: default delays, the end of their tails
//! ([`TimeProfile::active_until`]) and the breakpoints where quadratures split.

use super::TimeProfile;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Relative level below which a tail counts as negligible (for
/// [`TimeProfile::active_until`] and the Ricker default delay).
pub const NEGLIGIBLE: f64 = 1e-12;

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

impl TimeProfile {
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

    /// Time (s) after which s and s' are identically zero or below 1e-12 of their
    /// scales (|s| ≤ 1e-12 A; |s'| ≤ 1e-12 A/w for the Gaussian family,
    /// 1e-12 A max(2πf, 1/w) for the modulated Gaussian, 1e-12 π f A for the Ricker):
    /// `∞` (sine, ramped sine), `1/f` (half-sine), `t0 + x_c w` with x_c solving
    /// P(x) e^{−x²} = 1e-12 for a polynomial bound P of both (x_c ≈ 5.48 for the
    /// Gaussian and the modulated Gaussian, P = 1 + 2x; ≈ 5.72 for the Gaussian
    /// derivative, P = √(2e)(x + 2x²)), `t0 + a_c/(π f)` (Ricker, a_c ≈ 5.87,
    /// P = 2a² + 4a³), the last sample (tabulated).
    pub fn active_until(&self) -> f64 {
        let t0 = self.delay();
        match *self {
            TimeProfile::Sine { .. } | TimeProfile::RampedSine { .. } => f64::INFINITY,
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

    /// Times where quadratures should split
    /// ([`Signal::breakpoints`](super::Signal::breakpoints)): the switch-on t = 0 (all
    /// kinds); 1/(2f) and 1/f for the half-sine; the end of the ramp T_r = n/f for the
    /// ramped sine; t0 and t0 ± (tail half-width x_c w or a_c/(πf)) for the pulses,
    /// where inside [0, ∞); the samples of a table.
    pub fn breakpoints(&self) -> Vec<f64> {
        let t0 = self.delay();
        let half_width = match *self {
            TimeProfile::HalfSine { frequency, .. } => {
                return vec![0.0, 0.5 / frequency, 1.0 / frequency]
            }
            TimeProfile::Tabulated(ref table) => return table.breakpoints(),
            TimeProfile::Sine { .. } => return vec![0.0],
            TimeProfile::RampedSine {
                frequency,
                ramp_periods,
                ..
            } => return vec![0.0, ramp_periods / frequency],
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
