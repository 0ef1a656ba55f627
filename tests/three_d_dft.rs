//! A 3-D plane wave (TF/SF, E ∥ z, travelling along +x) on a dielectric slab in a
//! thin guide that carries it as a TEM wave: PEC faces normal to z hold only Ex and
//! Ey (zero in the wave), the y axis is periodic (a PMC face is refused on the Yee
//! layout, which puts no tangential H on it), CPML closes both x ends, and the
//! total-field box spans y and z. The running DFT of Ez at three frequencies is
//! compared with the exact field of the slab (Fresnel coefficients with all multiple
//! reflections) on every Ez particle, at Δx = 25 and 12.5 mm (30 and 60 particles per
//! wavelength in the slab at 200 MHz).
//! The time step is the 3-D one (Courant number c Δt/Δx ≈ 0.99/√3 along x), so the
//! error is the Yee phase slip of the wave along x, second order in Δx.

use num_complex::Complex64;
use sph_op::particles::Component;
use sph_op::reference::FresnelSlab;
use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
use sph_op::units::C0;
use std::path::Path;

const EPS_R: f64 = 4.0;
const THICKNESS: f64 = 0.5;
const LENGTH: f64 = 4.0;
const PML_LAYERS: usize = 16;
const BOX: [f64; 2] = [0.6, 3.4];
const FREQUENCIES: [f64; 3] = [100e6, 150e6, 200e6];
/// Where r and t are read: in the scattered field before the box, and in the total
/// field behind the slab.
const READ_R: f64 = 0.45;
const READ_T: f64 = 3.0;

/// Errors of one run at one frequency.
struct SlabErrors {
    frequency: f64,
    r: Complex64,
    t: Complex64,
    r_error: f64,
    t_error: f64,
    /// max |F − F_exact| over every Ez particle between the PMLs (all of y and z).
    field_error: f64,
    /// The phase slip of the Yee scheme along the longest path of the run
    /// ([`phase_slip`]), the size the field error is expected to have.
    slip: f64,
}

/// Discrete wavenumber of the Yee scheme for a wave along a lattice axis in a medium
/// of speed `c`: `sin(ωΔt/2)/(cΔt) = sin(k̃Δx/2)/Δx` (Taflove & Hagness, 3rd ed.,
/// §4.6, the 3-D relation with k̃_y = k̃_z = 0).
fn yee_wavenumber(omega: f64, c: f64, dx: f64, dt: f64) -> f64 {
    2.0 / dx * (dx / (c * dt) * (0.5 * omega * dt).sin()).asin()
}

/// |k̃ − k| summed along the longest path a wave of the run travels before it is
/// read: from the upstream face of the box to the slab, once through it, and on to the
/// downstream face of the box or, reflected, back to the PML (whichever is longer).
/// The field the scheme carries lags the exact one by this phase, times an amplitude
/// |r| or |t| ≤ 1, plus what the multiple reflections add.
fn phase_slip(omega: f64, dx: f64, dt: f64, front: f64) -> f64 {
    let n = EPS_R.sqrt();
    let slip = |c: f64| (yee_wavenumber(omega, c, dx, dt) - omega / c).abs();
    let pml = PML_LAYERS as f64 * dx;
    let back = front + THICKNESS;
    let vacuum = (front - BOX[0]) + (front - pml).max(BOX[1] - back);
    slip(C0) * vacuum + slip(C0 / n) * THICKNESS
}

/// The slab front face between two Ez node planes, so no Ez cell is cut.
fn front(dx: f64) -> f64 {
    1.75 + 0.5 * dx
}

