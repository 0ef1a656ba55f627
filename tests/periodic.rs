//! Periodic boundaries (`[boundary] x = "periodic"`): lattices without the duplicated
//! end node, minimum-image neighbour search, assembly without boundary rows, a pulse
//! that travels once round a ring and comes back, and the refused inputs.

use sph_op::kernel::CubicSpline;
use sph_op::neighbours::{brute_force_pairs_periodic, neighbour_pairs_periodic};
use sph_op::operator::{sph_volumes, sph_volumes_periodic};
use sph_op::particles::{jitter, ParticleSet, Periodicity};
use sph_op::scene::parse_scene;
use sph_op::simulation::Simulation;
use sph_op::units::C0;
use sph_op::Error;
use std::f64::consts::PI;
use std::path::Path;

/// Runs `f` on a one-thread rayon pool (the 1-D rings are tiny; see tests/stability.rs).
fn serial<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool")
        .install(f)
}

fn simulation(text: &str) -> Simulation {
    let scene = parse_scene(text, "<test>", Path::new(".")).expect("scene parses");
    Simulation::new(scene).expect("simulation builds")
}

/// The key and reason of the scene error `text` (parsed in `dir`) must produce, from
/// parsing or from building the simulation.
fn scene_error(text: &str, dir: &Path) -> (String, String) {
    let err = match parse_scene(text, "<test>", dir) {
        Err(e) => e,
        Ok(scene) => match Simulation::new(scene) {
            Err(e) => e,
            Ok(_) => panic!("scene was accepted:\n{text}"),
        },
    };
    match err {
        Error::Scene { key, reason } => (key, reason),
        other => panic!("expected a scene error, got {other:?}"),
    }
}

/// A 1-D ring of `cells` cells of Δx = `dx` (periodic in z) holding a Gaussian pulse
/// `exp(−((z − L/2)/w)²)` travelling in +z, stepped with the fixed `dt`.
fn ring_scene(cells: usize, dx: f64, width: f64, b: &str, dt: f64, steps: usize) -> String {
    let length = cells as f64 * dx;
    format!(
        r#"
[domain]
polarization = "1d"
size = [{length}]
dx = {dx}
[boundary]
z = "periodic"
[kernel]
b = {b}
[time]
steps = {steps}
dt = {dt:e}
[initial]
center = {center}
width = {width}
"#,
        center = length / 2.0
    )
}

