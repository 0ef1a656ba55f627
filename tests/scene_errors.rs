//! Every bad scene is refused with `Error::Scene` (or `Error::Unstable` for a time
//! step above dt_max) whose message names the TOML key path and the reason; none
//! panics.

use sph_op::scene::parse_scene;
use sph_op::simulation::Simulation;
use sph_op::Error;
use std::path::Path;

/// A small valid 1-D scene; the cases below change one thing in it.
const BASE: &str = r#"
name = "ok"
[domain]
polarization = "1d"
size = [2.0]
dx = 0.05
[kernel]
name = "cubic"
[time]
steps = 10
courant = 0.9
[[source]]
component = "Ex"
type = "hard"
position = [1.0]
profile = { kind = "gaussian", width = 1e-9 }
[[probe]]
component = "Ex"
position = [0.5]
"#;

/// BASE with the first line equal to `from` replaced by `to` (which may be empty or
/// several lines).
fn edit(from: &str, to: &str) -> String {
    assert!(
        BASE.lines().any(|l| l == from),
        "test bug: `{from}` not in BASE"
    );
    let mut done = false;
    BASE.lines()
        .map(|l| {
            if !done && l == from {
                done = true;
                to.to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Parses (and, if that succeeds, builds) the scene; returns the error.
fn error_of(text: &str) -> Error {
    match parse_scene(text, "<test>", Path::new(".")) {
        Err(e) => e,
        Ok(scene) => match Simulation::new(scene) {
            Err(e) => e,
            Ok(_) => panic!("scene accepted:\n{text}"),
        },
    }
}

/// The error is `Error::Scene` with `key` as its key path (exactly) and a message
/// containing every one of `reason`.
fn assert_scene_error(text: &str, key: &str, reason: &[&str]) {
    let e = error_of(text);
    let shown = e.to_string();
    println!("{shown}");
    match &e {
        Error::Scene { key: k, .. } => assert_eq!(k, key, "key path of: {shown}"),
        other => panic!("expected Error::Scene for `{key}`, got {other:?}"),
    }
    assert!(
        shown.contains(&format!("`{key}`")),
        "message does not name `{key}`: {shown}"
    );
    for r in reason {
        assert!(shown.contains(r), "message lacks `{r}`: {shown}");
    }
}

#[test]
fn base_scene_is_valid() {
    let scene = parse_scene(BASE, "<test>", Path::new(".")).expect("valid");
    Simulation::new(scene).expect("builds");
}

#[test]
fn missing_domain_table() {
    let text = BASE
        .replace("[domain]\n", "")
        .replace("polarization = \"1d\"\n", "")
        .replace("size = [2.0]\n", "")
        .replace("dx = 0.05\n", "");
    assert_scene_error(&text, "<top level>", &["missing field `domain`"]);
}

#[test]
fn toml_syntax_errors_are_one_line_naming_the_line() {
    let duplicate = edit("dx = 0.05", "dx = 0.05\ndx = 0.1");
    let unclosed = edit("[kernel]", "[kernel");
    assert_scene_error(
        &duplicate,
        "<top level>",
        &["duplicate key at `dx`", "line 7"],
    );
    assert_scene_error(&unclosed, "<top level>", &["expected `]`", "line 7"]);
    for text in [duplicate, unclosed] {
        let shown = error_of(&text).to_string();
        assert_eq!(shown.lines().count(), 1, "not one line: {shown}");
    }
}

#[test]
fn missing_domain_dx() {
    assert_scene_error(&edit("dx = 0.05", ""), "domain", &["missing field `dx`"]);
}

#[test]
fn mistyped_dx_key() {
    assert_scene_error(
        &edit("dx = 0.05", "dxx = 0.05"),
        "domain.dxx",
        &["unknown field `dxx`"],
    );
}

#[test]
fn mistyped_courant_key() {
    assert_scene_error(
        &edit("courant = 0.9", "couran = 0.9"),
        "time.couran",
        &["unknown field `couran`"],
    );
}

#[test]
fn negative_dx() {
    assert_scene_error(
        &edit("dx = 0.05", "dx = -0.05"),
        "domain.dx",
        &["positive", "-0.05"],
    );
}

#[test]
fn negative_profile_frequency() {
    assert_scene_error(
        &edit(
            "profile = { kind = \"gaussian\", width = 1e-9 }",
            "profile = { kind = \"ricker\", frequency = -1e8 }",
        ),
        "source[0].profile.frequency",
        &["positive", "-100000000"],
    );
}

#[test]
fn zero_profile_width() {
    assert_scene_error(
        &edit(
            "profile = { kind = \"gaussian\", width = 1e-9 }",
            "profile = { kind = \"gaussian\", width = 0.0 }",
        ),
        "source[0].profile.width",
        &["positive", "got 0"],
    );
}

#[test]
fn zero_initial_pulse_width() {
    let text = BASE.to_string() + "[initial]\ncenter = 1.0\nwidth = 0.0\n";
    assert_scene_error(&text, "initial.width", &["positive", "got 0"]);
}

#[test]
fn source_outside_domain() {
    assert_scene_error(
        &edit("position = [1.0]", "position = [2.5]"),
        "source[0].position",
        &["outside the domain", "2.5"],
    );
}

#[test]
fn probe_outside_domain() {
    assert_scene_error(
        &edit("position = [0.5]", "position = [-0.1]"),
        "probe[0].position",
        &["outside the domain", "-0.1"],
    );
}

#[test]
fn unknown_component() {
    assert_scene_error(
        &edit("component = \"Ex\"", "component = \"Ew\""),
        "source[0].component",
        &["unknown component `Ew`"],
    );
}

#[test]
fn component_not_in_polarization() {
    assert_scene_error(
        &edit("component = \"Ex\"", "component = \"Hz\""),
        "source[0].component",
        &["Hz", "not part of polarization `1d`"],
    );
}

#[test]
fn probe_component_not_in_polarization() {
    let text = BASE.replace(
        "[[probe]]\ncomponent = \"Ex\"",
        "[[probe]]\ncomponent = \"Ez\"",
    );
    assert_scene_error(
        &text,
        "probe[0].component",
        &["Ez", "not part of polarization"],
    );
}

#[test]
fn unknown_output_format() {
    assert_scene_error(
        &format!("{BASE}\n[output]\nformat = [\"npy\", \"vtu\"]\n"),
        "output.format[1]",
        &["unknown format `vtu`", "npy or vtk"],
    );
    assert_scene_error(
        &format!("{BASE}\n[output]\nformat = []\n"),
        "output.format",
        &["lists no format"],
    );
}

#[test]
fn unknown_kernel_name() {
    assert_scene_error(
        &edit("name = \"cubic\"", "name = \"septic\""),
        "kernel.name",
        &["unknown kernel `septic`"],
    );
}

#[test]
fn dt_above_dt_max_is_unstable() {
    // dt_max ≈ Δx/c = 1.67e-10 s for this nearest-neighbour 1-D scene; 1e-9 s is six
    // times that.
    let e = error_of(&edit("courant = 0.9", "dt = 1e-9"));
    let shown = e.to_string();
    println!("{shown}");
    assert!(
        matches!(e, Error::Unstable(_)),
        "expected Unstable, got {e:?}"
    );
    assert!(shown.contains("`time.dt`"), "{shown}");
    assert!(shown.contains("dt/dt_max"), "{shown}");
    assert!(shown.contains("allow_unstable"), "{shown}");
}

#[test]
fn courant_at_1_5() {
    assert_scene_error(
        &edit("courant = 0.9", "courant = 1.5"),
        "time.courant",
        &["1.5", "stability limit"],
    );
}

#[test]
fn both_steps_and_duration() {
    assert_scene_error(
        &edit("steps = 10", "steps = 10\nduration = 1e-9"),
        "time",
        &["`steps`", "`duration`", "not both"],
    );
}

#[test]
fn neither_steps_nor_duration() {
    assert_scene_error(&edit("steps = 10", ""), "time", &["missing", "`steps`"]);
}

#[test]
fn unknown_profile_kind() {
    let e = error_of(&edit(
        "profile = { kind = \"gaussian\", width = 1e-9 }",
        "profile = { kind = \"chirp\", frequency = 1e8 }",
    ));
    let shown = e.to_string();
    println!("{shown}");
    match &e {
        Error::Scene { key, .. } => assert!(
            key.starts_with("source[0].profile"),
            "key {key} is not the profile: {shown}"
        ),
        other => panic!("expected Error::Scene, got {other:?}"),
    }
    assert!(shown.contains("chirp"), "{shown}");
    assert!(
        shown.contains("ricker"),
        "does not list the valid kinds: {shown}"
    );
}

#[test]
fn tabulated_profile_with_missing_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = edit(
        "profile = { kind = \"gaussian\", width = 1e-9 }",
        "profile = { kind = \"tabulated\", file = \"no_such_signal.csv\" }",
    );
    let e = parse_scene(&text, "<test>", dir.path()).expect_err("missing file");
    let shown = e.to_string();
    println!("{shown}");
    match &e {
        Error::Scene { key, .. } => assert_eq!(key, "source[0].profile.file", "{shown}"),
        other => panic!("expected Error::Scene, got {other:?}"),
    }
    assert!(
        shown.contains("no_such_signal.csv"),
        "does not name the file: {shown}"
    );
}

/// BASE with a `domain.grading` table (and `extra` lines in `[domain]`).
fn graded(grading: &str, extra: &str) -> String {
    edit(
        "dx = 0.05",
        &format!("dx = 0.05\ngrading = {grading}\n{extra}"),
    )
}

#[test]
fn grading_axis_not_of_the_scene() {
    assert_scene_error(
        &graded("{ axis = \"x\", ratio = 2.0 }", ""),
        "domain.grading.axis",
        &["`x`", "1-D", "z"],
    );
}

#[test]
fn grading_ratio_out_of_range() {
    for r in ["0.1", "9.0", "nan"] {
        assert_scene_error(
            &graded(&format!("{{ axis = \"z\", ratio = {r} }}"), ""),
            "domain.grading.ratio",
            &["[0.125, 8]"],
        );
    }
}

#[test]
fn grading_of_a_particle_file() {
    assert_scene_error(
        &graded(
            "{ axis = \"z\", ratio = 2.0 }",
            "particles = \"particles.csv\"",
        ),
        "domain.grading",
        &["domain.particles"],
    );
}

#[test]
fn grading_with_fitted_volumes() {
    for rule in ["hats", "moments"] {
        assert_scene_error(
            &graded(
                "{ axis = \"z\", ratio = 2.0 }",
                &format!("volumes = \"{rule}\""),
            ),
            "domain.volumes",
            &["graded", "\"nominal\""],
        );
    }
}

#[test]
fn grading_of_a_periodic_axis() {
    let text = graded("{ axis = \"z\", ratio = 2.0 }", "") + "\n[boundary]\nz = \"periodic\"\n";
    assert_scene_error(&text, "domain.grading", &["periodic"]);
}

#[test]
fn steps_above_the_largest_toml_integer() {
    assert_scene_error(
        &edit("steps = 10", "steps = 18446744073709551615"),
        "time.steps",
        &["2^63"],
    );
}
