//! Body-fitted particle sets (`domain.body_fitted`): rings conforming to a circle set
//! into the 2-D Yee lattice. The generated sets (no near-duplicates, rings on their
//! circles, volumes tiling the domain), the materials on them (the mean of the two
//! sides on the interface), the global correction on them (consistent interior rows,
//! energy conserved) and the refusals of scenes they do not fit.

#[path = "common/energy_drift.rs"]
mod energy_drift;
use energy_drift::max_energy_drift;
#[path = "common/interior_residuals.rs"]
mod interior_residuals;
use interior_residuals::worst_interior_residuals;
use sph_op::neighbours::neighbour_pairs;
use sph_op::particles::{Arrangement, BodyFitted, Component, Layout, ParticleSet, Polarization};
use sph_op::scene::parse_scene;
use sph_op::simulation::{Model, Simulation};
use sph_op::units::C0;
use std::path::Path;

const DX: f64 = 0.1;
const CELLS: usize = 60;
const ORIGIN: f64 = -3.0;
const FITTED: BodyFitted = BodyFitted {
    center: [0.13, -0.07],
    radius: 1.0,
    rings: 2,
    dx: DX,
    e_on_circle: None,
};

fn lattice(pol: Polarization) -> Arrangement {
    Arrangement::lattice(Layout::Yee, pol, &[CELLS, CELLS], DX, &[ORIGIN, ORIGIN]).expect("lattice")
}

fn radius_of(set: &ParticleSet, i: usize) -> f64 {
    let p = set.position(i);
    (p[0] - FITTED.center[0]).hypot(p[1] - FITTED.center[1])
}

/// Smallest distance between two particles of `set`, found with the cell-list
/// neighbour search within Δx.
fn min_distance(set: &ParticleSet) -> f64 {
    let pairs = neighbour_pairs(set, set, DX);
    let mut worst = f64::INFINITY;
    for i in 0..set.len() {
        let p = set.position(i);
        for &j in pairs.row(i) {
            if j as usize != i {
                let q = set.position(j as usize);
                worst = worst.min((p[0] - q[0]).hypot(p[1] - q[1]));
            }
        }
    }
    worst
}

#[test]
fn rings_keep_half_a_spacing_and_sit_on_their_circles() {
    // `on_circle`: the lattice node set (default), the E sets, the H sets.
    let choices = [None, Some(true), Some(false)];
    for (pol, e_on_circle) in [Polarization::TMz, Polarization::TEz]
        .into_iter()
        .flat_map(|p| choices.map(|c| (p, c)))
    {
        let plain = lattice(pol);
        let rings = BodyFitted {
            e_on_circle,
            ..FITTED
        };
        let fitted = rings.apply(&plain);
        assert_eq!(fitted.component_set, plain.component_set);
        let node_components: Vec<Component> = match (e_on_circle, pol) {
            (Some(true), _) | (None, Polarization::TMz) => pol.e_components().to_vec(),
            _ => pol.h_components().to_vec(),
        };
        let node: Vec<usize> = node_components.iter().map(|&c| fitted.set_of(c)).collect();
        for (k, set) in fitted.sets.iter().enumerate() {
            let d = min_distance(set);
            println!(
                "{} set {k}: {} particles, min distance {:.4} dx",
                pol.name(),
                set.len(),
                d / DX
            );
            assert!(d >= 0.5 * DX * (1.0 - 1e-9), "set {k}: min distance {d}");
            let radii = if node.contains(&k) {
                FITTED.node_radii()
            } else {
                FITTED.staggered_radii()
            };
            // Every ring holds round(2πr/Δx) particles within rounding of r.
            for r in &radii {
                let on = (0..set.len())
                    .filter(|&i| (radius_of(set, i) - r).abs() <= 1e-12 * r)
                    .count();
                let expected = (std::f64::consts::TAU * r / DX).round() as usize;
                assert_eq!(on, expected, "set {k}, ring radius {r}");
            }
            // No lattice particle is left inside the band the rings replace.
            let (inner, outer) = (radii[0] - 0.5 * DX, radii[radii.len() - 1] + 0.5 * DX);
            for i in 0..set.len() {
                let r = radius_of(set, i);
                let on_ring = radii.iter().any(|q| (r - q).abs() <= 1e-12 * q);
                assert!(
                    on_ring || r <= inner || r >= outer,
                    "set {k}: particle at r = {r}"
                );
            }
        }
        // One node ring lies on the circle.
        assert!(FITTED.node_radii().contains(&FITTED.radius));
    }
}

