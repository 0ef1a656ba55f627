//! `sph-op step`: the JSON summary, the output folder, and the refusals.
//!
//! Scenes are the small fixtures in `tests/data/scenes/`.

#[path = "common/python_modules.rs"]
mod python_modules;
use python_modules::python_can_import_or_fail;
use serde_json::Value;
use sph_op::io::read_npy_f64;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenes")
        .join(name)
}

fn sph_op(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph-op"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Runs `step SCENE --json -o OUT`; returns the parsed stdout.
fn step_json(scene_file: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "step",
        scene_file.to_str().unwrap(),
        "--json",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = sph_op(&args, out.parent().unwrap());
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    assert!(o.status.success(), "exit {:?}\n{stderr}", o.status);
    assert!(!stderr.contains("panicked"), "{stderr}");
    serde_json::from_str(stdout.trim())
        .unwrap_or_else(|e| panic!("stdout is not one JSON object ({e}):\n{stdout}"))
}

/// The keys every summary carries, with their types.
fn check_summary_keys(v: &Value) {
    let obj = v.as_object().expect("a JSON object");
    for key in ["steps", "particles", "nnz"] {
        assert!(obj.get(key).and_then(Value::as_u64).is_some(), "{key}: {v}");
    }
    for key in ["dt", "dt_max", "courant", "wall_s"] {
        let x = obj.get(key).and_then(Value::as_f64);
        assert!(x.is_some_and(|x| x.is_finite() && x > 0.0), "{key}: {v}");
    }
    let drift = obj.get("energy_drift").expect("energy_drift key");
    assert!(drift.is_null() || drift.is_f64(), "energy_drift: {drift}");
    let err = obj.get("error").expect("error key");
    if !err.is_null() {
        let e = err.as_object().expect("error is an object or null");
        for key in ["rel_l2", "max_abs"] {
            assert!(
                e.get(key)
                    .and_then(Value::as_f64)
                    .is_some_and(f64::is_finite),
                "error.{key}: {err}"
            );
        }
    }
}

/// Asserts a failed run: non-zero exit, `error: ` on stderr naming every `names`, no
/// panic, nothing on stdout.
fn assert_refused(o: &Output, names: &[&str]) {
    let stderr = text(&o.stderr);
    assert!(!o.status.success(), "accepted; stderr:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    for n in names {
        assert!(stderr.contains(n), "stderr does not name `{n}`:\n{stderr}");
    }
    assert!(text(&o.stdout).trim().is_empty(), "{}", text(&o.stdout));
}

#[test]
fn step_json_prints_the_summary_and_writes_the_outputs() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("run");
    let v = step_json(&scene("pulse_1d.toml"), &out, &[]);
    check_summary_keys(&v);
    assert_eq!(v["steps"], 40);
    let courant = v["courant"].as_f64().unwrap();
    let (dt, dt_max) = (v["dt"].as_f64().unwrap(), v["dt_max"].as_f64().unwrap());
    assert!((courant - 0.9).abs() < 1e-12, "courant {courant}");
    assert!((dt / dt_max - courant).abs() < 1e-12);
    let err = v["error"].as_object().expect("the scene names a reference");
    assert!(err["rel_l2"].as_f64().unwrap() < 0.1, "{v}");

    // summary.json holds the same summary.
    let file: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("summary.json")).expect("summary.json"),
    )
    .expect("summary.json parses");
    assert_eq!(file, v);

    // probes.csv: a header and one row per step.
    let probes = std::fs::read_to_string(out.join("probes.csv")).expect("probes.csv");
    let mut lines = probes.lines();
    assert_eq!(lines.next(), Some("step,t_Ex_6m,Ex_6m"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 40);
    assert!(rows[39].starts_with("40,"), "{}", rows[39]);

    // Coordinates and snapshots every 20 steps, for both components.
    for c in ["Ex", "Hy"] {
        let (shape, xy) = read_npy_f64(&out.join(format!("coords_{c}.npy"))).expect("coordinates");
        assert_eq!(shape.len(), 2);
        assert_eq!(shape[1], 1, "1-D coordinates");
        assert_eq!(xy.len(), shape[0]);
        for step in [20, 40] {
            let p = out.join("snapshots").join(format!("{c}_{step:06}.npy"));
            let (s, values) = read_npy_f64(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            assert_eq!(s, vec![shape[0]], "{p:?}");
            assert!(values.iter().all(|x| x.is_finite()));
            assert!(values.iter().any(|x| *x != 0.0), "{p:?} is all zero");
        }
    }
    let snapshots = std::fs::read_dir(out.join("snapshots")).unwrap().count();
    assert_eq!(snapshots, 4, "two components at steps 20 and 40");
}

#[test]
fn step_json_on_a_2d_scene() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("tmz");
    let v = step_json(&scene("line_current_tmz.toml"), &out, &["--steps", "45"]);
    check_summary_keys(&v);
    assert_eq!(v["steps"], 45, "--steps overrides the scene");
    assert!(v["error"].is_object(), "{v}");
    assert!(out.join("summary.json").is_file());
    assert!(out.join("probes.csv").is_file());
    for c in ["Ez", "Hx", "Hy"] {
        assert!(out.join(format!("coords_{c}.npy")).is_file(), "coords_{c}");
        let p = out.join("snapshots").join(format!("{c}_000045.npy"));
        assert!(p.is_file(), "{p:?}: the last step is always written");
    }
}

