//! A 1-D plane wave (TF/SF) on a dielectric slab between PMLs: reflection and
//! transmission from the running DFT against the Fresnel coefficients.

use num_complex::Complex64;
use sph_op::particles::Component;
use sph_op::reference::FresnelSlab;
use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
use std::path::Path;

const C0: f64 = 299_792_458.0;
const FRONT: f64 = 2.5025;
const THICKNESS: f64 = 0.5;
const FREQUENCIES: [f64; 3] = [100e6, 150e6, 200e6];

#[test]
fn slab_reflection_and_transmission_match_fresnel() {
    let text = format!(
        r#"
[domain]
polarization = "1d"
size = [6.0]
dx = 0.005
[kernel]
b = "auto"
[time]
duration = 200e-9
courant = 0.99
[boundary]
z = "pml"
[boundary.pml]
layers = 100
[[object]]
shape = "rectangle"
center = [{c}]
size = [{THICKNESS}]
eps_r = 4.0
[[source]]
component = "Ex"
type = "plane_wave"
position = [{FRONT}]
total_field_box = [[1.0], [5.0]]
profile = {{ kind = "modulated_gaussian", frequency = 150e6, width = 3e-9 }}
[[dft]]
frequencies = [{f0:e}, {f1:e}, {f2:e}]
components = ["Ex"]
"#,
        c = FRONT + 0.5 * THICKNESS,
        f0 = FREQUENCIES[0],
        f1 = FREQUENCIES[1],
        f2 = FREQUENCIES[2],
    );
    let scene = parse_scene(&text, "<test>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("builds");
    sim.run(&RunOptions::default()).expect("runs");
    let slab = FresnelSlab::new(4.0, 1.0, THICKNESS, FRONT).expect("slab");
    let blk = sim.stepper.operators().e_blocks[0];
    let set = &sim.arrangement.sets[blk.set];
    let at = |z: f64| set.nearest([z, 0.0, 0.0]).expect("particle");
    let (zl, zr) = (0.8, 4.0);
    let (il, ir) = (at(zl), at(zr));
    let (zl, zr) = (set.position(il)[0], set.position(ir)[0]);
    for (k, f) in FREQUENCIES.iter().enumerate() {
        let values = sim.dft.values(Component::Ex, k).expect("channel");
        let k0 = 2.0 * std::f64::consts::PI * f / C0;
        // Left of the box only the reflected wave is stored (scattered field); right of
        // the slab, inside the box, the transmitted total field.
        let reflected = slab.field(zl, k0) - Complex64::from_polar(1.0, k0 * (zl - FRONT));
        let transmitted = slab.field(zr, k0);
        let (er, et) = (
            (values[il] - reflected).norm(),
            (values[ir] - transmitted).norm(),
        );
        println!(
            "{:.0} MHz: |r| {:.6} (Fresnel {:.6}), |t| {:.6} (Fresnel {:.6}); complex error r {er:.2e}, t {et:.2e}",
            f / 1e6,
            values[il].norm(),
            slab.reflection(k0).norm(),
            values[ir].norm(),
            slab.transmission(k0).norm()
        );
        assert!(
            er < 1e-3 && et < 1e-3,
            "{f} Hz: r error {er:e}, t error {et:e}"
        );
    }
}
