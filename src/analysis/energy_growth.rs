//! Measured growth of the discrete energy over a run from random fields.

use crate::error::Error;
use crate::stepper::Stepper;
use crate::units::ETA0;
use rand::distr::{Distribution, Uniform};
use rand::SeedableRng;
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
///
/// The values are draws of rand's `Uniform::new_inclusive(−1, 1)` on ChaCha8 seeded by
/// `seed_from_u64(seed)`, the draws of rand 0.8's `gen_range(−1.0..=1.0)` (see
/// [`crate::particles::jitter`] for the formula), so the measured energy growth is that
/// of earlier releases.
pub fn randomize_fields(st: &mut Stepper, seed: u64) {
    let mut draw = unit_draws(seed);
    st.e_mut().iter_mut().for_each(|v| *v = draw());
    st.h_mut().iter_mut().for_each(|v| *v = draw() / ETA0);
}

/// The seeded stream of uniform values in [−1, 1] behind [`randomize_fields`].
fn unit_draws(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let unit = Uniform::new_inclusive(-1.0, 1.0).expect("finite, non-empty range");
    move || unit.sample(&mut rng)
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

#[cfg(test)]
mod tests {
    /// The draws [`super::randomize_fields`] makes for seed 3, as rand 0.8.8 +
    /// rand_chacha 0.3.1 drew them with `gen_range(-1.0..=1.0)`.
    #[test]
    fn field_draws_are_those_of_rand_0_8() {
        let want: [f64; 4] = [
            0.2459349278865155,
            -0.8373966055740856,
            -0.35438867429465215,
            -0.8327244758608536,
        ];
        let mut draw = super::unit_draws(3);
        for w in want {
            let g = draw();
            assert_eq!(g.to_bits(), w.to_bits(), "{g:e} vs {w:e}");
        }
    }
}
