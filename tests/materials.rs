//! `[[object]]` materials: parsing and refusals, override order, subpixel averages on
//! a known cut, skew-adjointness of the material-scaled pair, the Fresnel reflection
//! of a 1-D pulse at a dielectric half-space and energy conservation with a dielectric.

#[path = "common/energy_drift.rs"]
mod energy_drift;
use energy_drift::max_energy_drift;
use sph_op::materials::{MaterialMap, SUBPIXEL_SAMPLES};
use sph_op::maxwell::ComponentBlock;
use sph_op::operator::sparse_to_dense;
use sph_op::particles::{Arrangement, Component, Layout, Polarization};
use sph_op::scene::{parse_scene, scene_warnings, ObjectSpec, Scene};
use sph_op::simulation::{Model, RunOptions, Simulation};
use sph_op::Error;
use std::f64::consts::PI;
use std::path::Path;

/// A 1 m × 1 m TMz square (Δx = 0.05 m) with a source and a probe; cases append
/// `[[object]]` tables.
const BASE_2D: &str = r#"
name = "objects"
[domain]
polarization = "tmz"
size = [1.0, 1.0]
dx = 0.05
[time]
steps = 2
[[source]]
component = "Ez"
type = "current"
position = [0.2, 0.2]
profile = { kind = "ricker", frequency = 1e9 }
[[probe]]
component = "Ez"
position = [0.8, 0.8]
"#;

fn parse(text: &str) -> sph_op::Result<Scene> {
    parse_scene(text, "<test>", Path::new("."))
}

fn with_objects(objects: &str) -> String {
    format!("{BASE_2D}\n{objects}")
}

/// The scene is refused with `Error::Scene` naming exactly `key`, in one line
/// containing each of `reason`.
fn assert_refused(text: &str, key: &str, reason: &[&str]) {
    let e = parse(text).expect_err("scene accepted");
    let shown = e.to_string();
    println!("{shown}");
    match &e {
        Error::Scene { key: k, .. } => assert_eq!(k, key, "{shown}"),
        other => panic!("expected a scene error for `{key}`, got {other:?}"),
    }
    assert!(!shown.contains('\n'), "not one line: {shown}");
    for r in reason {
        assert!(shown.contains(r), "`{shown}` lacks `{r}`");
    }
}

#[test]
fn objects_parse_with_defaults() {
    let s = parse(&with_objects(
        r#"
[[object]]
shape = "circle"
center = [0.5, 0.5]
radius = 0.1
eps_r = 4.0
[[object]]
shape = "polygon"
vertices = [[0.1, 0.6], [0.3, 0.6], [0.2, 0.9]]
sigma = 0.5
[[object]]
shape = "halfspace"
point = [0.9, 0.0]
normal = [-1.0, 0.0]
pec = true
[[object]]
shape = "rectangle"
center = [0.5, 0.1]
size = [0.2, 0.1]
mu_r = 2.0
sigma_m = 3.0
"#,
    ))
    .expect("valid objects");
    assert_eq!(s.objects.len(), 4);
    assert_eq!((s.objects[0].eps_r(), s.objects[0].mu_r()), (4.0, 1.0));
    assert_eq!((s.objects[1].sigma(), s.objects[1].sigma_m()), (0.5, 0.0));
    assert!(s.objects[2].is_pec() && !s.objects[0].is_pec());
    assert_eq!((s.objects[3].mu_r(), s.objects[3].sigma_m()), (2.0, 3.0));
    assert!(s.domain.subpixel, "subpixel averaging is the default");
    assert!(scene_warnings(&s).is_empty());
}

