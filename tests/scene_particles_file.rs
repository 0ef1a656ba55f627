//! Scenes whose particles come from a file (`domain.particles`).

use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
use sph_op::Error;

fn scene_text(file: &str) -> String {
    format!(
        r#"
name = "from_file"
[domain]
polarization = "tmz"
size = [2.0, 2.0]
dx = 0.1
particles = "{file}"
[kernel]
b = 1.0
[time]
steps = 20
[[source]]
component = "Ez"
type = "current"
position = [1.0, 1.0]
profile = {{ kind = "ricker", frequency = 1.5e8 }}
"#
    )
}

fn write_lattice(path: &std::path::Path, n: usize, dx: f64) -> usize {
    let mut text = String::from("x,y\n");
    for j in 0..=n {
        for i in 0..=n {
            // A small deterministic perturbation, so the set is not a lattice.
            let (x, y) = (i as f64 * dx, j as f64 * dx);
            let px = 0.01 * ((i * 7 + j * 3) % 5) as f64 / 5.0;
            text.push_str(&format!("{},{}\n", x + px, y - px));
        }
    }
    std::fs::write(path, text).unwrap();
    (n + 1) * (n + 1)
}

#[test]
fn particles_from_a_csv_file_carry_every_component() {
    let dir = tempfile::tempdir().unwrap();
    let n = write_lattice(&dir.path().join("pts.csv"), 20, 0.1);
    let scene = parse_scene(&scene_text("pts.csv"), "<test>", dir.path()).unwrap();
    let mut sim = Simulation::new(scene).unwrap();
    assert_eq!(sim.arrangement.sets.len(), 1, "one set for E and H");
    assert_eq!(sim.arrangement.sets[0].len(), n);
    let ops = sim.stepper.operators();
    assert_eq!(ops.e_len(), n);
    assert_eq!(ops.h_len(), 2 * n);
    let summary = sim.run(&RunOptions::default()).unwrap();
    assert_eq!(summary.steps, 20);
    assert!(
        sim.stepper.e().iter().any(|v| *v != 0.0),
        "the source drove the field"
    );
    assert!(sim.stepper.e().iter().all(|v| v.is_finite()));
}

#[test]
fn a_missing_or_malformed_particle_file_names_the_key_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let err = parse_scene(&scene_text("missing.csv"), "<test>", dir.path()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, Error::Scene { .. }), "{msg}");
    assert!(
        msg.contains("domain.particles") && msg.contains("missing.csv"),
        "{msg}"
    );

    std::fs::write(dir.path().join("bad.csv"), "x,y\n0.0,abc\n").unwrap();
    let err = parse_scene(&scene_text("bad.csv"), "<test>", dir.path()).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("domain.particles") && msg.contains("bad.csv"),
        "{msg}"
    );
}

#[test]
fn particle_files_refuse_a_staggered_layout() {
    let dir = tempfile::tempdir().unwrap();
    write_lattice(&dir.path().join("pts.csv"), 5, 0.1);
    let text = scene_text("pts.csv").replace("dx = 0.1\n", "dx = 0.1\nlayout = \"yee\"\n");
    let err = parse_scene(&text, "<test>", dir.path()).unwrap_err();
    assert!(err.to_string().contains("domain.layout"), "{err}");
}
