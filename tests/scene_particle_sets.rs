//! Scenes whose particles come from one file per field set or per component
//! (`domain.particles = { E = …, H = … }`, `{ Ez = …, Hx = …, Hy = … }`), and the
//! staggered dual generated from one file (`domain.dual = "midpoints"`).

use sph_op::io::write_particles_csv;
use sph_op::particles::{Component, ParticleSet};
use sph_op::scene::{estimate, parse_scene, read_particle_sets, ParticleCounts, Scene};
use sph_op::simulation::{RunOptions, Simulation};
use sph_op::Error;
use std::path::Path;

/// A 1-D travelling pulse on [0, 12] m, Δx = 0.1 m; `domain` and `kernel` are extra
/// lines of those tables.
fn scene_1d(domain: &str, kernel: &str) -> String {
    format!(
        r#"
name = "sets_1d"
[domain]
polarization = "1d"
size = [12.0]
dx = 0.1
{domain}
[kernel]
{kernel}
[time]
steps = 60
[initial]
center = 4.0
width = 1.0
direction = 1.0
amplitude = 1.0
"#
    )
}

/// A TMz line current in a 2 m × 2 m box, Δx = 0.1 m, b = 1.0 Δx.
fn scene_tmz(domain: &str) -> String {
    format!(
        r#"
name = "sets_tmz"
[domain]
polarization = "tmz"
size = [2.0, 2.0]
dx = 0.1
{domain}
[kernel]
b = 1.0
[time]
steps = 30
[[source]]
component = "Ez"
type = "current"
position = [1.0, 1.0]
profile = {{ kind = "ricker", frequency = 1.5e8 }}
"#
    )
}

fn parse(text: &str, dir: &Path) -> Scene {
    parse_scene(text, "<test>", dir).unwrap_or_else(|e| panic!("{e}"))
}

fn run(scene: Scene) -> Simulation {
    let mut sim = Simulation::new(scene).unwrap();
    sim.run(&RunOptions::default()).unwrap();
    sim
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Both simulations have bitwise the same operators (structure and values) and fields.
fn assert_same_bits(a: &Simulation, b: &Simulation) {
    let (oa, ob) = (a.stepper.operators(), b.stepper.operators());
    assert_eq!(oa.e_blocks, ob.e_blocks);
    assert_eq!(oa.h_blocks, ob.h_blocks);
    for (x, y) in [(&oa.c_eh, &ob.c_eh), (&oa.c_he, &ob.c_he)] {
        assert_eq!(x.indptr().raw_storage(), y.indptr().raw_storage());
        assert_eq!(x.indices(), y.indices());
        assert_eq!(bits(x.data()), bits(y.data()));
    }
    assert_eq!(a.b_over_dx.to_bits(), b.b_over_dx.to_bits());
    assert_eq!(bits(a.stepper.e()), bits(b.stepper.e()));
    assert_eq!(bits(a.stepper.h()), bits(b.stepper.h()));
    assert!(a.stepper.e().iter().any(|v| *v != 0.0), "the fields moved");
}

/// Writes every distinct set of `sim` to `<dir>/<name><k>.csv`, returning the names.
fn write_sets(sim: &Simulation, dir: &Path, name: &str) -> Vec<String> {
    (0..sim.arrangement.sets.len())
        .map(|k| {
            let file = format!("{name}{k}.csv");
            write_particles_csv(&dir.join(&file), &sim.arrangement.sets[k]).unwrap();
            file
        })
        .collect()
}

#[test]
fn e_and_h_files_of_the_1d_staggered_lattice_give_its_operators_and_fields_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    for (domain, kernel) in [
        ("", "b = \"auto\""),
        ("volumes = \"voronoi\"", "b = 1.6\ncorrection = \"global\""),
    ] {
        let lattice = run(parse(&scene_1d(domain, kernel), dir.path()));
        assert_eq!(lattice.arrangement.sets.len(), 2);
        let files = write_sets(&lattice, dir.path(), "s1d");
        let sets = format!(
            "{domain}\nparticles = {{ E = \"{}\", H = \"{}\" }}",
            files[0], files[1]
        );
        let from_files = run(parse(&scene_1d(&sets, kernel), dir.path()));
        assert_eq!(from_files.arrangement.sets.len(), 2);
        assert_same_bits(&lattice, &from_files);
    }
}