#[test]
fn bad_objects_are_refused_naming_the_key() {
    let circle = |extra: &str| {
        with_objects(&format!(
            "[[object]]\nshape = \"circle\"\ncenter = [0.5, 0.5]\nradius = 0.1\n{extra}"
        ))
    };
    assert_refused(&circle("eps_r = 0.0"), "object[0].eps_r", &["positive"]);
    assert_refused(&circle("eps_r = -2.0"), "object[0].eps_r", &["positive"]);
    assert_refused(&circle("eps_r = 1e12"), "object[0].eps_r", &["outside"]);
    assert_refused(&circle("mu_r = 0.0"), "object[0].mu_r", &["positive"]);
    assert_refused(&circle("mu_r = 1e-9"), "object[0].mu_r", &["outside"]);
    assert_refused(&circle("sigma = -1.0"), "object[0].sigma", &["≥ 0"]);
    assert_refused(&circle("sigma_m = -1.0"), "object[0].sigma_m", &["≥ 0"]);
    assert_refused(
        &circle("pec = true\neps_r = 2.0"),
        "object[0].eps_r",
        &["pec = true"],
    );
    assert_refused(&circle("size = [1.0, 1.0]"), "object[0].size", &["circle"]);
    assert_refused(
        &circle("colour = \"red\""),
        "object[0].colour",
        &["unknown field"],
    );
    let one = |body: &str| with_objects(&format!("[[object]]\n{body}"));
    assert_refused(
        &one("shape = \"circle\"\ncenter = [0.5, 0.5]\nradius = 0.0"),
        "object[0].radius",
        &["positive"],
    );
    assert_refused(
        &one("shape = \"circle\"\ncenter = [0.5, 0.5, 0.5]\nradius = 0.1"),
        "object[0].center",
        &["expected 2 coordinates, got 3"],
    );
    assert_refused(
        &one("shape = \"circle\"\ncenter = [0.5, 0.5]"),
        "object[0].radius",
        &["missing"],
    );
    assert_refused(
        &one("shape = \"polygon\"\nvertices = [[0.0, 0.0], [1.0, 1.0]]"),
        "object[0].vertices",
        &["at least 3"],
    );
    assert_refused(
        &one("shape = \"polygon\"\nvertices = [[0.0, 0.0], [0.5, 0.5], [1.0, 1.0]]"),
        "object[0].vertices",
        &["degenerate"],
    );
    assert_refused(
        &one("shape = \"polygon\"\nvertices = [[0, 0], [2, 0], [0, 1], [1, -1]]"),
        "object[0].vertices",
        &["simple"],
    );
    assert_refused(
        &one("shape = \"polygon\"\nvertices = [[0.0, 0.0], [1.0], [1.0, 0.0]]"),
        "object[0].vertices[1]",
        &["expected 2 coordinates"],
    );
    assert_refused(
        &one("shape = \"halfspace\"\npoint = [0.5, 0.5]\nnormal = [0.0, 0.0]"),
        "object[0].normal",
        &["zero"],
    );
    assert_refused(
        &one("shape = \"blob\"\ncenter = [0.5, 0.5]"),
        "object[0].shape",
        &["unknown shape `blob`"],
    );
    assert_refused(
        &one("shape = \"sphere\"\ncenter = [0.5, 0.5]\nradius = 0.1"),
        "object[0].shape",
        &["3-D"],
    );
    assert_refused(
        &one("shape = \"box\"\ncenter = [0.5, 0.5]\nsize = [0.1, 0.1]"),
        "object[0].shape",
        &["3-D"],
    );
    // The index names the offending table.
    let two = with_objects(
        "[[object]]\nshape = \"circle\"\ncenter = [0.5, 0.5]\nradius = 0.1\n\
         [[object]]\nshape = \"circle\"\ncenter = [0.5, 0.5]\nradius = -1.0",
    );
    assert_refused(&two, "object[1].radius", &["positive"]);
}

#[test]
fn sources_and_probes_in_pec_are_refused_and_outside_objects_warned() {
    let pec_at = |x: f64, y: f64| {
        with_objects(&format!(
            "[[object]]\nshape = \"circle\"\ncenter = [{x}, {y}]\nradius = 0.05\npec = true"
        ))
    };
    assert_refused(
        &pec_at(0.2, 0.2),
        "source[0].position",
        &["PEC", "object[0]"],
    );
    assert_refused(
        &pec_at(0.8, 0.8),
        "probe[0].position",
        &["PEC", "object[0]"],
    );
    // A later dielectric over the PEC frees the point (later objects override).
    let freed = format!(
        "{}\n[[object]]\nshape = \"circle\"\ncenter = [0.2, 0.2]\nradius = 0.01\neps_r = 2.0",
        pec_at(0.2, 0.2)
    );
    assert!(parse(&freed).is_ok());
    let s = parse(&with_objects(
        "[[object]]\nshape = \"circle\"\ncenter = [0.5, 0.5]\nradius = 0.1\n\
         [[object]]\nshape = \"circle\"\ncenter = [0.5, 0.5]\nradius = 0.1\n\
         [[object]]\nshape = \"circle\"\ncenter = [3.0, 0.5]\nradius = 0.1\neps_r = 2.0\n\
         [[object]]\nshape = \"halfspace\"\npoint = [-1.0, 0.0]\nnormal = [1.0, 0.0]",
    ))
    .expect("objects outside the box are only warned about");
    assert_eq!(
        scene_warnings(&s),
        vec![
            "object[2]: lies outside the domain box".to_string(),
            "object[3]: lies outside the domain box".to_string()
        ]
    );
}