fn rel_l2(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

/// Relative L2 change of a Gaussian `exp(−(z/w)²)` on a ring of length L after one
/// period T = L/c under the Yee scheme. The ring's modes k_m = 2πm/L are exact
/// eigenmodes of the periodic Yee operator; each advances with the numerical
/// frequency of the non-periodic Yee dispersion relation (Taflove & Hagness,
/// *Computational Electrodynamics*, 3rd ed., eq. 4.15 in 1-D)
///
/// ```text
/// ω(k) = (2/dt) asin((c dt/Δx) sin(kΔx/2)),   φ_m = (ω(k_m) − c k_m) T,
/// ```
/// and the Gaussian's amplitudes are ĝ(k) ∝ exp(−k²w²/4), so
/// `err² = Σ_m ĝ_m² |1 − e^{iφ_m}|² / Σ_m ĝ_m²` (m up to the Nyquist index).
fn yee_ring_prediction(cells: usize, dx: f64, width: f64, dt: f64) -> f64 {
    let length = cells as f64 * dx;
    let period = length / C0;
    let (mut num, mut den) = (0.0, 0.0);
    for m in -(cells as i64 / 2)..=(cells as i64 / 2) {
        let k = 2.0 * PI * m as f64 / length;
        let g2 = (-(k * width).powi(2) / 2.0).exp();
        let omega = 2.0 / dt * ((C0 * dt / dx) * (k * dx / 2.0).sin()).asin();
        let phi = (omega - C0 * k) * period;
        num += g2 * (2.0 - 2.0 * phi.cos());
        den += g2;
    }
    (num / den).sqrt()
}

/// After exactly one period L/c the pulse is back where it started: the change is the
/// Yee phase error of the ring's modes and nothing else (no boundary, no reflection),
/// and the discrete energy is conserved to rounding over ten periods.
#[test]
fn a_pulse_travels_once_round_the_ring_and_returns() {
    serial(|| {
        let (cells, dx, width) = (400, 0.01, 0.25); // 25 particles per width
        let steps = 2 * cells; // c dt = Δx/2
        let length = cells as f64 * dx;
        let dt = length / (C0 * steps as f64);
        let mut sim = simulation(&ring_scene(cells, dx, width, "\"auto\"", dt, steps));
        assert_eq!(sim.stepper.e().len(), cells, "no duplicated end node");
        assert_eq!(sim.stepper.h().len(), cells);
        let (e0, h0) = (sim.stepper.e().to_vec(), sim.stepper.h().to_vec());
        for _ in 0..steps {
            sim.stepper.step().expect("step");
        }
        let (err_e, err_h) = (rel_l2(sim.stepper.e(), &e0), rel_l2(sim.stepper.h(), &h0));
        let predicted = yee_ring_prediction(cells, dx, width, dt);
        println!(
            "one period ({steps} steps): rel L2 E {err_e:.4e}, H {err_h:.4e}, Yee prediction {predicted:.4e}"
        );
        assert!(err_e < 2e-2 && err_h < 2e-2, "E {err_e:e}, H {err_h:e}");
        for err in [err_e, err_h] {
            assert!(
                (err / predicted - 1.0).abs() < 0.05,
                "measured {err:e} vs Yee phase error {predicted:e}"
            );
        }
        // Ten more periods: U^n conserved.
        let mut u0 = None;
        let mut worst = 0.0f64;
        for n in 0..10 * steps {
            let u = sim.stepper.step_with_energy().expect("step");
            let u0 = *u0.get_or_insert(u);
            worst = worst.max((u - u0).abs() / u0);
            assert!(worst <= 1e-12, "step {n}: energy drift {worst:e}");
        }
        println!(
            "energy: max |U − U0|/U0 over {} steps = {worst:.3e}",
            10 * steps
        );
    })
}

/// On a ring of N (even) E nodes and N H centres the nearest-neighbour operator is the
/// circulant central difference, `−C_HE C_EH = (c dt/Δx)² circ(−1, 2, −1)`, whose
/// largest eigenvalue is exactly 4 (the mode (−1)^i): c dt_max = Δx, the Yee limit
/// of the unbounded line (the cut line is slightly above it, tests/stability.rs).
#[test]
fn nearest_neighbour_ring_has_exactly_the_yee_limit() {
    let (cells, dx) = (200, 0.05);
    let dt = 0.5 * dx / C0;
    let sim = simulation(&ring_scene(cells, dx, 0.5, "\"auto\"", dt, 1));
    let ops = sim.stepper.operators();
    assert_eq!(ops.c_eh.rows(), cells);
    let scale = ops.dt / (sph_op::units::EPS0 * dx);
    for i in 0..cells {
        let row = ops.c_eh.outer_view(i).expect("row");
        assert_eq!(row.nnz(), 2, "row {i}");
        for (j, &v) in row.iter() {
            // E node i sees H_{i−½} (column i − 1 mod N) with +, H_{i+½} (column i)
            // with −; node 0 sees H_{N−½} across the face.
            let want = if (j + 1) % cells == i { scale } else { -scale };
            assert!(
                (v - want).abs() <= 1e-9 * scale,
                "C_EH[{i}, {j}] = {v:e}, central difference {want:e}"
            );
        }
    }
    let ratio = sim.stability.dt_max * C0 / dx;
    println!(
        "ring: dt_max c/dx = {ratio:.12} ({}, {} iterations)",
        sim.stability.method, sim.stability.iterations
    );
    assert!((ratio - 1.0).abs() <= 1e-9, "dt_max c/dx = {ratio}");
}

fn tmz_scene(boundary: &str, b: &str) -> String {
    format!(
        r#"
[domain]
polarization = "tmz"
size = [2.0, 1.6]
dx = 0.1
{boundary}
[kernel]
b = {b}
[time]
steps = 1
"#
    )
}

/// 2-D TMz periodic in x and y: every row of every term is interior, and the
/// consistency residuals (8) and (9) on all rows equal the interior values of the cut
/// box (the same lattice sums, only reached across the faces).
#[test]
fn tmz_periodic_in_both_axes_has_only_interior_rows() {
    for b in ["1.0", "1.3", "1.7"] {
        let cut = simulation(&tmz_scene("", b));
        let ring = simulation(&tmz_scene(
            "[boundary]\nx = \"periodic\"\ny = \"periodic\"",
            b,
        ));
        let (cut_r, ring_r) = (cut.report.expect("report"), ring.report.expect("report"));
        assert_eq!(ring.arrangement.set_of(sph_op::particles::Component::Ez), 0);
        assert_eq!(
            ring.arrangement.sets[0].len(),
            20 * 16,
            "Ez nodes, no end row"
        );
        for (c, p) in cut_r.terms.iter().zip(&ring_r.terms) {
            assert_eq!(c.term, p.term);
            let rows = p.grad1.interior_rows;
            println!(
                "b = {b}: {}: {rows} interior / {} boundary rows; (9) periodic max {:.6e}, cut interior max {:.6e} ({} rows), cut boundary max {:.3e}",
                p.term, p.grad1.boundary_rows, p.grad1.interior_max, c.grad1.interior_max, c.grad1.interior_rows, c.grad1.boundary_max
            );
            assert_eq!(p.grad0.boundary_rows, 0, "{}", p.term);
            assert_eq!(p.grad1.boundary_rows, 0, "{}", p.term);
            assert!(rows >= 16 * 20, "{}: {rows} rows", p.term);
            assert!(c.grad1.interior_rows > 0 && c.grad1.boundary_rows > 0);
            // Rounding of ~30 terms of order one.
            assert!(
                (p.grad1.interior_max - c.grad1.interior_max).abs() <= 1e-12,
                "{}: (9) {:e} vs cut interior {:e}",
                p.term,
                p.grad1.interior_max,
                c.grad1.interior_max
            );
            // The cut box's interior rows are translates of one another, so the RMS
            // over every periodic row equals theirs only if every row has that value.
            assert!(
                (p.grad1.interior_rms - c.grad1.interior_rms).abs() <= 1e-12,
                "{}: (9) RMS {:e} vs cut interior {:e}",
                p.term,
                p.grad1.interior_rms,
                c.grad1.interior_rms
            );
            assert!(
                p.grad0.interior_max <= 1e-12,
                "{}: (8) {:e}",
                p.term,
                p.grad0.interior_max
            );
        }
    }
}

/// Every row of the periodic Yee operator holds the same values at the same (wrapped)
/// column offsets: the operator is a circulant in each axis. Nearest neighbours only
/// (`b = "auto"`) and a wider support.
#[test]
fn periodic_yee_operator_is_translation_invariant() {
    for b in ["\"auto\"", "1.2"] {
        translation_invariant(b);
    }
}

fn translation_invariant(b: &str) {
    let sim = simulation(&tmz_scene(
        "[boundary]\nx = \"periodic\"\ny = \"periodic\"",
        b,
    ));
    let ops = sim.stepper.operators();
    let arr = &sim.arrangement;
    let per = arr.periodicity;
    for (name, m, rows_of, cols_of) in [
        ("C_EH", &ops.c_eh, &ops.e_blocks, &ops.h_blocks),
        ("C_HE", &ops.c_he, &ops.h_blocks, &ops.e_blocks),
    ] {
        for rb in rows_of.iter() {
            let target = &arr.sets[rb.set];
            // (offset to the neighbour, source component, value), sorted.
            let pattern = |i: usize| -> Vec<(i64, i64, usize, f64)> {
                let p = target.position(i);
                let mut v: Vec<(i64, i64, usize, f64)> = m
                    .outer_view(rb.offset + i)
                    .expect("row")
                    .iter()
                    .map(|(j, &val)| {
                        let cb = cols_of
                            .iter()
                            .position(|c| j >= c.offset && j < c.offset + c.len)
                            .expect("column block");
                        let src = &arr.sets[cols_of[cb].set];
                        let d = per.displacement(src.position(j - cols_of[cb].offset), p, 2);
                        (
                            (d[0] / 0.05).round() as i64,
                            (d[1] / 0.05).round() as i64,
                            cb,
                            val,
                        )
                    })
                    .collect();
                v.sort_by_key(|a| (a.0, a.1, a.2));
                v
            };
            let first = pattern(0);
            assert!(!first.is_empty());
            let scale = first.iter().fold(0.0f64, |s, e| s.max(e.3.abs()));
            for i in 1..rb.len {
                let row = pattern(i);
                assert_eq!(
                    row.len(),
                    first.len(),
                    "{name} {} row {i}",
                    rb.component.name()
                );
                for (a, b) in row.iter().zip(&first) {
                    assert_eq!((a.0, a.1, a.2), (b.0, b.1, b.2), "{name} row {i}");
                    assert!(
                        (a.3 - b.3).abs() <= 1e-13 * scale,
                        "{name} {} row {i}: {} vs {}",
                        rb.component.name(),
                        a.3,
                        b.3
                    );
                }
            }
        }
    }
}

/// The cell list with wrapped cells finds exactly the minimum-image pairs of the brute
/// force, for periods from just above 2R (one or two cells per axis) upwards.
#[test]
fn periodic_cell_list_matches_brute_force() {
    let dx = 0.1;
    for (nx, ny, radius) in [(7, 5, 0.3f64), (40, 3, 0.15), (12, 12, 0.6), (5, 9, 0.25)] {
        let (lx, ly) = (nx as f64 * dx, ny as f64 * dx);
        let mut coords = (Vec::new(), Vec::new());
        for j in 0..ny {
            for i in 0..nx {
                coords.0.push(1.0 + i as f64 * dx);
                coords.1.push(-0.5 + (j as f64 + 0.5) * dx);
            }
        }
        let n = coords.0.len();
        let set = ParticleSet::new(vec![coords.0, coords.1], vec![dx * dx; n]);
        for (periods, what) in [
            ([Some(lx), Some(ly)], "xy"),
            ([Some(lx), None], "x"),
            ([None, Some(ly)], "y"),
        ] {
            let per = Periodicity::new(&[1.0, -0.5], &periods);
            let mut moved = jitter(&set, 0.45, dx, 7);
            per.wrap_set(&mut moved);
            for a in 0..2 {
                if let Some(l) = per.period(a) {
                    let o = per.origin(a);
                    assert!(moved.axis(a).iter().all(|&x| x >= o && x < o + l));
                }
            }
            let r = radius.min(0.5 * lx.min(ly));
            for s in [&set, &moved] {
                let fast = neighbour_pairs_periodic(s, s, r, per);
                let slow = brute_force_pairs_periodic(s, s, r, per);
                assert_eq!(fast, slow, "{nx}x{ny}, R = {r}, periodic {what}");
            }
        }
    }
}

/// On a periodic lattice every SPH volume equals the interior volume of the cut lattice.
#[test]
fn sph_volumes_of_a_periodic_lattice_have_no_edge() {
    let (n, dx) = (30, 0.1);
    let set = ParticleSet::new(vec![(0..n).map(|i| i as f64 * dx).collect()], vec![dx; n]);
    let per = Periodicity::new(&[0.0], &[Some(n as f64 * dx)]);
    let cut = sph_volumes(&set, &CubicSpline, 1.3 * dx);
    let ring = sph_volumes_periodic(&set, &CubicSpline, 1.3 * dx, per);
    let interior = cut.volumes()[n / 2];
    assert!(
        (cut.volumes()[0] - interior).abs() > 1e-3 * dx,
        "the cut end differs"
    );
    for (i, v) in ring.volumes().iter().enumerate() {
        assert!(
            (v - interior).abs() <= 1e-14,
            "V[{i}] = {v} vs interior {interior}"
        );
    }
}

/// Jittered particles on a periodic axis are wrapped into the period, and the global
/// correction leaves no row free there.
#[test]
fn jittered_ring_is_wrapped_and_fully_corrected() {
    let mut text = ring_scene(80, 0.05, 0.4, "1.3", 1e-11, 1);
    text = text.replace("[boundary]", "jitter = 0.3\nseed = 3\n[boundary]");
    text = text.replace("b = 1.3", "b = 1.3\ncorrection = \"global\"");
    let sim = simulation(&text);
    for set in &sim.arrangement.sets {
        assert!(set.axis(0).iter().all(|&z| (0.0..4.0).contains(&z)));
        assert_eq!(set.len(), 80);
    }
    let g = sim.global_correction.expect("global correction ran");
    println!("{g:?}");
    assert_eq!(g.free_rows, 0);
    assert_eq!(g.constrained_rows, 80);
    assert_eq!(g.constrained_columns, 80);
    // The bound of tests/global_correction.rs.
    assert!(g.row_residual <= 1e-9 && g.column_residual <= 1e-9, "{g:?}");
    assert!(sim.stability.dt_max.is_finite() && sim.stability.dt_max > 0.0);
}

#[test]
fn bad_periodic_inputs_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let one_d = |boundary: &str| {
        ring_scene(40, 0.05, 0.2, "1.0", 1e-11, 1).replace("z = \"periodic\"", boundary)
    };
    let two_d = |boundary: &str| tmz_scene(&format!("[boundary]\n{boundary}"), "1.0");
    let cases: Vec<(String, &str, &str)> = vec![
        (two_d("x = [\"periodic\", \"pec\"]"), "boundary.x", "both"),
        (two_d("y = [\"pmc\", \"periodic\"]"), "boundary.y", "both"),
        (two_d("x = [\"periodic\", \"pml\"]"), "boundary.x", "pml"),
        (one_d("z = [\"pml\", \"periodic\"]"), "boundary.z", "pml"),
        (one_d("y = \"periodic\""), "boundary.y", "no y axis"),
        (one_d("x = \"periodic\""), "boundary.x", "no x axis"),
        (two_d("z = \"periodic\""), "boundary.z", "no z axis"),
        // 6 cells of 0.05 m against a support radius 2·1.6·0.05 = 0.16 m.
        (
            ring_scene(6, 0.05, 0.05, "1.6", 1e-11, 1),
            "domain.size[0]",
            "kernel.b",
        ),
        (
            tmz_scene("[boundary]\ny = \"periodic\"", "1.0").replace("1.6]", "0.3]"),
            "domain.size[1]",
            "twice the kernel support",
        ),
    ];
    for (text, key, words) in cases {
        let (k, reason) = scene_error(&text, dir.path());
        println!("{k}: {reason}");
        assert_eq!(k, key, "{reason}");
        assert!(reason.contains(words), "`{words}` not in: {reason}");
    }
    // Other face kinds parse (a PML thin enough for the 1.6 m axis).
    for ok in [
        "x = \"pec\"\ny = [\"pmc\", \"pml\"]\n[boundary.pml]\nlayers = 2",
        "x = \"periodic\"\ny = \"pml\"\n[boundary.pml]\nlayers = 2",
    ] {
        parse_scene(&two_d(ok), "<test>", dir.path()).expect("parses");
    }
}