#[test]
fn scene_without_reference_or_probes() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("plain");
    let v = step_json(&scene("no_reference.toml"), &out, &[]);
    check_summary_keys(&v);
    assert!(v["error"].is_null(), "{v}");
    assert!(out.join("summary.json").is_file());
    assert!(!out.join("probes.csv").exists(), "no probes, no probes.csv");
}

#[test]
fn bad_key_is_refused_naming_the_key() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let o = sph_op(
        &["step", scene("bad_key.toml").to_str().unwrap(), "--json"],
        tmp.path(),
    );
    assert_refused(&o, &["domain.dxx", "unknown field", "bad_key.toml"]);
    assert!(!tmp.path().join("out").exists(), "nothing written");
}

#[test]
fn bad_value_is_refused_naming_the_key() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let o = sph_op(
        &["step", scene("bad_value.toml").to_str().unwrap()],
        tmp.path(),
    );
    assert_refused(&o, &["source[0].profile.frequency", "positive"]);
}

#[test]
fn missing_scene_file_is_named() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let o = sph_op(&["step", "no_such_scene.toml", "--json"], tmp.path());
    assert_refused(&o, &["no_such_scene.toml"]);
}

#[test]
fn zero_steps_are_refused() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let o = sph_op(
        &[
            "step",
            scene("pulse_1d.toml").to_str().unwrap(),
            "--steps",
            "0",
            "-o",
            tmp.path().join("run").to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_refused(&o, &["--steps"]);
    assert!(!tmp.path().join("run").exists(), "nothing written");
}

#[test]
fn embedded_default_scene_runs() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let o = sph_op(&["step", "--steps", "5", "--json"], tmp.path());
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let v: Value = serde_json::from_str(stdout.trim()).expect("one JSON object");
    check_summary_keys(&v);
    assert_eq!(v["steps"], 5);
    assert_eq!(v["scene"], "default_tmz");
    assert!(
        v["error"].is_object(),
        "the default names its reference: {v}"
    );
    // Written to out/<scene name> under the working directory by default.
    assert!(tmp.path().join("out/default_tmz/summary.json").is_file());
}

/// `scene` with `[output]` (and whatever else `extra` holds) appended; written to
/// `dir/name`.
fn scene_with(dir: &Path, name: &str, fixture: &str, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(scene(fixture)).expect("fixture");
    let p = dir.join(name);
    std::fs::write(&p, format!("{text}\n{extra}\n")).expect("scene written");
    p
}

/// Width and height of a PNG (its IHDR chunk), after checking the signature.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{path:?} is not a PNG"
    );
    assert_eq!(&bytes[12..16], b"IHDR", "{path:?}");
    let be = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
    (be(16), be(20))
}

