//! The models of the dt_max tests: cubic-kernel lattices in vacuum, and a small TMz
//! Yee scene.

use sph_op::kernel::KernelKind;
use sph_op::particles::{Arrangement, Layout, Polarization};
use sph_op::simulation::Model;
use std::time::Instant;

/// The `layout` lattice of `cells` (spacing 1 m, origin 0) in vacuum, assembled with
/// the cubic kernel at b/Δx = `b`.
pub fn lattice_model(pol: Polarization, layout: Layout, cells: &[usize], b: f64) -> Model {
    periodic_lattice_model(pol, layout, cells, &vec![false; cells.len()], b)
}

/// [`lattice_model`] with the axes where `periodic` is true periodic.
#[allow(dead_code)] // not every test binary including this file uses it
pub fn periodic_lattice_model(
    pol: Polarization,
    layout: Layout,
    cells: &[usize],
    periodic: &[bool],
    b: f64,
) -> Model {
    let origin = vec![0.0; cells.len()];
    let arr = Arrangement::periodic_lattice(layout, pol, cells, 1.0, &origin, periodic).unwrap();
    Model::assemble(
        arr,
        KernelKind::Cubic,
        b,
        sph_op::maxwell::Medium::vacuum(),
        0.0,
        Instant::now(),
    )
}

/// A TMz Yee model of 24 × 20 cells of 0.05 m with a probe, one step, and the scene
/// text `body` (kernel, jitter, boundary or object keys) added to its `[domain]`.
pub fn small_tmz_model(body: &str) -> Model {
    let text = format!(
        "[domain]\npolarization = \"tmz\"\nlayout = \"yee\"\nsize = [1.2, 1.0]\ndx = 0.05\n\
         {body}\n[time]\nsteps = 1\n[[probe]]\ncomponent = \"Ez\"\nposition = [0.3, 0.3]\n"
    );
    let s = sph_op::scene::parse_scene(&text, "test", std::path::Path::new(".")).expect("scene");
    Model::build(&s).expect("model")
}
