//! The memory estimate of a scene and the limit it is checked against.

use sph_op::memory::{memory_limit, parse_bytes, set_memory_limit};
use sph_op::scene::{estimate, parse_scene, DEFAULT_SCENE};
use sph_op::simulation::Model;
use sph_op::Error;
use std::path::Path;

#[test]
fn byte_counts_parse_with_units_and_refuse_nonsense() {
    assert_eq!(parse_bytes("512M", "f").unwrap(), 512 << 20);
    assert_eq!(parse_bytes("2G", "f").unwrap(), 2 << 30);
    assert_eq!(parse_bytes("1.5e9", "f").unwrap(), 1_500_000_000);
    assert_eq!(parse_bytes("64k", "f").unwrap(), 64 << 10);
    for bad in ["", "banana", "0", "-1G", "nan", "1e30", "5Q"] {
        match parse_bytes(bad, "--max-memory") {
            Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "--max-memory"),
            other => panic!("`{bad}`: {other:?}"),
        }
    }
}

#[test]
fn the_default_scene_is_estimated_high_but_close_and_refused_under_a_small_limit() {
    let scene = parse_scene(DEFAULT_SCENE, "<default>", Path::new(".")).unwrap();
    let kernel = scene.kernel_kind().unwrap();
    // The automatic b of the default scene's Yee layout (README table).
    let e = estimate(&scene, kernel, 0.288165, None);
    assert_eq!(e.particles_per_component, 401.0 * 401.0);
    // Measured peak of `sph-op step` on this scene: about 65 MB; ideal operators
    // 1.28e6 nonzeros. The estimate must not be below either, nor absurdly above.
    assert!(e.nonzeros >= 1.28e6 && e.nonzeros < 4e6, "{e:?}");
    assert!(e.bytes > 65e6 && e.bytes < 300e6, "{e:?}");
    set_memory_limit(10 << 20);
    assert_eq!(memory_limit().bytes, 10 << 20);
    let err = Model::build(&scene).expect_err("refused under 10 MiB");
    let m = err.to_string();
    assert!(m.starts_with("scene key `domain.dx`"), "{m}");
    assert!(
        m.contains("need about") && m.contains("--max-memory"),
        "{m}"
    );
    set_memory_limit(0);
}
