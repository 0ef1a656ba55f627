//! Measured growth of the discrete energy over a run from random fields.

use crate::error::Error;
use crate::stepper::Stepper;
use crate::units::ETA0;
use rand::{Rng, SeedableRng};
use serde::Serialize;

/// Result of [`measure_energy_growth`].
#[derive(Debug, Clone, Copy, Serialize)]
pub struct EnergyGrowth {
    /// Steps taken (fewer than asked if the fields became non-finite).
    pub steps: usize,
    /// `U` at the first step.
    pub initial: f64,
    /// Growth per 1000 steps, `(U_late / U_early)^(1000/span) − 1` (see
    /// [`measure_energy_growth`]); `+∞` if the run overflowed.
    pub per_1000: f64,
    /// Largest `|U_n − U_0| / |U_0|` over the run (0 for exact conservation).
    pub max_relative_change: f64,
    /// The fields stayed finite.
    pub finite: bool,
}

/// Sets E and H of `st` to seeded random values (E uniform in [−1, 1] V/m, H uniform
/// in [−1, 1]/η0 A/m), which excite every mode of the pair, including the fastest one
/// that decides stability.
pub fn randomize_fields(st: &mut Stepper, seed: u64) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    st.e_mut()
        .iter_mut()
        .for_each(|v| *v = rng.gen_range(-1.0..=1.0));
    st.h_mut()
        .iter_mut()
        .for_each(|v| *v = rng.gen_range(-1.0..=1.0) / ETA0);
}

/// Steps `st` `steps` times (≥ 8) recording the discrete energy
/// `U^n = ½ (H^n·M_H H^n + E^{n−½}·M_E E^{n+½})` every step
/// ([`Stepper::step_with_energy`]), and reports
/// ```text
/// per_1000 = (max_{last quarter} |U_n| / max_{first quarter} |U_n|)^(1000 / (N − N/4)) − 1,
/// ```
/// the growth rate per 1000 steps of the envelope. Taking the maxima over quarters
/// makes a bounded oscillation of U (a pair that is stable but not skew-adjoint, whose
/// U is not conserved) read as ≈ 0 and an exponential growth as its rate. A conserving
/// pair gives rounding level (≈ 1e-13). A non-finite field ends the run with
/// `per_1000 = +∞`.
pub fn measure_energy_growth(st: &mut Stepper, steps: usize) -> EnergyGrowth {
    let steps = steps.max(8);
    let quarter = steps / 4;
    let mut u = Vec::with_capacity(steps);
    let mut finite = true;
    for _ in 0..steps {
        match st.step_with_energy() {
            Ok(v) if v.is_finite() => u.push(v),
            Ok(_) | Err(Error::NonFinite(_)) => {
                finite = false;
                break;
            }
            Err(e) => panic!("energy run: {e}"),
        }
    }
    let initial = u.first().copied().unwrap_or(f64::NAN);
    let max_rel = u
        .iter()
        .map(|v| ((v - initial) / initial).abs())
        .fold(0.0, f64::max);
    let per_1000 = if !finite {
        f64::INFINITY
    } else {
        let early = u[..quarter].iter().map(|v| v.abs()).fold(0.0, f64::max);
        let late = u[steps - quarter..]
            .iter()
            .map(|v| v.abs())
            .fold(0.0, f64::max);
        // Steps between the centres of the first and the last quarter.
        let span = (steps - quarter) as f64;
        ((late / early).ln() * 1000.0 / span).exp_m1()
    };
    EnergyGrowth {
        steps: u.len(),
        initial,
        per_1000,
        max_relative_change: if finite { max_rel } else { f64::INFINITY },
        finite,
    }
}
