//! Error metrics between a computed field and its exact reference.
//!
//! Slices of unequal length are a contract violation and panic; the time series
//! given to [`phase_error`] can come from a user's probe file, so its checks return
//! an [`Error`].

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Relative L2 error `‖c − e‖₂ / ‖e‖₂` of `computed` c against `exact` e.
///
/// When ‖e‖₂ = 0 the result is 0 if c = e and `f64::INFINITY` otherwise.
///
/// # Panics
/// If the slices differ in length.
pub fn rel_l2(computed: &[f64], exact: &[f64]) -> f64 {
    assert_eq!(
        computed.len(),
        exact.len(),
        "rel_l2: computed has {} values, exact {}",
        computed.len(),
        exact.len()
    );
    let mut sums = ErrorSums::default();
    computed
        .iter()
        .zip(exact)
        .for_each(|(&c, &e)| sums.add(c, e));
    sums.rel_l2()
}

/// Largest pointwise error `max_i |c_i − e_i|` (0 for empty slices).
///
/// # Panics
/// If the slices differ in length.
pub fn max_abs(computed: &[f64], exact: &[f64]) -> f64 {
    assert_eq!(
        computed.len(),
        exact.len(),
        "max_abs: computed has {} values, exact {}",
        computed.len(),
        exact.len()
    );
    computed
        .iter()
        .zip(exact)
        .map(|(&c, &e)| (c - e).abs())
        .fold(0.0, f64::max)
}

/// The pair of metrics reported for one field against its reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorReport {
    /// [`rel_l2`].
    pub rel_l2: f64,
    /// [`max_abs`].
    pub max_abs: f64,
}

impl ErrorReport {
    /// Both metrics of `computed` against `exact` (panics on unequal lengths).
    pub fn new(computed: &[f64], exact: &[f64]) -> Self {
        ErrorReport {
            rel_l2: rel_l2(computed, exact),
            max_abs: max_abs(computed, exact),
        }
    }
}

/// The running sums behind [`ErrorReport`], for pairs that are not held as slices:
/// `Σ (c − e)²`, `Σ e²` and `max |c − e|`, added in order, so that the report of the
/// pairs added one by one is bitwise [`ErrorReport::new`] of the same pairs as slices.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ErrorSums {
    diff: f64,
    norm: f64,
    max: f64,
    count: usize,
}

impl ErrorSums {
    /// Adds the pair `(computed, exact)`.
    #[inline]
    pub fn add(&mut self, c: f64, e: f64) {
        self.diff += (c - e) * (c - e);
        self.norm += e * e;
        self.max = self.max.max((c - e).abs());
        self.count += 1;
    }

    /// Number of pairs added.
    pub fn count(&self) -> usize {
        self.count
    }

    /// [`rel_l2`] of the pairs added.
    pub fn rel_l2(&self) -> f64 {
        if self.norm == 0.0 {
            if self.diff == 0.0 {
                0.0
            } else {
                f64::INFINITY
            }
        } else {
            (self.diff / self.norm).sqrt()
        }
    }

    /// Both metrics of the pairs added.
    pub fn report(&self) -> ErrorReport {
        ErrorReport {
            rel_l2: self.rel_l2(),
            max_abs: self.max,
        }
    }
}

/// Time shift of a probe signal against its exact signal ([`phase_error`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseError {
    /// Shift Δ (s) with probe(t) ≈ exact(t − Δ): positive when the probe is late.
    pub shift: f64,
    /// Δ·f: the shift as a fraction of the period 1/f (a phase lag of 2π Δ f rad).
    pub periods: f64,
}

/// Relative tolerance on the sample spacing for a series to count as uniform.
const UNIFORM_TOLERANCE: f64 = 1e-6;

