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
    let (mut diff, mut norm) = (0.0_f64, 0.0_f64);
    for (&c, &e) in computed.iter().zip(exact) {
        diff += (c - e) * (c - e);
        norm += e * e;
    }
    if norm == 0.0 {
        if diff == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        (diff / norm).sqrt()
    }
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
        if !((step - dt).abs() <= UNIFORM_TOLERANCE * dt) {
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