/// The RGB pixels of a PNG.
fn png_pixels(path: &Path) -> Vec<[u8; 3]> {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(path).expect("png"),
    ));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("png size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf[..info.buffer_size()]
        .chunks(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect()
}

fn pictures(out: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(out.join("plots"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn step_leaves_pictures_of_the_last_fields_and_the_probes_unless_no_plots() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("run");
    let v = step_json(&scene("line_current_tmz.toml"), &out, &[]);
    assert_eq!(
        pictures(&out),
        ["Ez.png", "Hx.png", "Hy.png", "probes.png"],
        "one map per component and the probe traces"
    );
    for c in ["Ez", "Hx", "Hy"] {
        let p = out.join(format!("plots/{c}.png"));
        assert_eq!(png_size(&p), (900, 900), "{c}");
        assert!(
            std::fs::metadata(&p).unwrap().len() > 10_000,
            "{c}: a map, not a blank"
        );
        let listed = format!("plots/{c}.png");
        assert!(
            v["files"]
                .as_array()
                .unwrap()
                .iter()
                .any(|f| f == &listed[..]),
            "summary lists {listed}: {}",
            v["files"]
        );
    }
    assert_eq!(png_size(&out.join("plots/probes.png")), (1000, 600));
    // A map shows the field: red and blue cells, not only white.
    let px = png_pixels(&out.join("plots/Ez.png"));
    assert!(px.iter().any(|p| p[0] > 150 && p[2] < 100), "red cells");
    assert!(px.iter().any(|p| p[2] > 150 && p[0] < 80), "blue cells");

    // The same folder with --no-plots: the earlier pictures are gone, none is listed.
    let v = step_json(&scene("line_current_tmz.toml"), &out, &["--no-plots"]);
    assert!(pictures(&out).is_empty(), "{:?}", pictures(&out));
    assert!(!v["files"].to_string().contains("plots/"), "{}", v["files"]);
}

#[test]
fn a_1d_run_leaves_line_plots() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("run");
    step_json(&scene("pulse_1d.toml"), &out, &[]);
    assert_eq!(pictures(&out), ["Ex.png", "Hy.png", "probes.png"]);
    assert_eq!(png_size(&out.join("plots/Ex.png")), (1000, 600));
}

#[test]
fn objects_are_outlined_on_the_maps() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let black = |out: &Path| {
        png_pixels(&out.join("plots/Ez.png"))
            .iter()
            .filter(|p| **p == [0, 0, 0])
            .count()
    };
    let plain = tmp.path().join("plain");
    step_json(&scene("line_current_tmz.toml"), &plain, &[]);
    let with = tmp.path().join("with");
    let sc = scene_with(
        tmp.path(),
        "object.toml",
        "line_current_tmz.toml",
        "[[object]]\nshape = \"circle\"\ncenter = [2.0, 2.0]\nradius = 1.0\neps_r = 4.0",
    );
    step_json(&sc, &with, &[]);
    // The circle (radius 1 m of a 4 m square drawn about 640 px wide: 1000 px
    // around) is drawn 2 px wide in black, a colour the field map never uses.
    let (a, b) = (black(&plain), black(&with));
    assert!(
        b > a + 1000,
        "{a} black pixels without the object, {b} with it"
    );
}

#[test]
fn vtk_snapshots_read_back_with_meshio_equal_the_npy_ones() {
    if !python_can_import_or_fail(
        "meshio, numpy",
        "the VTK read-back",
        "SPH_OP_REQUIRE_MESHIO",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().expect("temp dir");
    let sc = scene_with(
        tmp.path(),
        "vtk.toml",
        "line_current_tmz.toml",
        "[output]\nsnapshot_every = 25\nformat = [\"npy\", \"vtk\"]",
    );
    let out = tmp.path().join("run");
    let v = step_json(&sc, &out, &["--no-plots"]);
    for f in ["E.pvd", "Hx.pvd", "Hy.pvd"] {
        assert!(
            v["files"].as_array().unwrap().iter().any(|x| x == f),
            "summary lists {f}: {}",
            v["files"]
        );
    }
    assert_eq!(v["last_snapshot"], "snapshots/Hy_000060.vtu");
    let checked = check_vtk(&out);
    assert_eq!(checked["files"], 9, "{checked}");
    for (group, comps) in [("E", ["Ez"]), ("Hx", ["Hx"]), ("Hy", ["Hy"])] {
        assert_eq!(
            checked["groups"][group]["components"],
            serde_json::json!(comps)
        );
        assert_eq!(
            checked["groups"][group]["steps"],
            serde_json::json!([25, 50, 60])
        );
    }
}

#[test]
fn vtk_only_output_writes_no_npy() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let sc = scene_with(
        tmp.path(),
        "vtk.toml",
        "line_current_tmz.toml",
        "[output]\nformat = [\"vtk\"]",
    );
    let out = tmp.path().join("run");
    step_json(&sc, &out, &["--no-plots"]);
    let mut names: Vec<String> = std::fs::read_dir(out.join("snapshots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["E_000060.vtu", "Hx_000060.vtu", "Hy_000060.vtu"]);
    assert!(!out.join("coords_Ez.npy").exists());
}

/// Runs tests/python/check_vtk_snapshots.py on `run`; returns its JSON report.
pub fn check_vtk(run: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_vtk_snapshots.py");
    let o = Command::new("python3")
        .arg(&script)
        .arg(run)
        .output()
        .expect("python3 runs");
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", text(&o.stderr));
    serde_json::from_str(stdout.trim()).expect("one JSON object")
}