/// Particles from a file must lie in the period cell [origin, origin + L) of a periodic
/// axis: the end point is the image of the origin.
#[test]
fn file_particles_outside_the_period_name_domain_particles() {
    let dir = tempfile::tempdir().unwrap();
    let scene = |file: &str| {
        format!(
            r#"
[domain]
polarization = "1d"
size = [1.0]
dx = 0.05
particles = "{file}"
[boundary]
z = "periodic"
[kernel]
b = 1.0
[time]
steps = 1
"#
        )
    };
    let write = |name: &str, last: usize| {
        let text: String = std::iter::once("z\n".to_string())
            .chain((0..=last).map(|i| format!("{}\n", i as f64 * 0.05)))
            .collect();
        std::fs::write(dir.path().join(name), text).unwrap();
    };
    write("inside.csv", 19);
    write("end.csv", 20);
    let ok = parse_scene(&scene("inside.csv"), "<test>", dir.path()).expect("parses");
    let sim = Simulation::new(ok).expect("builds");
    assert_eq!(sim.arrangement.sets[0].len(), 20);
    assert!(sim.arrangement.periodicity.is_periodic(0));
    let (key, reason) = scene_error(&scene("end.csv"), dir.path());
    println!("{key}: {reason}");
    assert_eq!(key, "domain.particles");
    assert!(
        reason.contains("particle 20") && reason.contains("period"),
        "{reason}"
    );
}