/// Time shift between `probe` and `exact`, both sampled at the uniform times `t`.
///
/// With dt the spacing, the discrete cross-correlation
/// ```text
/// R(k) = Σ_i probe[i + k] · exact[i]        (i over the overlap)
/// ```
/// is maximised over lags |k| ≤ L = min(n − 2, ⌊1/(2 f dt)⌋) (half a period at the
/// given `frequency` f, so a periodic signal has one peak in the window), and the
/// maximum at k* is refined by the parabola through R(k* − 1), R(k*), R(k* + 1):
/// ```text
/// δ = ½ (R(k*−1) − R(k*+1)) / (R(k*−1) − 2R(k*) + R(k*+1)),   Δ = (k* + δ) dt
/// ```
/// (no refinement when k* is at the window edge ±L). Returns Δ and Δ f.
/// For a pulse wholly inside the record R has no edge bias; for a continuous wave
/// the finite overlap biases R slightly, less so over many periods.
///
/// Errors (`InvalidArgument`) when the lengths differ or n < 3, t is not uniform
/// (relative deviation of a spacing above 1e-6) or increasing, f is not positive and
/// finite, or half a period is shorter than one sample.
pub fn phase_error(t: &[f64], probe: &[f64], exact: &[f64], frequency: f64) -> Result<PhaseError> {
    let n = t.len();
    if probe.len() != n || exact.len() != n {
        return Err(Error::arg(
            "probe",
            format!(
                "series lengths differ: t {n}, probe {}, exact {}",
                probe.len(),
                exact.len()
            ),
        ));
    }
    if n < 3 {
        return Err(Error::arg(
            "t",
            format!("needs at least 3 samples, got {n}"),
        ));
    }
    if !(frequency.is_finite() && frequency > 0.0) {
        return Err(Error::arg(
            "frequency",
            format!("must be a positive finite number (Hz), got {frequency}"),
        ));
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::arg("t", "times must increase"));
    }
    for (i, pair) in t.windows(2).enumerate() {
        let step = pair[1] - pair[0];
        let uniform = (step - dt).abs() <= UNIFORM_TOLERANCE * dt;
        if !uniform {
            return Err(Error::arg(
                "t",
                format!("not uniformly sampled: step {i} is {step}, mean step {dt}"),
            ));
        }
    }
    let half_period = (0.5 / (frequency * dt)).floor();
    let max_lag = (n - 2).min(if half_period.is_finite() {
        half_period as usize
    } else {
        n
    });
    if max_lag < 1 {
        return Err(Error::arg(
            "frequency",
            format!("half a period at {frequency} Hz is shorter than the sample step {dt} s"),
        ));
    }
    let correlation = |k: isize| -> f64 {
        let (p, e) = if k >= 0 {
            (&probe[k as usize..], &exact[..n - k as usize])
        } else {
            (&probe[..n - (-k) as usize], &exact[(-k) as usize..])
        };
        p.iter().zip(e).map(|(a, b)| a * b).sum()
    };
    let lag = max_lag as isize;
    let mut best = (0isize, f64::NEG_INFINITY);
    for k in -lag..=lag {
        let r = correlation(k);
        if r > best.1 {
            best = (k, r);
        }
    }
    let (k, r0) = best;
    let delta = if k.abs() < lag {
        let (rm, rp) = (correlation(k - 1), correlation(k + 1));
        let curvature = rm - 2.0 * r0 + rp;
        if curvature < 0.0 {
            0.5 * (rm - rp) / curvature
        } else {
            0.0
        }
    } else {
        0.0
    };
    let shift = (k as f64 + delta) * dt;
    Ok(PhaseError {
        shift,
        periods: shift * frequency,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn sums_added_one_by_one_are_the_report_of_the_slices_bitwise() {
        let c: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37).sin()).collect();
        let e: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37 + 0.01).sin()).collect();
        let mut sums = ErrorSums::default();
        c.iter().zip(&e).for_each(|(&a, &b)| sums.add(a, b));
        let (r, s) = (ErrorReport::new(&c, &e), sums.report());
        assert_eq!(r.rel_l2.to_bits(), s.rel_l2.to_bits());
        assert_eq!(r.max_abs.to_bits(), s.max_abs.to_bits());
        assert_eq!(sums.count(), 1000);
        assert!(s.rel_l2 > 0.0 && s.max_abs > 0.0);
    }

    #[test]
    fn rel_l2_and_max_abs_by_hand() {
        // ‖(0, 0, −1)‖ / ‖(1, 2, 4)‖ = 1/√21.
        let (c, e) = ([1.0, 2.0, 3.0], [1.0, 2.0, 4.0]);
        assert!((rel_l2(&c, &e) - 1.0 / 21f64.sqrt()).abs() < 1e-16);
        assert_eq!(max_abs(&c, &e), 1.0);
        assert_eq!(max_abs(&[-3.0, 1.0], &[2.0, 1.5]), 5.0);
        assert_eq!(rel_l2(&e, &e), 0.0);
        assert_eq!(rel_l2(&[0.0, 0.0], &[0.0, 0.0]), 0.0);
        assert_eq!(rel_l2(&[0.0, 1e-10], &[0.0, 0.0]), f64::INFINITY);
        assert_eq!(max_abs(&[], &[]), 0.0);
        let report = ErrorReport::new(&c, &e);
        assert_eq!(report.rel_l2, rel_l2(&c, &e));
        assert_eq!(report.max_abs, 1.0);
        let json = serde_json::to_string(&report).unwrap();
        assert!(json.contains("\"rel_l2\"") && json.contains("\"max_abs\""));
        assert_eq!(serde_json::from_str::<ErrorReport>(&json).unwrap(), report);
    }

    #[test]
    #[should_panic(expected = "rel_l2: computed has 2 values, exact 3")]
    fn unequal_lengths_panic() {
        rel_l2(&[1.0, 2.0], &[1.0, 2.0, 3.0]);
    }

    fn pulse(t: f64) -> f64 {
        let x = (t - 400e-9) / 40e-9;
        (-x * x).exp()
    }

    #[test]
    fn phase_error_recovers_a_sub_sample_shift_of_a_pulse() {
        // 1000 samples at dt = 1 ns; Gaussian pulse exp(−(t/w)²), w = 40 dt. The
        // correlation is then exp(−τ²/(2σ²)) with σ = w = 40 samples, and the parabola
        // through the samples at −1, 0, 1 around the peak offset δ (in samples) has
        // the bias −δ(1 − 4δ²)/(4σ²) + O(σ⁻⁴) (expand the exponential to 4th order).
        let dt = 1e-9;
        let sigma = 40.0;
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * dt).collect();
        let exact: Vec<f64> = t.iter().map(|&s| pulse(s)).collect();
        let f = 10e6;
        for shift in [0.37 * dt, -2.6 * dt, 11.5 * dt, 0.0] {
            let probe: Vec<f64> = t.iter().map(|&s| pulse(s - shift)).collect();
            let p = phase_error(&t, &probe, &exact, f).unwrap();
            let delta = shift / dt - (shift / dt).round();
            let bias = -delta * (1.0 - 4.0 * delta * delta) / (4.0 * sigma * sigma);
            let error = (p.shift - shift) / dt;
            assert!(
                (error - bias).abs() < 1.0 / sigma.powi(4),
                "shift {shift}: error {error:e} samples, predicted bias {bias:e}"
            );
            assert_eq!(p.periods, p.shift * f);
            // Swapping the roles reverses the sign.
            let back = phase_error(&t, &exact, &probe, f).unwrap();
            assert!((back.shift + p.shift).abs() < 1e-12 * dt);
        }
    }

    #[test]
    fn phase_error_of_a_continuous_wave() {
        // 20 periods of 10 MHz sampled at 50 per period; probe lags by 0.05 period.
        let f = 10e6;
        let dt = 1.0 / (50.0 * f);
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * dt).collect();
        let exact: Vec<f64> = t.iter().map(|&s| (2.0 * PI * f * s).sin()).collect();
        let lag = 0.05 / f;
        let probe: Vec<f64> = t
            .iter()
            .map(|&s| (2.0 * PI * f * (s - lag)).sin())
            .collect();
        let p = phase_error(&t, &probe, &exact, f).unwrap();
        // The finite overlap biases the peak slightly (measured 1.7e-4 of a period).
        assert!((p.periods - 0.05).abs() < 1e-3, "{}", p.periods);
    }

    #[test]
    fn phase_error_rejects_bad_series() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let v = [0.0, 1.0, 0.0, -1.0];
        assert!(phase_error(&t, &v[..3], &v, 0.1).is_err());
        assert!(phase_error(&t[..2], &v[..2], &v[..2], 0.1).is_err());
        assert!(phase_error(&[0.0, 1.0, 2.5, 3.0], &v, &v, 0.1).is_err());
        assert!(phase_error(&[3.0, 2.0, 1.0, 0.0], &v, &v, 0.1).is_err());
        assert!(phase_error(&t, &v, &v, 0.0).is_err());
        assert!(phase_error(&t, &v, &v, f64::NAN).is_err());
        // Half a period (0.5 s) shorter than a sample (1 s).
        let err = phase_error(&t, &v, &v, 1.0).unwrap_err();
        assert!(err.to_string().starts_with("frequency:"), "{err}");
        assert_eq!(phase_error(&t, &v, &v, 0.1).unwrap().shift, 0.0);
    }
}
