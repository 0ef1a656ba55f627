//! The stepping options that must not change results: the active set, the stencil
//! storage and the fused step give the same fields as plain CSR stepping; the retired
//! storages are refused with the reason.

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

#[test]
fn active_set_gives_the_same_fields_as_full_stepping() {
    let (ef, hf) = fields(false, "csr");
    let (ea, ha) = fields(true, "csr");
    assert!(ef.iter().any(|v| *v != 0.0));
    assert_eq!(ef, ea);
    assert_eq!(hf, ha);
}

#[test]
fn retired_storages_are_refused_naming_the_key_and_the_reason() {
    for retired in ["f32", "dictionary"] {
        let text = SCENE.replace("ACTIVE", "false").replace("VALUES", retired);
        let err = parse_scene(&text, "<test>", Path::new("."))
            .expect_err("a retired storage must be refused")
            .to_string();
        assert!(err.contains("operator_values"), "{err}");
        assert!(err.contains("retired"), "{err}");
        assert!(err.contains("stencil"), "{err}");
    }
    let text = SCENE.replace("ACTIVE", "false").replace("VALUES", "sparse");
    let err = parse_scene(&text, "<test>", Path::new("."))
        .expect_err("an unknown storage must be refused")
        .to_string();
    assert!(
        err.contains("operator_values") && err.contains("sparse"),
        "{err}"
    );
}

#[test]
fn f64_is_an_alias_of_csr() {
    assert_eq!(fields(false, "f64"), fields(false, "csr"));
}

/// A 1-D pulse with the wide kernel (b = 0.92 Δx) and a hard source.
const SCENE_1D: &str = r#"
name = "modes_1d"
[domain]
polarization = "1d"
layout = "staggered"
size = [30.0]
dx = 0.1
[kernel]
name = "cubic"
b = 0.92
[time]
steps = 80
active_set = ACTIVE
operator_values = "VALUES"
[[source]]
component = "Ex"
type = "hard"
position = [15.0]
profile = { kind = "half_sine", frequency = 7.0e7 }
"#;

/// TEz with a PML on x, PMC walls on y and a dielectric cylinder.
const SCENE_TEZ_PML_WALL_MATERIAL: &str = r#"
name = "modes_tez"
[domain]
polarization = "tez"
layout = "yee"
size = [6.0, 5.0]
dx = 0.1
[kernel]
b = "auto"
[time]
steps = 80
active_set = ACTIVE
operator_values = "VALUES"
[boundary]
x = "pml"
y = "pmc"
[boundary.pml]
layers = 8
[[object]]
shape = "circle"
center = [3.6, 2.5]
radius = 0.7
eps_r = 4.0
[[source]]
component = "Hz"
type = "current"
position = [2.0, 2.4]
profile = { kind = "ricker", frequency = 3.0e8 }
"#;

/// TMz with PMLs on both axes and a dielectric square-ish cylinder (Ez).
const SCENE_TMZ_PML_MATERIAL: &str = r#"
name = "modes_tmz_pml"
[domain]
polarization = "tmz"
layout = "yee"
size = [5.0, 5.0]
dx = 0.1
[kernel]
b = "auto"
[time]
steps = 80
active_set = ACTIVE
operator_values = "VALUES"
[boundary]
x = "pml"
y = "pml"
[boundary.pml]
layers = 8
[[object]]
shape = "circle"
center = [2.9, 2.5]
radius = 0.6
eps_r = 3.0
[[source]]
component = "Ez"
type = "current"
position = [1.8, 2.5]
profile = { kind = "ricker", frequency = 3.0e8 }
"#;