#[test]
fn volumes_tile_the_domain() {
    let plain = lattice(Polarization::TMz);
    let fitted = FITTED.apply(&plain);
    let band =
        std::f64::consts::PI * (FITTED.outer_radius().powi(2) - (FITTED.radius - 3.0 * DX).powi(2));
    let area = (CELLS as f64 * DX).powi(2);
    for (k, (f, p)) in fitted.sets.iter().zip(&plain.sets).enumerate() {
        let (sf, sp): (f64, f64) = (f.volumes().iter().sum(), p.volumes().iter().sum());
        println!(
            "set {k}: Σ V fitted {sf:.5}, lattice {sp:.5} m² (domain {area:.2}, band {band:.3}); \
             change {:.2e} of the band",
            (sf - sp) / band
        );
        assert!(((sf - area) / area).abs() < 0.04, "set {k}: {sf} vs {area}");
        assert!(((sf - sp) / band).abs() < 0.02, "set {k}: {sf} vs {sp}");
    }
}

/// A TMz Yee square of 60² cells of 0.1 m with an ε_r = 4 disc of radius 1 m and the
/// rings fitted to it, cubic kernel with b = `b`·Δx, `correction`, stepped from a
/// Ricker current outside the disc (λ = 2 m at the peak).
fn disc_scene(correction: &str, b: &str) -> String {
    polarized_disc_scene("tmz", correction, b)
}

/// [`disc_scene`] in polarization `pol` (`tmz`, or `tez` with the current on Hz).
fn polarized_disc_scene(pol: &str, correction: &str, b: &str) -> String {
    // TEz is the dual: H on the faces where TMz has E, so PMC walls where TMz has PEC.
    let (component, wall) = if pol == "tez" {
        ("Hz", "pmc")
    } else {
        ("Ez", "pec")
    };
    format!(
        r#"
[domain]
polarization = "{pol}"
layout = "yee"
size = [6.0, 6.0]
origin = [-3.0, -3.0]
dx = 0.1
body_fitted = {{ center = [0.13, -0.07], radius = 1.0, rings = 2 }}
[kernel]
name = "cubic"
b = {b}
correction = "{correction}"
[boundary]
x = "{wall}"
y = "{wall}"
[time]
steps = 1
courant = 0.99
[[source]]
component = "{component}"
type = "current"
position = [1.7, 0.4]
profile = {{ kind = "ricker", frequency = {f:e} }}
[[object]]
shape = "circle"
center = [0.13, -0.07]
radius = 1.0
eps_r = 4.0
"#,
        f = C0 / 2.0
    )
}

fn scene(text: &str) -> sph_op::scene::Scene {
    parse_scene(text, "<test>", Path::new(".")).expect("scene parses")
}

#[test]
fn ring_particles_take_the_material_at_their_position_and_the_mean_on_the_circle() {
    let model = Model::build(&scene(&disc_scene("none", "\"auto\""))).expect("builds");
    let map = model.materials.as_ref().expect("objects sampled");
    let block = &model.operators.e_blocks[0];
    let set = &model.arrangement.sets[block.set];
    let (mut on, mut inside, mut outside) = (0, 0, 0);
    for i in 0..block.len {
        let r = radius_of(set, i);
        let eps = map.eps_r[block.offset + i];
        if (r - 1.0).abs() <= 1e-12 {
            assert_eq!(eps, 2.5, "on the circle, r = {r}");
            on += 1;
        } else if r < 1.0 {
            assert_eq!(eps, 4.0, "inside, r = {r}");
            inside += 1;
        } else {
            assert_eq!(eps, 1.0, "outside, r = {r}");
            outside += 1;
        }
    }
    assert_eq!(on, (std::f64::consts::TAU / DX).round() as usize);
    assert!(inside > 0 && outside > 0);
}

#[test]
fn every_ring_particle_on_a_pec_circle_is_held() {
    let text = disc_scene("none", "\"auto\"").replace("eps_r = 4.0", "pec = true");
    let model = Model::build(&scene(&text)).expect("builds");
    let map = model.materials.as_ref().expect("objects sampled");
    let block = &model.operators.e_blocks[0];
    let set = &model.arrangement.sets[block.set];
    for i in 0..block.len {
        let r = radius_of(set, i);
        if (r - 1.0).abs() <= 1e-12 {
            assert!(map.pec[block.offset + i], "on the circle, r = {r}");
            assert_eq!(map.eps_r[block.offset + i], 1.0, "the dielectric side");
        } else {
            assert_eq!(map.pec[block.offset + i], r < 1.0, "r = {r}");
        }
    }
}