fn slab_run(dx: f64) -> Vec<SlabErrors> {
    let (ly, lz) = (2.0 * dx, 2.0 * dx);
    let front = front(dx);
    let text = format!(
        r#"
[domain]
polarization = "3d"
layout = "yee"
size = [{LENGTH}, {ly}, {lz}]
dx = {dx}
[kernel]
b = "auto"
[time]
duration = 100e-9
courant = 0.99
[boundary]
x = "pml"
y = "periodic"
z = "pec"
[boundary.pml]
layers = {PML_LAYERS}
[[object]]
shape = "box"
center = [{cx}, {cy}, {cz}]
size = [{THICKNESS}, {sy}, {sz}]
eps_r = {EPS_R}
[[source]]
component = "Ez"
type = "plane_wave"
position = [{front}, {cy}, {cz}]
angle = 0.0
total_field_box = [[{b0}, {ylo}, {zlo}], [{b1}, {yhi}, {zhi}]]
profile = {{ kind = "modulated_gaussian", frequency = 150e6, width = 3e-9 }}
[[dft]]
frequencies = [{f0:e}, {f1:e}, {f2:e}]
components = ["Ez"]
"#,
        cx = front + 0.5 * THICKNESS,
        cy = 0.5 * ly,
        cz = 0.5 * lz,
        sy = 3.0 * ly,
        sz = 3.0 * lz,
        b0 = BOX[0],
        b1 = BOX[1],
        ylo = -dx,
        yhi = ly + dx,
        zlo = -dx,
        zhi = lz + dx,
        f0 = FREQUENCIES[0],
        f1 = FREQUENCIES[1],
        f2 = FREQUENCIES[2],
    );
    let scene = parse_scene(&text, "<test>", Path::new(".")).expect("scene parses");
    let mut sim = Simulation::new(scene).expect("builds");
    sim.run(&RunOptions::default()).expect("runs");
    let slab = FresnelSlab::new(EPS_R, 1.0, THICKNESS, front).expect("slab");
    let blk = *sim
        .stepper
        .operators()
        .e_blocks
        .iter()
        .find(|b| b.component == Component::Ez)
        .expect("Ez block");
    let set = &sim.arrangement.sets[blk.set];
    let at = |x: f64| set.nearest([x, 0.5 * ly, 0.5 * lz]).expect("particle");
    let (ir, it) = (at(READ_R), at(READ_T));
    let pml = PML_LAYERS as f64 * dx;
    let dt = sim.stepper.dt();
    FREQUENCIES
        .iter()
        .enumerate()
        .map(|(k, &f)| {
            let values = sim.dft.values(Component::Ez, k).expect("channel");
            let k0 = 2.0 * std::f64::consts::PI * f / C0;
            // The DFT holds the scattered field outside the box, the total field inside.
            let exact = |x: f64| {
                let total = slab.field(x, k0);
                if !(BOX[0]..=BOX[1]).contains(&x) {
                    total - Complex64::from_polar(1.0, k0 * (x - front))
                } else {
                    total
                }
            };
            let (xr, xt) = (set.position(ir)[0], set.position(it)[0]);
            let r = values[ir] * Complex64::from_polar(1.0, k0 * (xr - front));
            let t = values[it] * Complex64::from_polar(1.0, -k0 * (xt - slab.back()));
            let field_error = (0..set.len())
                .filter(|&i| {
                    let x = set.position(i)[0];
                    x > pml && x < LENGTH - pml
                })
                .map(|i| (values[i] - exact(set.position(i)[0])).norm())
                .fold(0.0, f64::max);
            SlabErrors {
                frequency: f,
                r,
                t,
                r_error: (values[ir] - exact(xr)).norm(),
                t_error: (values[it] - exact(xt)).norm(),
                field_error,
                slip: phase_slip(2.0 * std::f64::consts::PI * f, dx, dt, front),
            }
        })
        .collect()
}

#[test]
fn slab_in_a_tem_guide_matches_fresnel() {
    let coarse = slab_run(0.025);
    let fine = slab_run(0.0125);
    let slab = FresnelSlab::new(EPS_R, 1.0, THICKNESS, 0.0).expect("slab");
    for (c, f) in coarse.iter().zip(&fine) {
        let k0 = 2.0 * std::f64::consts::PI * c.frequency / C0;
        eprintln!(
            "{:.0} MHz: r {:.6} (Fresnel {:.6}), t {:.6} (Fresnel {:.6}); \
             errors dx = 25 mm: r {:.2e}, t {:.2e}, field {:.2e}; \
             dx = 12.5 mm: r {:.2e}, t {:.2e}, field {:.2e}; order {:.2}; \
             Yee phase slip {:.2e} / {:.2e}",
            c.frequency / 1e6,
            f.r,
            slab.reflection(k0),
            f.t,
            slab.transmission(k0),
            c.r_error,
            c.t_error,
            c.field_error,
            f.r_error,
            f.t_error,
            f.field_error,
            (c.field_error / f.field_error).log2(),
            c.slip,
            f.slip
        );
        let order = (c.field_error / f.field_error).log2();
        assert!(
            order > 1.8,
            "{} Hz: the error should be the scheme's, second order: {order:.2}",
            c.frequency
        );
        assert!(
            f.field_error < 1.5 * f.slip,
            "{} Hz: field error {:e} above 1.5 × the Yee phase slip {:e}",
            c.frequency,
            f.field_error,
            f.slip
        );
    }
}