#[test]
fn one_d_takes_intervals_and_halfspaces_only() {
    let base = r#"
[domain]
polarization = "1d"
size = [2.0]
dx = 0.05
[time]
steps = 2
"#;
    let ok = parse(&format!(
        "{base}[[object]]\nshape = \"rectangle\"\ncenter = [1.0]\nsize = [0.5]\neps_r = 2.0"
    ));
    assert!(ok.is_ok(), "{ok:?}");
    assert_refused(
        &format!("{base}[[object]]\nshape = \"circle\"\ncenter = [1.0]\nradius = 0.5"),
        "object[0].shape",
        &["2-D"],
    );
    assert_refused(
        &format!("{base}[[object]]\nshape = \"rectangle\"\ncenter = [1.0, 0.0]\nsize = [0.5]"),
        "object[0].center",
        &["expected 1 coordinates, got 2"],
    );
}

fn object(toml_text: &str) -> ObjectSpec {
    toml::from_str(toml_text).expect("object table")
}

/// A Yee lattice of `cells`² cells of 0.1 m with the E and H blocks in storage order.
fn lattice(
    pol: Polarization,
    cells: usize,
) -> (Arrangement, Vec<ComponentBlock>, Vec<ComponentBlock>) {
    let arr =
        Arrangement::lattice(Layout::Yee, pol, &[cells, cells], 0.1, &[0.0, 0.0]).expect("lattice");
    let blocks = |cs: &[Component]| {
        let mut off = 0;
        cs.iter()
            .map(|&c| {
                let set = arr.set_of(c);
                let len = arr.sets[set].len();
                let b = ComponentBlock {
                    component: c,
                    set,
                    offset: off,
                    len,
                };
                off += len;
                b
            })
            .collect::<Vec<_>>()
    };
    let (e, h) = (blocks(pol.e_components()), blocks(pol.h_components()));
    (arr, e, h)
}

#[test]
fn later_objects_override_earlier_ones() {
    let (arr, e, h) = lattice(Polarization::TMz, 10);
    let big = object("shape = \"rectangle\"\ncenter = [0.5, 0.5]\nsize = [0.6, 0.6]\neps_r = 2.0");
    let small = object("shape = \"circle\"\ncenter = [0.5, 0.5]\nradius = 0.15\neps_r = 5.0");
    let ez = arr.set(Component::Ez);
    let centre = ez.nearest([0.5, 0.5, 0.0]).expect("particle");
    let ring = ez.nearest([0.3, 0.5, 0.0]).expect("particle");
    let corner = ez.nearest([0.0, 0.0, 0.0]).expect("particle");
    let m = MaterialMap::sample(&[big.clone(), small.clone()], 1.0, 1.0, &arr, &e, &h, false);
    assert_eq!(m.eps_r[centre], 5.0, "the later circle wins inside it");
    assert_eq!(m.eps_r[ring], 2.0);
    assert_eq!(m.eps_r[corner], 1.0, "background outside every object");
    assert!(m.mu_r.iter().all(|&v| v == 1.0));
    let m = MaterialMap::sample(&[small, big], 1.0, 1.0, &arr, &e, &h, false);
    assert_eq!(
        m.eps_r[centre], 2.0,
        "reversed order: the rectangle covers the circle"
    );
    assert!(!m.is_trivial());
    let far = object("shape = \"circle\"\ncenter = [5.0, 5.0]\nradius = 0.1\neps_r = 3.0");
    assert!(MaterialMap::sample(&[far], 1.0, 1.0, &arr, &e, &h, true).is_trivial());
}