#[test]
fn global_correction_is_consistent_and_conserves_energy_on_the_rings() {
    let text = disc_scene("global", "0.8");
    // Residuals of the vacuum operators (before the materials scale the rows).
    let vacuum = text.replace("eps_r = 4.0", "eps_r = 1.0");
    let plain = Model::build(&scene(&vacuum.replace("\"global\"", "\"none\""))).expect("plain");
    let (p0, p1) = worst_interior_residuals(&plain);
    let model = Model::build(&scene(&vacuum)).expect("corrected model builds");
    let (c0, c1) = worst_interior_residuals(&model);
    let report = model.global_correction.as_ref().expect("report");
    println!(
        "body-fitted disc: plain (8) {p0:.2e} (9) {p1:.2e}; corrected (8) {c0:.2e} (9) {c1:.2e}; \
         {} multipliers, solve residuals rows {:.1e} columns {:.1e}, skew defect {:.1e}, \
         c dt_max/dx {:.3}",
        report.multipliers,
        report.row_residual,
        report.column_residual,
        model.stability.skew_defect,
        C0 * model.dt_max() / DX
    );
    // Measured 1.6e-9 and 4.7e-11: the constraint solve on the rings is less well
    // conditioned than on a jittered lattice (≤ 6.7e-12 there), so the bound is 1e-8,
    // nine orders below the plain sums.
    assert!(c0 <= 1e-8 && c1 <= 1e-8, "(8) {c0:e} (9) {c1:e}");
    assert!(
        p0 > 1e3 * c0.max(1e-15),
        "the plain sums are not already consistent"
    );
    // TEz puts Hz on the node rings and Ex, Ey on the staggered ones: the same pair.
    let tez = polarized_disc_scene("tez", "global", "0.8").replace("eps_r = 4.0", "eps_r = 1.0");
    let dual = Model::build(&scene(&tez)).expect("TEz corrected model builds");
    let (d0, d1) = worst_interior_residuals(&dual);
    println!("TEz: corrected (8) {d0:.2e} (9) {d1:.2e}");
    assert!(d0 <= 1e-8 && d1 <= 1e-8, "TEz (8) {d0:e} (9) {d1:e}");

    let mut sim = Simulation::new(scene(&text)).expect("builds");
    assert!(
        sim.stability.skew_defect <= 1e-12,
        "{}",
        sim.stability.skew_defect
    );
    let f = C0 / 2.0;
    let until = sph_op::source::TimeProfile::Ricker {
        frequency: f,
        delay: None,
        amplitude: 1.0,
    }
    .active_until();
    for _ in 0..(until / sim.stepper.dt()).ceil() as usize + 2 {
        sim.stepper.step().expect("source phase");
    }
    let worst = max_energy_drift(&mut sim.stepper, 3000);
    println!(
        "ε_r = 4 disc on the rings, 0.99 dt_max: max |U − U0|/U0 over 3000 steps = {worst:.3e}"
    );
    assert!(worst <= 1e-12, "energy drift {worst:e}");
}

/// Moment-fitted volumes on the rings: every set integrates linear functions exactly
/// over the box, and the corrected pair's dt_max rises (the ring–lattice junction,
/// where the nominal volumes do not, was what held it down).
#[test]
fn moment_fitted_volumes_on_the_rings_raise_dt_max() {
    let text = disc_scene("global", "1.2").replace("eps_r = 4.0", "eps_r = 1.0");
    let nominal = Model::build(&scene(&text)).expect("nominal builds");
    let moments = Model::build(&scene(
        &text.replace("dx = 0.1\n", "dx = 0.1\nvolumes = \"moments\"\n"),
    ))
    .expect("moments build");
    for set in &moments.arrangement.sets {
        let v = set.volumes();
        let area: f64 = v.iter().sum();
        let mx: f64 = (0..set.len()).map(|i| v[i] * set.position(i)[0]).sum();
        // The box is [-3, 3]²: area 36, first moment 0.
        assert!((area - 36.0).abs() < 1e-10, "area {area}");
        assert!(mx.abs() < 1e-10, "first moment {mx}");
    }
    let (dn, dm) = (nominal.dt_max(), moments.dt_max());
    println!(
        "rings, b = 1.2: c dt_max/dx nominal {:.3}, moments {:.3}",
        C0 * dn / DX,
        C0 * dm / DX
    );
    assert!(dm > 1.5 * dn, "moments {dm:e} vs nominal {dn:e}");
}