#[test]
fn per_component_and_e_h_files_of_2d_lattices_give_their_operators_and_fields_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    // Yee: Ez, Hx, Hy on three sets, one file per component.
    let yee = run(parse(&scene_tmz(""), dir.path()));
    let f = write_sets(&yee, dir.path(), "yee");
    let sets = format!(
        "particles = {{ Ez = \"{}\", Hx = \"{}\", Hy = \"{}\" }}",
        f[0], f[1], f[2]
    );
    assert_same_bits(&yee, &run(parse(&scene_tmz(&sets), dir.path())));
    // Collocated: Ez on the nodes, Hx and Hy together at the centres (E | H).
    let collocated = run(parse(&scene_tmz("layout = \"collocated\""), dir.path()));
    let f = write_sets(&collocated, dir.path(), "col");
    let sets = format!("particles = {{ E = \"{}\", H = \"{}\" }}", f[0], f[1]);
    assert_same_bits(&collocated, &run(parse(&scene_tmz(&sets), dir.path())));
}

#[test]
fn the_midpoint_dual_of_the_lattice_nodes_is_the_staggered_layout() {
    let dir = tempfile::tempdir().unwrap();
    for (name, boundary) in [
        ("cut box", ""),
        ("periodic", "\n[boundary]\nz = \"periodic\"\n"),
    ] {
        let lattice = run(parse(&(scene_1d("", "b = 1.6") + boundary), dir.path()));
        let files = write_sets(&lattice, dir.path(), "dual");
        let dual = format!("particles = \"{}\"\ndual = \"midpoints\"", files[0]);
        let generated = run(parse(&(scene_1d(&dual, "b = 1.6") + boundary), dir.path()));
        let (l, g) = (&lattice.arrangement, &generated.arrangement);
        assert_eq!(g.sets.len(), 2);
        assert_eq!(g.set_of(Component::Ex), 0);
        assert_eq!(g.set_of(Component::Hy), 1);
        assert_eq!(bits(g.sets[0].axis(0)), bits(l.sets[0].axis(0)));
        // N + 1 nodes give N midpoints (N on the periodic lattice, wrap included), each
        // within rounding of (i + ½)Δx.
        let (h, hl) = (g.sets[1].axis(0), l.sets[1].axis(0));
        assert_eq!(h.len(), hl.len(), "{name}");
        for (y, yl) in h.iter().zip(hl) {
            assert!((y - yl).abs() <= 2.0 * f64::EPSILON * yl.abs(), "{y} {yl}");
        }
        assert_eq!(bits(g.sets[1].volumes()), bits(l.sets[1].volumes()));
        // The fields after the steps agree to rounding of the positions.
        let scale = lattice
            .stepper
            .e()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f64, f64::max)
        };
        let de = worst(lattice.stepper.e(), generated.stepper.e()) / scale;
        eprintln!("dual of the lattice nodes, {name}: max |ΔE| / max |E| = {de:.2e}");
        assert!(de < 1e-12, "{name}: E differs by {de:e} of its peak");
    }
}

#[test]
fn the_midpoint_dual_takes_the_scene_volume_rule_and_follows_the_jitter() {
    let dir = tempfile::tempdir().unwrap();
    let lattice = run(parse(&scene_1d("", "b = 1.6"), dir.path()));
    let files = write_sets(&lattice, dir.path(), "e");
    let dual = format!(
        "particles = \"{}\"\ndual = \"midpoints\"\njitter = 0.2\nvolumes = \"voronoi\"",
        files[0]
    );
    let sim = Simulation::new(parse(&scene_1d(&dual, "b = 1.6"), dir.path())).unwrap();
    let (e, h) = (&sim.arrangement.sets[0], &sim.arrangement.sets[1]);
    let mut x = e.axis(0).to_vec();
    x.sort_by(f64::total_cmp);
    assert_eq!(h.len(), x.len() - 1);
    for (k, y) in h.axis(0).iter().enumerate() {
        assert_eq!(y.to_bits(), (0.5 * (x[k] + x[k + 1])).to_bits());
    }
    // Voronoi cells of the generated set: the half-distances to its neighbours.
    let v = h.volumes();
    let y = h.axis(0);
    assert_eq!(
        v[1].to_bits(),
        (0.5 * ((y[1] - y[0]) + (y[2] - y[1]))).to_bits()
    );
}

