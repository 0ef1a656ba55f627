//! The stepping options that must not change results: the active set and the value
//! dictionary give the same fields as plain stepping; f32 values stay within their
//! rounding.

use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
use std::path::Path;

const SCENE: &str = r#"
name = "modes"
[domain]
polarization = "tmz"
size = [6.0, 6.0]
dx = 0.1
[time]
steps = 60
active_set = ACTIVE
operator_values = "VALUES"
[[source]]
component = "Ez"
type = "current"
position = [3.0, 3.0]
profile = { kind = "ricker", frequency = 1.5e8 }
"#;

fn fields(active: bool, values: &str) -> (Vec<f64>, Vec<f64>) {
    let text = SCENE
        .replace("ACTIVE", if active { "true" } else { "false" })
        .replace("VALUES", values);
    let scene = parse_scene(&text, "<test>", Path::new(".")).unwrap();
    let mut sim = Simulation::new(scene).unwrap();
    sim.run(&RunOptions::default()).unwrap();
    (sim.stepper.e().to_vec(), sim.stepper.h().to_vec())
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

#[test]
fn active_set_gives_the_same_fields_as_full_stepping() {
    let (ef, hf) = fields(false, "f64");
    let (ea, ha) = fields(true, "f64");
    assert!(ef.iter().any(|v| *v != 0.0));
    assert_eq!(ef, ea);
    assert_eq!(hf, ha);
}

#[test]
fn value_dictionary_gives_the_same_fields_as_plain_values() {
    let (ef, hf) = fields(false, "f64");
    for active in [false, true] {
        let (ed, hd) = fields(active, "dictionary");
        assert_eq!(ef, ed, "active set {active}");
        assert_eq!(hf, hd, "active set {active}");
    }
}

#[test]
fn f32_values_stay_within_single_precision_rounding() {
    let (ef, hf) = fields(false, "f64");
    let (e32, h32) = fields(true, "f32");
    let (de, dh) = (rel(&e32, &ef), rel(&h32, &hf));
    assert!(de > 0.0 && de < 1e-6, "E differs by {de:e}");
    assert!(dh > 0.0 && dh < 1e-6, "H differs by {dh:e}");
}

#[test]
fn dictionary_has_few_entries_on_a_lattice() {
    let text = SCENE.replace("ACTIVE", "false").replace("VALUES", "f64");
    let scene = parse_scene(&text, "<test>", Path::new(".")).unwrap();
    let mut sim = Simulation::new(scene).unwrap();
    let rows = (
        sim.stepper.operators().e_len(),
        sim.stepper.operators().h_len(),
    );
    let (ne, nh) = sim.stepper.use_value_dictionary();
    let (ne, nh) = (ne.expect("C_EH pays"), nh.expect("C_HE pays"));
    assert!(
        ne * 8 < rows.0 && nh * 8 < rows.1,
        "{ne}/{} {nh}/{}",
        rows.0,
        rows.1
    );
}
