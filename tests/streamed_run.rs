//! The streamed build of a run (a plain vacuum lattice, operators streamed straight
//! into stencil storage) against the stored build of the same scene (CSR matrices,
//! then the stepping storage): the same dt_max, consistency reports, fields, probes,
//! errors and summary, bitwise; and the scenes the streamed build does not take go
//! the stored way.

use sph_op::model::Model;
use sph_op::scene::{parse_scene, Scene};
use sph_op::simulation::{streamed_build_refusal, RunOptions, RunSummary, Simulation};
use std::path::Path;

fn scene(text: &str) -> Scene {
    parse_scene(text, "<test>", Path::new(".")).unwrap()
}

/// `value` as JSON with the timings (which differ from run to run) and the summary's
/// `assembly` (which names the path) removed.
fn untimed<T: serde::Serialize>(value: &T) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| !(k.ends_with("_s") || k.ends_with("seconds") || k == "assembly"));
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v = serde_json::to_value(value).unwrap();
    strip(&mut v);
    v
}

/// Runs `text` both ways and asserts they agree bitwise; returns the streamed run's
/// summary.
fn same_both_ways(text: &str) -> RunSummary {
    let s = scene(text);
    assert_eq!(streamed_build_refusal(&s), None, "the scene must stream");
    let mut streamed = Simulation::new(s.clone()).unwrap();
    let mut stored = Simulation::from_model(s.clone(), Model::build(&s).unwrap()).unwrap();
    let (a, b) = (&streamed.stability, &stored.stability);
    assert_eq!(a.dt_max.to_bits(), b.dt_max.to_bits(), "dt_max");
    assert_eq!(a.method, b.method);
    assert_eq!(
        a.skew_defect.to_bits(),
        b.skew_defect.to_bits(),
        "skew defect"
    );
    assert_eq!(
        untimed(&streamed.report),
        untimed(&stored.report),
        "assembly report"
    );
    assert_eq!(
        untimed(&streamed.boundary_residuals),
        untimed(&stored.boundary_residuals),
        "boundary residuals"
    );
    assert!(streamed.boundary_residuals.is_some());
    let run_a = streamed.run(&RunOptions::default()).unwrap();
    let run_b = stored.run(&RunOptions::default()).unwrap();
    assert_eq!(run_a.assembly, "streamed");
    assert_eq!(run_b.assembly, "stored");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert!(streamed.stepper.e().iter().any(|v| *v != 0.0), "a field");
    assert_eq!(bits(streamed.stepper.e()), bits(stored.stepper.e()), "E");
    assert_eq!(bits(streamed.stepper.h()), bits(stored.stepper.h()), "H");
    for (p, q) in streamed.probes.iter().zip(&stored.probes) {
        assert_eq!(format!("{:?}", p.weights), format!("{:?}", q.weights));
    }
    assert_eq!(untimed(&run_a), untimed(&run_b));
    run_a
}

#[test]
fn tmz_with_probes_reference_and_dft_is_the_stored_run_bitwise() {
    let s = same_both_ways(
        r#"
name = "streamed_tmz"
[domain]
polarization = "tmz"
size = [4.0, 3.0]
dx = 0.05
[time]
steps = 120
[[source]]
component = "Ez"
type = "current"
position = [2.0, 1.5]
profile = { kind = "ricker", frequency = 3e8 }
[[probe]]
component = "Ez"
position = [2.6, 1.5]
[[probe]]
component = "Hx"
position = [2.2, 1.7]
interpolate = true
[reference]
kind = "line_current"
[[dft]]
frequencies = [3e8]
components = ["Ez"]
"#,
    );
    assert!(s.error.is_some(), "the reference is compared");
}

#[test]
fn tez_1d_and_3d_are_the_stored_run_bitwise() {
    same_both_ways(
        r#"
name = "streamed_tez"
[domain]
polarization = "tez"
size = [3.0, 3.0]
dx = 0.05
[time]
steps = 80
[[source]]
component = "Hz"
type = "hard"
position = [1.5, 1.5]
profile = { kind = "ricker", frequency = 3e8 }
[[probe]]
component = "Ex"
position = [1.9, 1.6]
"#,
    );
    same_both_ways(
        r#"
name = "streamed_1d"
[domain]
polarization = "1d"
layout = "staggered"
size = [20.0]
dx = 0.05
[kernel]
name = "cubic"
b = 0.92
[time]
steps = 200
[initial]
center = 8.0
width = 0.5
"#,
    );
    let s = same_both_ways(
        r#"
name = "streamed_3d"
[domain]
polarization = "3d"
layout = "yee"
size = [1.2, 1.0, 0.8]
dx = 0.05
[time]
steps = 30
active_set = true
[[source]]
component = "Ez"
type = "current"
position = [0.6, 0.5, 0.425]
profile = { kind = "ricker", frequency = 1.5e9 }
[[probe]]
component = "Ez"
position = [0.8, 0.5, 0.425]
[reference]
kind = "dipole"
component = "E"
min_radius = 0.2
"#,
    );
    assert_eq!(s.steps, 30);
}

/// A kernel support past the nearest neighbours (b = 1.3 Δx): no closed form.
const WIDE: &str = r#"
name = "streamed_wide"
[domain]
polarization = "tmz"
size = [2.0, 2.0]
dx = 0.05
[kernel]
name = "cubic"
b = 1.3
[time]
steps = 40
operator_values = "stencil"
[[source]]
component = "Ez"
type = "current"
position = [1.0, 1.0]
profile = { kind = "ricker", frequency = 3e8 }
"#;

#[test]
fn a_wider_kernel_takes_lanczos_on_the_rebuilt_matrices() {
    let sim = Simulation::new(scene(WIDE)).unwrap();
    assert_eq!(sim.stability.method, "lanczos");
    same_both_ways(WIDE);
}

#[test]
fn scenes_the_streamed_build_does_not_take_go_the_stored_way() {
    let base = r#"
name = "stored"
[domain]
polarization = "tmz"
size = [2.0, 2.0]
dx = 0.1
EXTRA_DOMAIN
[time]
steps = 5
EXTRA_TIME
[[source]]
component = "Ez"
type = "current"
position = [1.0, 1.0]
profile = { kind = "ricker", frequency = 3e8 }
EXTRA
"#;
    let cases = [
        ("jitter = 0.1", "", "", "jittered"),
        ("", "operator_values = \"csr\"", "", "CSR"),
        ("", "", "[boundary]\nx = \"pec\"", "PEC"),
        ("", "", "[boundary]\nx = \"periodic\"", "periodic"),
        (
            "",
            "",
            "[[object]]\nshape = \"circle\"\ncenter = [1.0, 1.0]\nradius = 0.3\neps_r = 2.0",
            "objects",
        ),
    ];
    for (domain, time, extra, why) in cases {
        let text = base
            .replace("EXTRA_DOMAIN", domain)
            .replace("EXTRA_TIME", time)
            .replace("EXTRA", extra);
        let s = scene(&text);
        let refusal = streamed_build_refusal(&s).unwrap_or_else(|| panic!("{why}: streamed"));
        assert!(refusal.contains(why), "{why}: {refusal}");
        let mut sim = Simulation::new(s).unwrap();
        let run = sim.run(&RunOptions::default()).unwrap();
        assert_eq!(run.assembly, "stored", "{why}");
    }
}