#[test]
fn the_memory_estimate_counts_the_sets_of_the_files_and_of_the_dual() {
    let dir = tempfile::tempdir().unwrap();
    let lattice = run(parse(&scene_1d("", "b = 1.6"), dir.path()));
    let files = write_sets(&lattice, dir.path(), "m");
    // A coarser H file: every second H particle of the lattice.
    let h = &lattice.arrangement.sets[1];
    let keep: Vec<usize> = (0..h.len()).step_by(2).collect();
    let coarse = ParticleSet::new(
        vec![keep.iter().map(|&i| h.axis(0)[i]).collect()],
        keep.iter().map(|&i| h.volumes()[i]).collect(),
    );
    write_particles_csv(&dir.path().join("coarse.csv"), &coarse).unwrap();
    let cases = [
        format!("particles = {{ E = \"{}\", H = \"coarse.csv\" }}", files[0]),
        format!("particles = \"{}\"\ndual = \"midpoints\"", files[0]),
    ];
    for domain in cases {
        let scene = parse(&scene_1d(&domain, "b = 1.6"), dir.path());
        let mut counts = ParticleCounts::of(&read_particle_sets(&scene).unwrap());
        if let Some(rule) = scene.domain.dual {
            let n = rule.count(counts.sets[0], false);
            counts = counts.with_h_set(n);
        }
        let kernel = scene.kernel_kind().unwrap();
        let est = estimate(&scene, kernel, 1.6, Some(&counts));
        let sim = Simulation::new(scene).unwrap();
        assert_eq!(est.unknowns, sim.arrangement.unknowns() as f64, "{domain}");
        let nnz = sim.stepper.operators().nnz() as f64;
        assert!(est.nonzeros >= nnz, "{domain}: {} < {nnz}", est.nonzeros);
    }
}

/// The scene error of `text` (parsed in `dir`): its key and its one-line message.
fn scene_error(text: &str, dir: &Path) -> (String, String) {
    let err = parse_scene(text, "<test>", dir).expect_err("refused");
    let msg = err.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    match err {
        Error::Scene { key, .. } => (key, msg),
        other => panic!("not a scene error: {other:?}"),
    }
}

#[test]
fn bad_particle_files_and_duals_are_refused_naming_the_key_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let lattice = run(parse(&scene_1d("", "b = 1.6"), dir.path()));
    let f = write_sets(&lattice, dir.path(), "ok");
    let (e, h) = (&f[0], &f[1]);
    let tmz = Simulation::new(parse(&scene_tmz(""), dir.path())).unwrap();
    let t = write_sets(&tmz, dir.path(), "tmz");
    // Two particles at the same place (rows 3 and 7).
    let mut text = String::from("z\n");
    for z in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 3.0, 8.0] {
        text.push_str(&format!("{z}\n"));
    }
    std::fs::write(dir.path().join("twice.csv"), text).unwrap();

    let cases: Vec<(String, &str, Vec<&str>)> = vec![
        (
            scene_1d(
                &format!("particles = {{ E = \"{e}\", H = \"missing.csv\" }}"),
                "",
            ),
            "domain.particles.H",
            vec!["missing.csv"],
        ),
        (
            scene_1d(&format!("particles = {{ E = \"{e}\" }}"), ""),
            "domain.particles.H",
            vec!["missing", "Hy"],
        ),
        (
            scene_1d(&format!("particles = {{ H = \"{h}\" }}"), ""),
            "domain.particles.E",
            vec!["missing", "Ex"],
        ),
        (
            scene_1d(
                &format!("particles = {{ E = \"{e}\", H = \"{h}\" }}\ndual = \"midpoints\""),
                "",
            ),
            "domain.dual",
            vec![e.as_str(), h.as_str(), "table"],
        ),
        (
            scene_tmz(&format!("particles = \"{}\"\ndual = \"midpoints\"", t[0])),
            "domain.dual",
            vec![t[0].as_str(), "1-D only", "tmz"],
        ),
        (
            scene_1d("dual = \"midpoints\"", ""),
            "domain.dual",
            vec!["domain.particles"],
        ),
        (
            scene_1d(
                &format!("particles = {{ E = \"twice.csv\", H = \"{h}\" }}"),
                "",
            ),
            "domain.particles.E",
            vec!["twice.csv", "particles 3 and 7 coincide"],
        ),
        (
            scene_1d("particles = \"twice.csv\"\ndual = \"midpoints\"", ""),
            "domain.particles",
            vec!["twice.csv", "particles 3 and 7 coincide"],
        ),
        (
            scene_1d(
                &format!("particles = {{ E = \"{e}\", H = \"{h}\", Q = \"{h}\" }}"),
                "",
            ),
            "domain.particles.Q",
            vec!["unknown key", "Ex, Hy"],
        ),
        (
            scene_tmz(&format!(
                "particles = {{ E = \"{}\", H = \"{}\", Hz = \"{}\" }}",
                t[0], t[1], t[2]
            )),
            "domain.particles.Hz",
            vec!["carries no Hz"],
        ),
        (
            scene_tmz(&format!(
                "particles = {{ E = \"{}\", Ez = \"{}\", H = \"{}\" }}",
                t[0], t[0], t[1]
            )),
            "domain.particles.Ez",
            vec!["domain.particles.E"],
        ),
        (
            scene_tmz(&format!(
                "particles = {{ E = \"{}\", Hx = \"{}\" }}",
                t[0], t[1]
            )),
            "domain.particles.Hy",
            vec!["missing"],
        ),
        (
            scene_1d(
                &format!("particles = {{ E = \"{e}\", H = \"{h}\" }}\nlayout = \"same\""),
                "",
            ),
            "domain.layout",
            vec!["staggered"],
        ),
        (
            scene_1d("particles = 3", ""),
            "domain.particles",
            vec!["file name"],
        ),
    ];
    for (text, key, words) in cases {
        let (got, msg) = scene_error(&text, dir.path());
        assert_eq!(got, key, "{msg}");
        for w in words {
            assert!(msg.contains(w), "`{w}` not in: {msg}");
        }
    }
}

