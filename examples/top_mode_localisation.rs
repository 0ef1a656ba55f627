//! Where the largest eigenvalue of K = −C_HE C_EH sits on a jittered periodic patch:
//! the diagnostic behind the dt_max collapse of the global correction under jitter.
//!
//! ```text
//! cargo run --release --example top_mode_localisation
//! ```
//! A TMz 20² Yee patch periodic along x and y (b = 0.8 Δx, nominal volumes) jittered
//! by 0–30 % is corrected with the global correction; K's top eigenpair comes from the
//! dense symmetric eigensolver on `G Gᵀ`, `G = M_E^{1/2} C_EH M_H^{−1/2}`. Printed per
//! case: λ_max in units of (c dt/Δx)² (Yee: 8), c·dt_max/Δx = 2/√λ_max, and the
//! participation ratio `(Σ v_i²)² / Σ v_i⁴` of the top eigenvector (the number of Ez
//! particles it occupies: 400 for a lattice plane wave, about 1 for a mode on one
//! particle), with the particle where it peaks and that particle's distance to the
//! nearest H particle.

use faer::Side;
use sph_op::operator::sparse_to_dense;
use sph_op::particles::Component;
use sph_op::scene::parse_scene;
use sph_op::simulation::Model;
use sph_op::units::C0;
use std::path::Path;

const DX: f64 = 0.1;

fn patch(jitter: f64, objective: &str) -> Model {
    let text = format!(
        "name = \"periodic_patch\"\n[domain]\npolarization = \"tmz\"\nlayout = \"yee\"\n\
         jitter = {jitter}\nsize = [2.0, 2.0]\ndx = {DX}\nvolumes = \"nominal\"\n\
         [boundary]\nx = \"periodic\"\ny = \"periodic\"\n[kernel]\nname = \"cubic\"\n\
         b = 0.8\ncorrection = \"global\"\ncorrection_objective = \"{objective}\"\n\
         [time]\nduration = 1e-9\ncourant = 0.9\n"
    );
    let scene = parse_scene(&text, "<patch>", Path::new(".")).expect("scene parses");
    Model::build(&scene).expect("model builds")
}

fn main() {
    for objective in ["compact", "sph"] {
        for jitter in [0.0, 0.1, 0.2, 0.3] {
            let m = patch(jitter, objective);
            let (ew, hw) = m.energy_weights();
            let mut g = sparse_to_dense(&m.operators.c_eh);
            for i in 0..g.nrows() {
                for j in 0..g.ncols() {
                    g[(i, j)] *= (ew[i] / hw[j]).sqrt();
                }
            }
            let gram = &g * g.transpose();
            let eig = gram
                .self_adjoint_eigen(Side::Lower)
                .expect("symmetric eigensolver");
            let n = gram.nrows();
            let unit = (C0 * m.operators.dt / DX).powi(2);
            let top = eig.S()[n - 1] / unit;
            let v: Vec<f64> = (0..n).map(|i| eig.U()[(i, n - 1)]).collect();
            let participation = v.iter().map(|x| x * x).sum::<f64>().powi(2)
                / v.iter().map(|x| x.powi(4)).sum::<f64>();
            let peak = (0..n)
                .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
                .expect("a particle");
            let arr = &m.arrangement;
            let p = arr.sets[arr.set_of(Component::Ez)].position(peak);
            let nearest_h = [Component::Hx, Component::Hy]
                .iter()
                .flat_map(|&c| {
                    let set = &arr.sets[arr.set_of(c)];
                    (0..set.len()).map(move |k| set.position(k))
                })
                .map(|q| {
                    let d = arr.periodicity.displacement(q, p, 2);
                    d[0].hypot(d[1])
                })
                .fold(f64::INFINITY, f64::min);
            println!(
                "{objective:>7} jitter {jitter:.1}: λ_max {top:8.3} (Yee 8), c·dt_max/Δx {:.3}, \
                 top mode on {participation:5.1} of {n} Ez particles, peak at ({:.2}, {:.2}) m, \
                 nearest H {:.2} Δx",
                2.0 / top.sqrt(),
                p[0],
                p[1],
                nearest_h / DX
            );
        }
    }
}