/// Runs `scene` with the active set on or off and the given `operator_values`;
/// returns the fields and the storage names chosen for (C_EH, C_HE).
fn run_scene(scene: &str, active: bool, values: &str) -> (Vec<f64>, Vec<f64>, [&'static str; 2]) {
    let text = scene
        .replace("ACTIVE", if active { "true" } else { "false" })
        .replace("VALUES", values);
    let scene = parse_scene(&text, "<test>", Path::new(".")).unwrap();
    let mut sim = Simulation::new(scene).unwrap();
    sim.run(&RunOptions::default()).unwrap();
    let (se, sh) = sim.stepper.operator_storage();
    let names = [se.name(), sh.name()];
    (sim.stepper.e().to_vec(), sim.stepper.h().to_vec(), names)
}

#[test]
fn stencil_storage_gives_bitwise_the_csr_fields() {
    for (label, scene) in [
        ("tmz", SCENE),
        ("1d", SCENE_1D),
        ("tez pml/pmc/material", SCENE_TEZ_PML_WALL_MATERIAL),
        ("tmz pml/material", SCENE_TMZ_PML_MATERIAL),
    ] {
        let (ec, hc, names) = run_scene(scene, false, "csr");
        assert_eq!(names, ["csr", "csr"], "{label}");
        assert!(ec.iter().any(|v| *v != 0.0), "{label}: nothing propagated");
        for active in [false, true] {
            for values in ["stencil", "auto"] {
                let (es, hs, names) = run_scene(scene, active, values);
                assert_eq!(names, ["stencil", "stencil"], "{label} {values}");
                // Bitwise, including the sign of zero.
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                if active {
                    // A skipped row keeps −0.0 where a product gives +0.0 (see
                    // `ActiveSet`): compare values.
                    assert_eq!(ec, es, "{label} {values} active");
                    assert_eq!(hc, hs, "{label} {values} active");
                } else {
                    assert_eq!(bits(&ec), bits(&es), "{label} {values}");
                    assert_eq!(bits(&hc), bits(&hs), "{label} {values}");
                }
            }
        }
    }
}

#[test]
fn stencil_runs_cover_most_lattice_rows() {
    let text = SCENE
        .replace("ACTIVE", "false")
        .replace("VALUES", "stencil");
    let scene = parse_scene(&text, "<test>", Path::new(".")).unwrap();
    let sim = Simulation::new(scene).unwrap();
    let ops = sim.stepper.operators();
    let (se, sh) = sim.stepper.operator_storage();
    for (store, m) in [(se, &ops.c_eh), (sh, &ops.c_he)] {
        let sph_op::stepper::ValueStore::Stencil(op) = store else {
            panic!("not stencil storage");
        };
        // 61 × 61 lattice: all but the rows at the domain edge are in runs.
        assert!(
            op.run_rows() * 10 > 9 * m.rows(),
            "{} of {}",
            op.run_rows(),
            m.rows()
        );
        // A pattern per lattice line at most (offsets shift where a line ends).
        assert!(op.stencils() * 20 < m.rows(), "{} stencils", op.stencils());
        assert!(store.matrix_bytes(m) < 0.5 * sph_op::stepper::csr_matrix_bytes(m));
    }
}

#[test]
fn stencil_storage_drops_the_csr_it_replaces_and_gives_it_back_bitwise() {
    let build = |values: &str, active: bool| {
        let text = SCENE
            .replace("ACTIVE", if active { "true" } else { "false" })
            .replace("VALUES", values);
        Simulation::new(parse_scene(&text, "<test>", Path::new(".")).unwrap()).unwrap()
    };
    let csr = build("csr", false);
    let (ce, ch) = csr.stepper.operator_bytes_held();
    let [se, sh] = csr.stepper.operator_shapes();
    // Plain CSR holds its arrays: 12 B per nonzero and 8 B per row pointer.
    assert_eq!(ce as f64, sph_op::stepper::csr_bytes(se.0, se.2));
    assert_eq!(ch as f64, sph_op::stepper::csr_bytes(sh.0, sh.2));
    for active in [false, true] {
        let mut st = build("stencil", active);
        let (e, h) = st.stepper.operator_bytes_held();
        // The scene's memory estimate covers the CSR and the stepping storage built
        // beside it.
        let est = sph_op::scene::estimate(
            &st.scene,
            st.scene.kernel_kind().unwrap(),
            st.b_over_dx,
            None,
        );
        assert!(est.bytes >= (ce + ch + e + h) as f64, "{est:?}");
        // Runs hold 4 B per row plus a dictionary and the edge rows: well under the
        // CSR, which is no longer held.
        assert!(
            4 * e < ce && 4 * h < ch,
            "active {active}: {e} {h} of {ce} {ch}"
        );
        assert_eq!(st.stepper.nnz(), csr.stepper.nnz());
        st.stepper.step().unwrap();
        // Rebuilt on request, bitwise, and counted from then on.
        let (a, b) = (st.stepper.operators(), csr.stepper.operators());
        for (x, y) in [(&a.c_eh, &b.c_eh), (&a.c_he, &b.c_he)] {
            assert_eq!(x.indptr().raw_storage(), y.indptr().raw_storage());
            assert_eq!(x.indices(), y.indices());
            let bits = |m: &sph_op::operator::SparseMatrix| {
                m.data().iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
            };
            assert_eq!(bits(x), bits(y));
        }
        assert_eq!(st.stepper.operator_bytes_held(), (e + ce, h + ch));
        // Switching the storage reuses the rebuilt matrices and holds the CSR again.
        st.stepper
            .set_operator_storage(sph_op::stepper::OperatorStorage::Csr);
        assert_eq!(st.stepper.operator_bytes_held(), (ce, ch));
    }
}

/// A 3-D PEC box rung by a dipole on Ex.
const SCENE_3D: &str = r#"
name = "modes_3d"
[domain]
polarization = "3d"
size = [1.2, 1.0, 0.8]
dx = 0.05
[kernel]
b = "auto"
[boundary]
x = "pec"
y = "pec"
z = "pec"
[time]
steps = 40
active_set = ACTIVE
operator_values = "VALUES"
[[source]]
component = "Ex"
type = "current"
position = [0.41, 0.52, 0.37]
profile = { kind = "ricker", frequency = 6.0e8 }
"#;

/// TMz on a Yee arrangement jittered by 20 %, cubic kernel b = 0.8 Δx, with the
/// global correction (irregular rows, CSR storage).
const SCENE_JITTERED: &str = r#"
name = "modes_jittered"
[domain]
polarization = "tmz"
layout = "yee"
jitter = 0.2
size = [4.0, 4.0]
dx = 0.1
[kernel]
name = "cubic"
b = 0.8
correction = "global"
[time]
steps = 50
active_set = ACTIVE
operator_values = "VALUES"
[[source]]
component = "Ez"
type = "current"
position = [2.0, 2.0]
profile = { kind = "ricker", frequency = 3.0e8 }
"#;

/// Runs `scene` (active set off, `values` storage) with the fused step on or off;
/// returns the fields and the number of fused steps taken.
fn run_fused(scene: &str, values: &str, fused: bool) -> (Vec<u64>, Vec<u64>, usize) {
    let text = scene.replace("ACTIVE", "false").replace("VALUES", values);
    let scene = parse_scene(&text, "<test>", Path::new(".")).unwrap();
    let mut sim = Simulation::new(scene).unwrap();
    sim.stepper.set_fused(fused);
    sim.run(&RunOptions::default()).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    (
        bits(sim.stepper.e()),
        bits(sim.stepper.h()),
        sim.stepper.fused_steps(),
    )
}

/// The fused leapfrog (both products and the E-side work between them in one tiled
/// pass) gives bitwise the fields of the plain two-pass step: TMz with a current
/// source, 1-D with a hard (imposed) source, 3-D in a PEC box, a jittered set with the
/// global correction, TEz with a PML, PMC walls and a dielectric, TMz with PMLs on
/// both axes and a dielectric, and the same with a lossy dielectric (E loss), on CSR
/// and stencil storage.
#[test]
fn fused_step_gives_bitwise_the_plain_step_fields() {
    let lossy = SCENE_TMZ_PML_MATERIAL.replace("eps_r = 3.0", "eps_r = 3.0\nsigma = 0.02");
    assert_ne!(lossy, SCENE_TMZ_PML_MATERIAL);
    for (label, scene) in [
        ("tmz", SCENE),
        ("1d hard source", SCENE_1D),
        ("3d pec box", SCENE_3D),
        ("jittered global", SCENE_JITTERED),
        ("tez pml/pmc/material", SCENE_TEZ_PML_WALL_MATERIAL),
        ("tmz pml/material", SCENE_TMZ_PML_MATERIAL),
        ("tmz pml/lossy material", &lossy),
    ] {
        for values in ["csr", "stencil"] {
            if label == "jittered global" && values == "stencil" {
                continue;
            }
            let (ep, hp, plain_fused) = run_fused(scene, values, false);
            assert_eq!(plain_fused, 0, "{label} {values}: fused while off");
            assert!(
                ep.iter().any(|&v| f64::from_bits(v) != 0.0),
                "{label}: nothing propagated"
            );
            let (ef, hf, fused_steps) = run_fused(scene, values, true);
            assert!(fused_steps > 0, "{label} {values}: no fused step taken");
            assert!(ep == ef, "{label} {values}: E differs");
            assert!(hp == hf, "{label} {values}: H differs");
        }
    }
}
