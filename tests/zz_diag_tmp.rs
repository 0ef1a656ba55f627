use sph_op::reference::LineCurrent2d;
use sph_op::source::{TimeProfile};
use sph_op::units::C0;
#[test]
fn diag() {
    let p = TimeProfile::HalfSine { frequency: 7e6, amplitude: 1.0 };
    let r = 0.3;
    let a = LineCurrent2d::new(0.0, 0.0, &p);
    let b = LineCurrent2d::new(0.0, 0.0, &p).with_tolerance(1e-14).unwrap();
    let span = p.active_until();
    for n in 0..=60 {
        let t = r / C0 + 1.5 * span * n as f64 / 60.0;
        let (x, y) = (a.ez_radial(r, t), b.ez_radial(r, t));
        eprintln!("{n} {x:e} {y:e} {:e}", (x - y) / y.abs().max(1e-300));
    }
}
