//! The formulas of the time profiles: s(t) and its analytic derivative s'(t), and
//! the [`Signal`] view of a [`TimeProfile`].

use super::{Signal, TimeProfile};
use std::f64::consts::PI;

/// The raised-cosine ramp of [`TimeProfile::RampedSine`] and its slope at t ≥ 0:
/// r = (1 − cos(π t/T_r))/2, r' = (π/(2T_r)) sin(π t/T_r) for t < T_r; (1, 0) after.
fn raised_cosine_ramp(t: f64, ramp_time: f64) -> (f64, f64) {
    if t >= ramp_time {
        return (1.0, 0.0);
    }
    let x = PI * t / ramp_time;
    (0.5 * (1.0 - x.cos()), 0.5 * PI / ramp_time * x.sin())
}

impl TimeProfile {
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
            TimeProfile::RampedSine {
                frequency,
                ramp_periods,
                amplitude,
                phase,
            } => {
                let (ramp, _) = raised_cosine_ramp(t, ramp_periods / frequency);
                amplitude * ramp * (2.0 * PI * frequency * t + phase).sin()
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
    /// ramped_sine          A [r' sin(2πf t + φ) + 2πf r cos(2πf t + φ)],
    ///                      r' = (π/(2T_r)) sin(π t/T_r) for t < T_r, 0 after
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
            TimeProfile::RampedSine {
                frequency,
                ramp_periods,
                amplitude,
                phase,
            } => {
                let omega = 2.0 * PI * frequency;
                let (ramp, slope) = raised_cosine_ramp(t, ramp_periods / frequency);
                let arg = omega * t + phase;
                amplitude * (slope * arg.sin() + ramp * omega * arg.cos())
            }
            TimeProfile::Tabulated(ref table) => table.derivative(t),
        }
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
