//! The observed convergence order between successive resolutions, shared by the
//! correction tests.

/// Given the error `previous` at the last (coarser, half the particles per
/// wavelength) resolution and the error `e` at this one, prints the observed order
/// `log2(previous / e)` and asserts it is at least `min`; returns `Some(e)`, the
/// previous error of the next resolution.
pub fn check_observed_order(previous: Option<f64>, e: f64, min: f64) -> Option<f64> {
    if let Some(coarse) = previous {
        let order = (coarse / e).log2();
        println!("  observed order {order:.3}");
        assert!(order >= min, "order {order}");
    }
    Some(e)
}