#[test]
fn subpixel_average_of_a_cut_cell_is_exact() {
    assert_eq!(SUBPIXEL_SAMPLES, 8);
    let dx = 0.1;
    // TEz, Yee: Ex on (i, j+½), Ey on (i+½, j); both in-plane.
    let (arr, e, h) = lattice(Polarization::TEz, 10);
    for (k, c) in [Component::Ex, Component::Ey].into_iter().enumerate() {
        let set = arr.set(c);
        let i = set.nearest([0.5, 0.5, 0.0]).expect("particle");
        let x = set.position(i)[0];
        // ε_r = 4 on x ≤ x_cut, 3/8 of the particle's cell.
        let cut = x - dx / 2.0 + 3.0 * dx / 8.0;
        let half = object(&format!(
            "shape = \"halfspace\"\npoint = [{cut}, 0.0]\nnormal = [1.0, 0.0]\neps_r = 4.0\nsigma = 2.0"
        ));
        let m = MaterialMap::sample(&[half], 1.0, 1.0, &arr, &e, &h, true);
        let entry = e[k].offset + i;
        let mean = 3.0 / 8.0 * 4.0 + 5.0 / 8.0 * 1.0;
        let harmonic = 1.0 / (3.0 / 8.0 / 4.0 + 5.0 / 8.0 / 1.0);
        let want = if c == Component::Ex { harmonic } else { mean };
        println!(
            "{}: ε_eff = {} (⟨ε⟩ = {mean}, harmonic {harmonic})",
            c.name(),
            m.eps_r[entry]
        );
        assert!(
            (m.eps_r[entry] - want).abs() <= 1e-15 * want,
            "{}: {} vs {want}",
            c.name(),
            m.eps_r[entry]
        );
        assert!(
            (m.sigma[entry] - 0.75).abs() <= 1e-15,
            "⟨σ⟩ = {}",
            m.sigma[entry]
        );
        let point = MaterialMap::sample(
            &[object(&format!(
                "shape = \"halfspace\"\npoint = [{cut}, 0.0]\nnormal = [1.0, 0.0]\neps_r = 4.0"
            ))],
            1.0,
            1.0,
            &arr,
            &e,
            &h,
            false,
        );
        assert_eq!(
            point.eps_r[entry], 1.0,
            "point sampling: the particle is outside"
        );
    }
}

#[test]
fn pec_entries_are_staircased_and_decoupled() {
    let text = with_objects(
        "[[object]]\nshape = \"rectangle\"\ncenter = [0.5, 0.5]\nsize = [0.2, 0.2]\npec = true",
    )
    .replace("position = [0.8, 0.8]", "position = [0.9, 0.9]");
    let scene = parse(&text).expect("scene");
    let m = Model::build(&scene).expect("model");
    let map = m.materials.as_ref().expect("materials");
    let ez = m.arrangement.set(Component::Ez);
    let ops = &m.operators;
    let mut pec_count = 0;
    for i in 0..ez.len() {
        let p = ez.position(i);
        let inside = (0.4..=0.6).contains(&p[0]) && (0.4..=0.6).contains(&p[1]);
        assert_eq!(map.pec[i], inside, "Ez at {p:?}");
        if inside {
            pec_count += 1;
            let row = ops.c_eh.outer_view(i).expect("row");
            assert!(
                row.data().iter().all(|&v| v == 0.0),
                "C_EH row of a PEC entry"
            );
        }
    }
    // 0.4..0.6 holds 3 to 5 nodes per axis depending on the rounding of i·Δx.
    assert!(pec_count >= 9, "{pec_count} PEC entries");
    for (v, (_, j)) in ops.c_he.iter() {
        if map.pec[j as usize] {
            assert_eq!(*v, 0.0, "C_HE column of a PEC entry");
        }
    }
}

/// `max |M_E C_EH + (M_H C_HE)ᵀ| / max |M_E C_EH|` of a model.
fn skew_residual(m: &Model) -> f64 {
    let (ew, hw) = m.energy_weights();
    let a = sparse_to_dense(&m.operators.c_eh);
    let b = sparse_to_dense(&m.operators.c_he);
    let (mut worst, mut scale) = (0.0_f64, 0.0_f64);
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            let l = ew[i] * a[(i, j)];
            let r = hw[j] * b[(j, i)];
            worst = worst.max((l + r).abs());
            scale = scale.max(l.abs());
        }
    }
    worst / scale
}

