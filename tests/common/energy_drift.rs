//! The energy drift of a run, shared by the energy tests.

use sph_op::stepper::Stepper;

/// Steps `stepper` `steps` times measuring the discrete energy U_n each step
/// ([`Stepper::step_with_energy`]) and returns max_n |U_n − U_0| / U_0, with U_0 the
/// energy of the first of these steps.
///
/// # Panics
/// If a step fails (a non-finite field).
pub fn max_energy_drift(stepper: &mut Stepper, steps: usize) -> f64 {
    let mut u0 = 0.0;
    let mut worst = 0.0_f64;
    for n in 0..steps {
        let u = stepper.step_with_energy().expect("stable step");
        if n == 0 {
            u0 = u;
        }
        worst = worst.max(((u - u0) / u0).abs());
    }
    worst
}
