use sph_op::source::TimeProfile;
use std::f64::consts::PI;
#[test]
fn diag() {
    let g = TimeProfile::Gaussian { width: 1.0, delay: Some(0.0), amplitude: 1.0 };
    let d = TimeProfile::GaussianDerivative { width: 1.0, delay: Some(0.0), amplitude: 1.0 };
    let r = TimeProfile::Ricker { frequency: 1.0, delay: None, amplitude: 1.0 };
    eprintln!("xc gauss {} gd {} ricker a_c {} delay*f {}", g.active_until(), d.active_until(), (r.active_until() - r.delay()) * PI, r.delay());
}