#[test]
fn auto_b_takes_the_layout_the_files_make_and_is_refused_where_there_is_none() {
    let dir = tempfile::tempdir().unwrap();
    let lattice = Simulation::new(parse(&scene_1d("", ""), dir.path())).unwrap();
    let f = write_sets(&lattice, dir.path(), "auto");
    let sets = format!("particles = {{ E = \"{}\", H = \"{}\" }}", f[0], f[1]);
    let from_files = parse(&scene_1d(&sets, ""), dir.path());
    assert_eq!(from_files.layout().name(), "staggered");
    let dual = format!("particles = \"{}\"\ndual = \"midpoints\"", f[0]);
    assert_eq!(
        parse(&scene_1d(&dual, ""), dir.path()).layout().name(),
        "staggered"
    );
    // 3-D with E | H: no lattice layout groups six components so.
    for (file, offset, n) in [("cube.csv", 0.0, 3), ("cube_h.csv", 0.25, 2)] {
        let mut text = String::from("x,y,z\n");
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let p = [i, j, k].map(|n| n as f64 * 0.5 + offset);
                    text.push_str(&format!("{},{},{}\n", p[0], p[1], p[2]));
                }
            }
        }
        std::fs::write(dir.path().join(file), text).unwrap();
    }
    let cube = r#"
name = "cube"
[domain]
polarization = "3d"
size = [1.0, 1.0, 1.0]
dx = 0.5
particles = { E = "cube.csv", H = "cube_h.csv" }
[time]
steps = 1
"#;
    let (key, msg) = scene_error(cube, dir.path());
    assert_eq!(key, "kernel.b", "{msg}");
    assert!(
        msg.contains("cube.csv") && msg.contains("a number"),
        "{msg}"
    );
}