#[test]
fn dielectric_keeps_the_pair_skew_adjoint() {
    for pol in ["tmz", "tez"] {
        for (pairing, b) in [("skew", "1.3"), ("independent", "\"auto\"")] {
            let comp = if pol == "tmz" { "Ez" } else { "Hz" };
            let text = format!(
                r#"
[domain]
polarization = "{pol}"
size = [0.6, 0.6]
dx = 0.05
[kernel]
b = {b}
pairing = "{pairing}"
[time]
steps = 1
[[probe]]
component = "{comp}"
position = [0.1, 0.1]
[[object]]
shape = "circle"
center = [0.3, 0.3]
radius = 0.17
eps_r = 4.0
mu_r = 1.5
"#
            );
            let m = Model::build(&parse(&text).expect("scene")).expect("model");
            let map = m.materials.as_ref().expect("materials");
            let mixed = map.eps_r.iter().filter(|&&v| v > 1.0 && v < 4.0).count();
            assert!(mixed > 0, "subpixel averaging gives intermediate values");
            let r = skew_residual(&m);
            println!("{pol}, pairing {pairing}, b = {b}: skew residual {r:.2e}, {mixed} mixed");
            assert!(r <= 1e-14, "{pol} {pairing}: {r:e}");
        }
    }
}

/// A 1-D line (Δx = π w / 40: 40 particles per wavelength in the sense of the other
/// 1-D tests) with a Gaussian pulse of width w at z0 = 4 m travelling +z, and
/// optionally ε_r = 4 on z ≥ 8 m. Returns the simulation after `2·4 m / c`.
fn fresnel_run(dielectric: bool) -> Simulation {
    let w = 0.2;
    let dx = PI * w / 40.0;
    let length = 14.0;
    let object = if dielectric {
        "[[object]]\nshape = \"halfspace\"\npoint = [8.0]\nnormal = [-1.0]\neps_r = 4.0"
    } else {
        ""
    };
    let text = format!(
        r#"
[domain]
polarization = "1d"
size = [{length}]
dx = {dx}
[time]
duration = {t:e}
courant = 0.9
[initial]
center = 4.0
width = {w}
{object}
"#,
        t = 8.0 / sph_op::units::C0
    );
    let mut sim = Simulation::new(parse(&text).expect("scene")).expect("simulation");
    sim.run(&RunOptions::default()).expect("run");
    sim
}

#[test]
fn pulse_reflects_from_dielectric_halfspace_with_fresnel_amplitude() {
    let free = fresnel_run(false);
    let hit = fresnel_run(true);
    let z = hit.arrangement.set(Component::Ex).axis(0).to_vec();
    let (ef, eh) = (free.stepper.e(), hit.stepper.e());
    // The free pulse is now at 12 m, the reflected one at 4 m: compare peaks.
    let incident = ef.iter().cloned().fold(f64::MIN, f64::max);
    let reflected = z
        .iter()
        .zip(eh)
        .filter(|(z, _)| **z < 7.0)
        .map(|(_, &e)| e)
        .fold(f64::MAX, f64::min);
    let r = reflected / incident;
    println!("incident peak {incident:.6}, reflected {reflected:.6}, r = {r:.5} (Fresnel −1/3)");
    assert!(
        (r + 1.0 / 3.0).abs() <= 0.01 / 3.0,
        "r = {r} is not within 1% of −1/3"
    );
    // The transmitted pulse moves at c/2: it is near 8 + 2 = 10 m.
    let (zt, _) =
        z.iter()
            .zip(eh)
            .filter(|(z, _)| **z > 8.0)
            .fold(
                (0.0, f64::MIN),
                |acc, (z, &e)| if e > acc.1 { (*z, e) } else { acc },
            );
    assert!((zt - 10.0).abs() < 0.1, "transmitted peak at {zt} m");
}

#[test]
fn energy_is_conserved_with_a_dielectric_slab() {
    let text = r#"
[domain]
polarization = "1d"
size = [6.0]
dx = 0.05
[time]
steps = 1
[initial]
center = 2.0
width = 0.4
[[object]]
shape = "rectangle"
center = [4.0]
size = [1.03]
eps_r = 3.0
mu_r = 1.7
"#;
    let mut sim = Simulation::new(parse(text).expect("scene")).expect("simulation");
    let worst = max_energy_drift(&mut sim.stepper, 6000);
    println!("slab: max |U − U0|/U0 over 6000 steps = {worst:.3e}");
    assert!(worst <= 1e-12, "energy drift {worst:e}");
}
