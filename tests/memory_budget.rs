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

#[test]
fn the_entries_of_an_interior_lattice_row_are_counted_exactly() {
    use sph_op::kernel::KernelKind;
    use sph_op::maxwell::{assemble_curl, e_terms, h_terms, Medium};
    use sph_op::particles::{interior_term_entries, Arrangement, Layout, Polarization};
    for (layout, pol, cells, kind, b) in [
        (
            Layout::Yee,
            Polarization::TMz,
            vec![14, 13],
            KernelKind::Cubic,
            0.288165,
        ),
        (
            Layout::Yee,
            Polarization::TMz,
            vec![14, 13],
            KernelKind::Cubic,
            0.8,
        ),
        (
            Layout::Yee,
            Polarization::TEz,
            vec![12, 15],
            KernelKind::WendlandC2,
            1.3,
        ),
        (
            Layout::Collocated,
            Polarization::TMz,
            vec![12, 12],
            KernelKind::Cubic,
            0.9,
        ),
        (
            Layout::Same,
            Polarization::TEz,
            vec![12, 11],
            KernelKind::Quintic,
            0.7,
        ),
        (
            Layout::Staggered,
            Polarization::OneD,
            vec![60],
            KernelKind::Cubic,
            1.7,
        ),
        (
            Layout::Yee,
            Polarization::ThreeD,
            vec![9, 8, 10],
            KernelKind::Cubic,
            0.270183,
        ),
        (
            Layout::Yee,
            Polarization::ThreeD,
            vec![9, 8, 10],
            KernelKind::Cubic,
            0.7,
        ),
    ] {
        let dim = cells.len();
        let arr = Arrangement::lattice(layout, pol, &cells, 0.1, &vec![0.0; dim]).unwrap();
        let kernel = kind.kernel();
        let (ops, _) = assemble_curl(&arr, kernel.as_ref(), b * 0.1, Medium::vacuum(), 0.0);
        // In units of Δx.
        let radius = kernel.support() * b;
        for t in e_terms(pol).iter().chain(h_terms(pol)) {
            let m = if t.target.is_electric() {
                &ops.c_eh
            } else {
                &ops.c_he
            };
            let (rb, cb) = (ops.block(t.target).unwrap(), ops.block(t.source).unwrap());
            let most = (rb.offset..rb.offset + rb.len)
                .map(|r| {
                    let row = m.outer_view(r).unwrap();
                    let cols = cb.offset..cb.offset + cb.len;
                    row.indices()
                        .iter()
                        .filter(|&&j| cols.contains(&(j as usize)))
                        .count()
                })
                .max()
                .unwrap();
            let counted = interior_term_entries(layout, dim, t.target, t.source, t.axis, radius);
            assert_eq!(
                counted,
                most,
                "{layout:?} {pol:?} b {b} {}<-{} axis {}",
                t.target.name(),
                t.source.name(),
                t.axis
            );
        }
    }
}

#[test]
fn a_3d_yee_lattice_is_estimated_from_its_rows_and_fits_where_it_runs() {
    let scene = sph_op::scene::load_scene(Path::new("data/scenes/dipole_3d_40ppw.toml")).unwrap();
    let kernel = scene.kernel_kind().unwrap();
    // The automatic b of the 3-D Yee layout (nearest neighbours).
    let e = estimate(&scene, kernel, 0.270183, None);
    // 200³ cells: 192 960 000 nonzeros assembled; the interior count is an upper bound
    // (boundary rows have fewer) within a few percent.
    assert!(
        e.nonzeros >= 192_960_000.0 && e.nonzeros < 1.05 * 192_960_000.0,
        "{e:?}"
    );
    // Measured peaks of `sph-op step` on it: 5.50–5.63 GB (README, Three dimensions) and
    // 6.06 GB with an earlier build; the estimate must cover both and stay below this
    // machine's 24 GiB.
    assert!(e.bytes > 6.06e9 && e.bytes < 20e9, "{e:?}");
}