#[test]
fn the_committed_particle_file_scenes_are_the_jittered_global_scene_and_its_dual() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes");
    let load = |name: &str| {
        sph_op::scene::load_scene(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let generated = run(load("irregular_1d_pulse_global.toml"));
    let from_files = run(load("irregular_1d_pulse_files.toml"));
    assert_same_bits(&generated, &from_files);
    let dual = Simulation::new(load("irregular_1d_pulse_dual.toml")).unwrap();
    let (e, h) = (&dual.arrangement.sets[0], &dual.arrangement.sets[1]);
    assert_eq!(bits(e.axis(0)), bits(generated.arrangement.sets[0].axis(0)));
    assert_eq!(h.len() + 1, e.len());
}

/// `set` with its particles in the fixed order k ↦ (7919·k) mod n (a permutation
/// when n is not a multiple of 7919), and that order.
fn shuffled(set: &ParticleSet) -> (ParticleSet, Vec<usize>) {
    let n = set.len();
    assert_ne!(n % 7919, 0);
    let order: Vec<usize> = (0..n).map(|k| (7919 * k) % n).collect();
    (set.permuted(&order), order)
}

/// The three TMz sets `sets` (Ez, Hx, Hy) written shuffled to `<dir>/<name><k>.csv`:
/// the `particles = { … }` line naming them, the sets as written and their orders.
fn write_shuffled_tmz(
    sets: &[ParticleSet],
    dir: &Path,
    name: &str,
) -> (String, Vec<ParticleSet>, Vec<Vec<usize>>) {
    let mut files = Vec::new();
    let mut written = Vec::new();
    let mut orders = Vec::new();
    for (k, set) in sets.iter().enumerate() {
        let (s, order) = shuffled(set);
        let file = format!("{name}{k}.csv");
        write_particles_csv(&dir.join(&file), &s).unwrap();
        files.push(file);
        written.push(s);
        orders.push(order);
    }
    let line = format!(
        "particles = {{ Ez = \"{}\", Hx = \"{}\", Hy = \"{}\" }}",
        files[0], files[1], files[2]
    );
    (line, written, orders)
}

/// A TMz line current in a 2 m × 2 m box (Δx = 0.1 m, b = 1.0 Δx) with a DFT of Ez
/// and every component written at the end; `domain` are extra lines of its table.
fn scene_tmz_outputs(domain: &str) -> String {
    scene_tmz(domain).replace(
        "[[source]]",
        "[[dft]]\nfrequencies = [1.5e8]\ncomponents = [\"Ez\"]\n[[source]]",
    )
}

fn run_to(scene: Scene, dir: &Path) -> Simulation {
    let mut sim = Simulation::new(scene).unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        ..RunOptions::default()
    };
    sim.run(&opts).unwrap();
    sim
}

/// Coordinates (rows of `dim`) and the last snapshot of component `c` in run folder
/// `dir`, and the raw element bytes of its DFT file `dft/<c>_0.npy` if there is one.
fn outputs(dir: &Path, c: &str) -> (Vec<f64>, Vec<f64>, Option<Vec<u8>>) {
    let (_, coords) = sph_op::io::read_npy_f64(&dir.join(format!("coords_{c}.npy"))).unwrap();
    let mut snaps: Vec<_> = std::fs::read_dir(dir.join("snapshots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            name.starts_with(&format!("{c}_")) && name.ends_with(".npy")
        })
        .collect();
    snaps.sort();
    let (_, last) = sph_op::io::read_npy_f64(snaps.last().expect("a snapshot")).unwrap();
    let dft = std::fs::read(dir.join(format!("dft/{c}_0.npy")))
        .ok()
        .map(|bytes| {
            // complex128 elements, 16 bytes each, after the header.
            bytes[bytes.len() - 16 * last.len()..].to_vec()
        });
    (coords, last, dft)
}

/// The complex128 elements `bytes` (16 bytes each) in the order `order`.
fn complex_rows(bytes: &[u8], order: &[usize]) -> Vec<u8> {
    order
        .iter()
        .flat_map(|&i| bytes[16 * i..16 * i + 16].to_vec())
        .collect()
}

fn positions(set: &ParticleSet) -> Vec<f64> {
    (0..set.len())
        .flat_map(|i| (0..set.dim()).map(move |a| set.axis(a)[i]))
        .collect()
}

#[test]
fn a_shuffled_lattice_file_is_stepped_as_the_lattice_and_written_in_the_file_order() {
    let dir = tempfile::tempdir().unwrap();
    let lattice = run_to(
        parse(&scene_tmz_outputs(""), dir.path()),
        &dir.path().join("lattice"),
    );
    let (sets, _, orders) = write_shuffled_tmz(&lattice.arrangement.sets, dir.path(), "shuffled");
    let from_file = run_to(
        parse(&scene_tmz_outputs(&sets), dir.path()),
        &dir.path().join("file"),
    );
    // Stepped in the generator's order: the lattice's operators and fields, bitwise.
    for (a, b) in lattice
        .arrangement
        .sets
        .iter()
        .zip(&from_file.arrangement.sets)
    {
        assert_eq!(bits(&positions(a)), bits(&positions(b)));
    }
    assert_same_bits(&lattice, &from_file);
    // Written in the file's order: row i of every output is the file's particle i.
    for (k, c) in ["Ez", "Hx", "Hy"].into_iter().enumerate() {
        let (coords, snap, dft) = outputs(&dir.path().join("file"), c);
        let (lat_coords, lat_snap, lat_dft) = outputs(&dir.path().join("lattice"), c);
        let order = &orders[k];
        assert_eq!(
            bits(&coords),
            bits(&positions(&lattice.arrangement.sets[k].permuted(order)))
        );
        assert_eq!(coords.len(), lat_coords.len());
        let expect: Vec<f64> = order.iter().map(|&i| lat_snap[i]).collect();
        assert_eq!(bits(&snap), bits(&expect), "{c} snapshot");
        assert!(snap.iter().any(|v| *v != 0.0));
        if let (Some(d), Some(ld)) = (dft, lat_dft) {
            assert_eq!(d, complex_rows(&ld, order), "{c} DFT");
        } else {
            assert_ne!(c, "Ez", "the Ez DFT is written");
        }
    }
}