fn refusal(text: &str) -> String {
    match parse_scene(text, "<test>", Path::new(".")) {
        Ok(s) => match Model::build(&s) {
            Ok(_) => panic!("accepted"),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    }
}

/// The committed Mie-cylinder scene on the rings loads and fits them to its cylinder.
#[test]
fn committed_cylinder_scene_fits_the_rings_to_its_object() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/scenes/cylinder_tmz_dielectric_body_fitted.toml");
    let s = sph_op::scene::load_scene(&path).expect("committed scene loads");
    let fitted = sph_op::scene::body_fitted(&s)
        .expect("valid")
        .expect("body_fitted");
    let circle = s.objects[0].shape(2, "object[0]").expect("a circle");
    assert_eq!(
        circle,
        sph_op::geometry::Shape::Circle {
            center: fitted.center,
            radius: fitted.radius
        }
    );
}

#[test]
fn scenes_the_rings_do_not_fit_are_refused_naming_the_key() {
    let base = disc_scene("none", "\"auto\"");
    let fitted = "body_fitted = { center = [0.13, -0.07], radius = 1.0, rings = 2 }";
    let cases: Vec<(String, &str, &str)> = vec![
        (
            base.replace(
                fitted,
                "body_fitted = { center = [2.5, 0.0], radius = 1.0, rings = 2 }",
            ),
            "domain.body_fitted",
            "outside the domain",
        ),
        (
            base.replace(
                fitted,
                "body_fitted = { center = [0.0, 0.0], radius = 0.35, rings = 2 }",
            ),
            "domain.body_fitted.radius",
            "at least (rings + 2)",
        ),
        (
            base.replace(fitted, "body_fitted = { center = [0.0], radius = 1.0 }"),
            "domain.body_fitted.center",
            "2 finite coordinates",
        ),
        (
            base.replace("layout = \"yee\"", "layout = \"collocated\""),
            "domain.body_fitted",
            "layout `collocated`",
        ),
        (
            base.replace("layout = \"yee\"", "layout = \"same\""),
            "domain.body_fitted",
            "layout `same`",
        ),
        (
            base.replace("dx = 0.1\n", "dx = 0.1\njitter = 0.1\n"),
            "domain.body_fitted",
            "jitter",
        ),
        (
            base.replace("dx = 0.1\n", "dx = 0.1\nvolumes = \"sph\"\n"),
            "domain.body_fitted",
            "volumes",
        ),
        (
            base.replace(
                "dx = 0.1\n",
                "dx = 0.1\ngrading = { axis = \"x\", ratio = 2.0 }\n",
            ),
            "domain.body_fitted",
            "grading",
        ),
        (
            base.replace("dx = 0.1\n", "dx = 0.1\nparticles = \"p.csv\"\n")
                .replace("layout = \"yee\"\n", ""),
            "domain.body_fitted",
            "domain.particles",
        ),
        (
            base.replace(
                fitted,
                "body_fitted = { center = [0.0, 0.0], radius = 1.0, ring = 2 }",
            ),
            "ring",
            "unknown field",
        ),
        (
            base.replace(
                fitted,
                "body_fitted = { center = [0.13, -0.07], radius = 1.0, on_circle = \"x\" }",
            ),
            "domain.body_fitted.on_circle",
            "expected `e` or `h`",
        ),
    ];
    for (text, key, words) in cases {
        let msg = refusal(&text);
        println!("{msg}");
        assert!(msg.contains(key), "`{msg}` names {key}");
        assert!(msg.contains(words), "`{msg}` says {words}");
        assert_eq!(msg.lines().count(), 1, "one line: {msg}");
    }
    let one_d = r#"
[domain]
polarization = "1d"
size = [6.0]
dx = 0.1
body_fitted = { center = [3.0, 0.0], radius = 1.0 }
[time]
steps = 1
"#;
    let msg = refusal(one_d);
    assert!(
        msg.contains("domain.body_fitted") && msg.contains("2-D"),
        "{msg}"
    );
}
