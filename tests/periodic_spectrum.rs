//! The low end of the spectrum of K = −C_HE C_EH on a periodic patch: does the global
//! correction add spurious near-zero modes (a known failure of summation-by-parts
//! constructions on point clouds)?
//!
//! A TMz patch periodic along x and y has, on the Ez side, exactly one zero mode (a
//! uniform Ez has no curl) and then the long waves: in units of (c dt/Δx)², the Yee
//! lattice's `4 (sin²(π k/n) + sin²(π l/n))`, four times `4 sin²(π/n)` first. A
//! spurious mode is an eigenvalue below half of that first non-zero one besides the
//! zero mode; the next eight must keep the lattice's values (four at the first, four
//! at twice it) to 10 %. The patch is jittered by 0 / 10 / 20 / 30 % and corrected with the global
//! correction's SPH and compact objectives; the spectrum is the dense one of
//! [`LeapfrogSpectrum`] (symmetric solver: the pair is skew-adjoint by construction).

use sph_op::analysis::LeapfrogSpectrum;
use sph_op::scene::parse_scene;
use sph_op::simulation::Model;
use sph_op::units::C0;
use std::f64::consts::PI;
use std::path::Path;

const CELLS: usize = 20;
const DX: f64 = 0.1;

fn patch(jitter: f64, objective: &str) -> Model {
    let size = CELLS as f64 * DX;
    let text = format!(
        r#"name = "periodic_patch"
[domain]
polarization = "tmz"
layout = "yee"
jitter = {jitter}
size = [{size}, {size}]
dx = {DX}
volumes = "nominal"
[boundary]
x = "periodic"
y = "periodic"
[kernel]
name = "cubic"
b = 0.8
correction = "global"
correction_objective = "{objective}"
[time]
duration = 1e-9
courant = 0.9
"#
    );
    let scene = parse_scene(&text, "<test>", Path::new(".")).expect("scene parses");
    Model::build(&scene).expect("model builds")
}

/// The lowest eigenvalues of K on the Ez side in units of (c dt/Δx)², ascending.
fn low_end(m: &Model, count: usize) -> Vec<f64> {
    let (ew, hw) = m.energy_weights();
    let spec = LeapfrogSpectrum::of(&m.operators, &ew, &hw);
    assert!(spec.converged);
    assert_eq!(spec.method, "symmetric");
    let unit = (C0 * m.operators.dt / DX).powi(2);
    let mut re: Vec<f64> = spec.eigenvalues.iter().map(|z| z.re / unit).collect();
    re.sort_by(f64::total_cmp);
    re.truncate(count);
    re
}

#[test]
fn the_global_correction_adds_no_spurious_near_zero_mode_on_a_periodic_patch() {
    let first = 4.0 * (PI / CELLS as f64).sin().powi(2);
    let continuum = (2.0 * PI / CELLS as f64).powi(2);
    println!(
        "periodic TMz {CELLS}² patch, Ez side, eigenvalues of K in (c dt/Δx)²: Yee's first non-zero {first:.5}, the continuum's {continuum:.5}"
    );
    for objective in ["sph", "compact"] {
        for jitter in [0.0, 0.1, 0.2, 0.3] {
            let m = patch(jitter, objective);
            let g = m.global_correction.as_ref().expect("corrected");
            assert_eq!(g.pinned_rows, 2, "every block of the patch is periodic");
            let low = low_end(&m, 9);
            let spurious = low.iter().filter(|&&l| l < 0.5 * first).count() - 1;
            println!(
                "{objective:>7} jitter {jitter:.1}: residuals {:.1e} / {:.1e}, zero mode {:.1e}, next eight / Yee's first: {}",
                g.row_residual,
                g.column_residual,
                low[0],
                low[1..]
                    .iter()
                    .map(|l| format!("{:.4}", l / first))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            assert!(
                low[0].abs() < 1e-9,
                "{objective} {jitter}: zero mode {}",
                low[0]
            );
            assert_eq!(spurious, 0, "{objective} {jitter}: {low:?}");
            assert!(g.row_residual < 1e-5 && g.column_residual < 1e-5, "{g:?}");
            // The long waves keep the lattice's frequencies: (1, 0)-type modes at
            // Yee's first value, (1, 1)-type at twice it, to 10 %.
            for (l, multiple) in low[1..]
                .iter()
                .zip([1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0])
            {
                let ratio = l / (multiple * first);
                assert!((ratio - 1.0).abs() < 0.1, "{objective} {jitter}: {low:?}");
            }
        }
    }
}