#[test]
fn a_jittered_set_gives_the_same_outputs_in_any_file_order() {
    let dir = tempfile::tempdir().unwrap();
    let jittered = run(parse(
        &scene_tmz_outputs("jitter = 0.2\nseed = 3"),
        dir.path(),
    ));
    let mut given = Vec::new();
    let mut mixed = Vec::new();
    let mut orders = Vec::new();
    for (k, set) in jittered.arrangement.sets.iter().enumerate() {
        let (s, order) = shuffled(set);
        for (name, set, list) in [("given", set, &mut given), ("mixed", &s, &mut mixed)] {
            let file = format!("{name}{k}.csv");
            write_particles_csv(&dir.path().join(&file), set).unwrap();
            list.push(file);
        }
        orders.push(order);
    }
    let scene = |f: &[String]| {
        let sets = format!(
            "particles = {{ Ez = \"{}\", Hx = \"{}\", Hy = \"{}\" }}",
            f[0], f[1], f[2]
        );
        parse(&scene_tmz_outputs(&sets), dir.path())
    };
    let a = run_to(scene(&given), &dir.path().join("given"));
    let b = run_to(scene(&mixed), &dir.path().join("mixed"));
    // The same stepped order from either file, so bitwise the same run.
    assert_same_bits(&a, &b);
    for (k, c) in ["Ez", "Hx", "Hy"].into_iter().enumerate() {
        let (ca, sa, da) = outputs(&dir.path().join("given"), c);
        let (cb, sb, db) = outputs(&dir.path().join("mixed"), c);
        let order = &orders[k];
        let dim = 2;
        let pick = |v: &[f64], width: usize| -> Vec<f64> {
            order
                .iter()
                .flat_map(|&i| v[width * i..width * (i + 1)].to_vec())
                .collect()
        };
        assert_eq!(bits(&cb), bits(&pick(&ca, dim)), "{c} coordinates");
        assert_eq!(bits(&sb), bits(&pick(&sa, 1)), "{c} snapshot");
        if let (Some(da), Some(db)) = (da, db) {
            assert_eq!(db, complex_rows(&da, order), "{c} DFT");
        }
    }
    // A jittered lattice in its generator's order is already in scanline order (no
    // row moves by half a spacing); the shuffled file was reordered.
    let ez = a.arrangement.set_of(Component::Ez);
    assert!(a.arrangement.given_order(ez).is_none());
    assert!(b.arrangement.given_order(ez).is_some());
}

#[test]
fn a_shuffled_3d_file_run_is_drawn_on_its_mid_plane_as_the_lattice_is() {
    let dir = tempfile::tempdir().unwrap();
    let text = |domain: &str| {
        format!(
            r#"
name = "sets_3d"
[domain]
polarization = "3d"
layout = "yee"
size = [0.6, 0.6, 0.6]
dx = 0.1
{domain}
[kernel]
b = 0.3
[time]
steps = 8
[[source]]
component = "Ez"
type = "current"
position = [0.3, 0.3, 0.3]
profile = {{ kind = "ricker", frequency = 3.0e8 }}
"#
        )
    };
    let lattice = run_to(parse(&text(""), dir.path()), &dir.path().join("lattice"));
    let names = ["Ex", "Ey", "Ez", "Hx", "Hy", "Hz"];
    let files: Vec<String> = names
        .iter()
        .map(|c| {
            let set = lattice.arrangement.set(Component::parse(c).unwrap());
            let file = format!("cube_{c}.csv");
            write_particles_csv(&dir.path().join(&file), &shuffled(set).0).unwrap();
            format!("{c} = \"{file}\"")
        })
        .collect();
    let domain = format!("particles = {{ {} }}", files.join(", "));
    let from_file = run_to(parse(&text(&domain), dir.path()), &dir.path().join("file"));
    assert_same_bits(&lattice, &from_file);
    // dt_max is the lattice's closed form both ways: by index arithmetic on the
    // generated sets, from the positions on the file's.
    assert!(from_file.arrangement.lattice_sites.is_empty());
    assert_eq!(
        (lattice.stability.method, from_file.stability.method),
        ("lattice", "lattice")
    );
    let draw = |sim: &Simulation, run: &str| {
        sph_op::plot::write_run_figures(sim, &dir.path().join(run))
            .unwrap_or_else(|e| panic!("{run}: {e}"))
    };
    // The components with particles in the mid layer, the same for both.
    let drawn = draw(&lattice, "lattice");
    assert!(!drawn.is_empty());
    assert_eq!(draw(&from_file, "file"), drawn);
}

#[test]
fn an_operator_file_keeps_the_order_given_and_refuses_one_that_is_not_a_permutation() {
    let dir = tempfile::tempdir().unwrap();
    let lattice = run(parse(&scene_tmz_outputs(""), dir.path()));
    let (sets, _, _) = write_shuffled_tmz(&lattice.arrangement.sets, dir.path(), "given");
    let text = scene_tmz_outputs(&sets);
    let model = sph_op::simulation::Model::build(&parse(&text, dir.path())).unwrap();
    let path = dir.path().join("ops.sphop");
    sph_op::store::write_operator_file(&path, &model, &text).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 2);
    let loaded = sph_op::store::read_operator_file(&path).unwrap().model;
    for k in 0..model.arrangement.sets.len() {
        assert_eq!(
            loaded.arrangement.given_order(k),
            model.arrangement.given_order(k)
        );
    }
    // Stepped from the file, the outputs come in the file's order as a fresh run's.
    let direct = run_to(parse(&text, dir.path()), &dir.path().join("direct"));
    let mut from_ops = Simulation::from_model(parse(&text, dir.path()), loaded).unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.path().join("ops")),
        ..RunOptions::default()
    };
    from_ops.run(&opts).unwrap();
    assert_eq!(bits(direct.stepper.e()), bits(from_ops.stepper.e()));
    for c in ["Ez", "Hx", "Hy"] {
        let (ca, sa, _) = outputs(&dir.path().join("direct"), c);
        let (cb, sb, _) = outputs(&dir.path().join("ops"), c);
        assert_eq!(bits(&ca), bits(&cb), "{c} coordinates");
        assert_eq!(bits(&sa), bits(&sb), "{c} snapshot");
    }
    // The last set's order with its first index repeated: refused, naming the set.
    let n = model.arrangement.sets[2].len();
    let mut bad = bytes.clone();
    let end = bad.len() - 4;
    let (first, last) = (end - 8 * n, end - 8);
    let repeated: [u8; 8] = bad[first..first + 8].try_into().unwrap();
    bad[last..end].copy_from_slice(&repeated);
    let crc = crc32fast::hash(&bad[8..end]);
    bad[end..].copy_from_slice(&crc.to_le_bytes());
    let bad_path = dir.path().join("bad.sphop");
    std::fs::write(&bad_path, &bad).unwrap();
    let e = sph_op::store::read_operator_file(&bad_path).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("particle set 2") && text.contains("not a permutation"),
        "{text}"
    );
}

#[test]
fn a_correction_refused_on_a_file_set_names_the_particle_by_its_place_in_the_file() {
    // b = 0.6 Δx on a 30 %-jittered Yee set: some support holds too few neighbours for
    // the three conditions of the global correction.
    let dir = tempfile::tempdir().unwrap();
    let jittered = Simulation::new(parse(&scene_tmz("jitter = 0.3\nseed = 5"), dir.path()))
        .unwrap()
        .arrangement;
    let (sets, written, _) = write_shuffled_tmz(&jittered.sets, dir.path(), "mixed");
    let text = scene_tmz(&sets).replace("b = 1.0", "b = 0.6\ncorrection = \"global\"");
    let reason = match Simulation::new(parse(&text, dir.path())) {
        Err(Error::Scene { key, reason }) if key == "kernel.b" => reason,
        Err(e) => panic!("expected a kernel.b error, got {e}"),
        Ok(_) => panic!("expected a kernel.b error, got a simulation"),
    };
    // "… infeasible at the <C> particle at (x, y, z) (particle R of its file, counting
    // from 0; index I in the order stepped): …"
    let after = |s: &str, tag: &str| {
        s[s.find(tag).unwrap_or_else(|| panic!("{reason}")) + tag.len()..].to_string()
    };
    let name = after(&reason, "infeasible at the ");
    let name = name.split(' ').next().unwrap();
    let at = after(&reason, "particle at (");
    let xyz: Vec<f64> = at
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.trim().parse().unwrap())
        .collect();
    let row: usize = after(&reason, "(particle ")
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        reason.contains("of its file, counting from 0; index"),
        "{reason}"
    );
    let k = ["Ez", "Hx", "Hy"]
        .iter()
        .position(|c| *c == name)
        .expect("a TMz component");
    let p = written[k].position(row);
    assert!(
        (p[0] - xyz[0]).abs() < 1e-6 && (p[1] - xyz[1]).abs() < 1e-6,
        "{reason}: row {row} is {p:?}"
    );
}

#[test]
fn the_export_of_a_file_scene_is_in_the_order_of_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let lattice_text = scene_tmz_outputs("");
    let lattice = sph_op::simulation::Model::build(&parse(&lattice_text, dir.path())).unwrap();
    let (sets, _, orders) = write_shuffled_tmz(&lattice.arrangement.sets, dir.path(), "given");
    let text = scene_tmz_outputs(&sets);
    let from_files = sph_op::simulation::Model::build(&parse(&text, dir.path())).unwrap();
    let export = |model: &sph_op::simulation::Model, scene: &str, name: &str| {
        let ops = dir.path().join(format!("{name}.sphop"));
        sph_op::store::write_operator_file(&ops, model, scene).unwrap();
        let out = dir.path().join(name);
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_sph-op"))
            .args([
                "export",
                ops.to_str().unwrap(),
                "--format",
                "mtx",
                "-o",
                out.to_str().unwrap(),
            ])
            .status()
            .unwrap();
        assert!(status.success());
        out
    };
    let (a, b) = (
        export(&lattice, &lattice_text, "lattice"),
        export(&from_files, &text, "files"),
    );
    // Entry k of a vector as the files give it is lattice entry offset + order[k].
    let vector_order = |blocks: &[sph_op::maxwell::ComponentBlock]| -> Vec<usize> {
        blocks
            .iter()
            .flat_map(|blk| orders[blk.set].iter().map(move |&i| blk.offset + i))
            .collect()
    };
    let ops = &lattice.operators;
    let (e, h) = (vector_order(&ops.e_blocks), vector_order(&ops.h_blocks));
    for (name, rows, cols) in [("C_EH", &e, &h), ("C_HE", &h, &e)] {
        let m = sph_op::io::read_matrix_market(&a.join(format!("{name}.mtx"))).unwrap();
        let n = sph_op::io::read_matrix_market(&b.join(format!("{name}.mtx"))).unwrap();
        assert_eq!(m.nnz(), n.nnz(), "{name}");
        for (r, &lr) in rows.iter().enumerate() {
            let row = n.outer_view(r).unwrap();
            let cols_sorted = row.indices().windows(2).all(|w| w[0] < w[1]);
            assert!(cols_sorted, "{name} row {r}");
            for (c, &v) in row.iter() {
                assert_eq!(
                    m.get(lr, cols[c]).map(|x| x.to_bits()),
                    Some(v.to_bits()),
                    "{name} ({r}, {c})"
                );
            }
        }
    }
    for (k, c) in ["Ez", "Hx", "Hy"].into_iter().enumerate() {
        let (_, coords) = sph_op::io::read_npy_f64(&b.join(format!("coords_{c}.npy"))).unwrap();
        let file = dir.path().join(format!("given{k}.csv"));
        let written = sph_op::io::read_particles(&file, 2, None).unwrap();
        let expected: Vec<f64> = (0..written.len())
            .flat_map(|i| written.position(i)[..2].to_vec())
            .collect();
        assert_eq!(bits(&coords), bits(&expected), "{c} coordinates");
    }
    for (w, order) in [("E", &e), ("H", &h)] {
        let (_, lw) = sph_op::io::read_npy_f64(&a.join(format!("energy_weights_{w}.npy"))).unwrap();
        let (_, fw) = sph_op::io::read_npy_f64(&b.join(format!("energy_weights_{w}.npy"))).unwrap();
        let expected: Vec<f64> = order.iter().map(|&i| lw[i]).collect();
        assert_eq!(bits(&fw), bits(&expected), "energy weights {w}");
    }
    let meta = std::fs::read_to_string(b.join("meta.json")).unwrap();
    assert!(
        meta.contains("as the particle files list the particles"),
        "{meta}"
    );
}
