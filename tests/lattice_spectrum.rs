//! The closed-form λ_max of the nearest-neighbour curl pair of an unmoved lattice
//! (`sph_op::stepper::lattice_lambda_max`, method "lattice" of dt_max) against dense
//! eigen-solves and the Lanczos enclosure, and its refusal of every operator that is
//! not that pair.

#[path = "common/dt_max_models.rs"]
mod dt_max_models;
use dt_max_models::{lattice_model, periodic_lattice_model, small_tmz_model};
use sph_op::analysis::LeapfrogSpectrum;
use sph_op::kernel::KernelKind;
use sph_op::particles::{Layout, Polarization};
use sph_op::scan::SmoothingLength;
use sph_op::simulation::Model;
use sph_op::stepper::{lattice_lambda_max, whole_side_lambda_bounds};

fn auto_b(layout: Layout, dim: usize) -> f64 {
    SmoothingLength::Auto
        .ratio(KernelKind::Cubic, layout, dim)
        .expect("auto b")
}

/// The closed form of `m`'s operators on its own particles.
fn closed_form(m: &Model) -> Option<f64> {
    lattice_lambda_max(&m.operators, &m.arrangement)
}

/// The closed form of `m` is its dense λ_max raised by the margin of 1e-12 (to 1e-13
/// of rounding), it is the model's λ_max (method "lattice", no iterations), and dt_max
/// from it is at most the dense value and within 1e-12 of it.
fn assert_closed_form_is_dense(m: &Model, what: &str) {
    let (ew, hw) = m.energy_weights();
    let spec = LeapfrogSpectrum::of(&m.operators, &ew, &hw);
    assert_eq!(spec.method, "symmetric", "{what}");
    let dense = spec
        .eigenvalues
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let closed = closed_form(m).unwrap_or_else(|| panic!("{what}: no closed form"));
    let rel = (closed - dense) / dense;
    println!("{what}: dense λ_max {dense:.15e}, closed form {closed:.15e}, relative {rel:.2e}");
    assert!(
        (1e-12 - 1e-13..=1e-12 + 1e-13).contains(&rel),
        "{what}: closed form {closed:e} against dense {dense:e}"
    );
    assert_eq!(m.stability.method, "lattice", "{what}");
    assert_eq!(m.stability.iterations, 0, "{what}");
    assert_eq!(m.stability.lambda_max, closed, "{what}");
    let exact = spec.summary().dt_max.expect("real spectrum");
    let dt_rel = (m.stability.dt_max - exact) / exact;
    assert!(
        (-1e-12..=0.0).contains(&dt_rel),
        "{what}: dt_max {:e} against dense {exact:e}",
        m.stability.dt_max
    );
}

/// On small lattices of every dimension and polarization, with unequal cell counts,
/// the closed form is the dense λ_max raised by its margin of 1e-12 (to 1e-13 of
/// rounding), never below it, and dt_max from it is the model's, method "lattice".
#[test]
fn closed_form_is_the_dense_lambda_max() {
    let cases: [(Polarization, Layout, &[usize]); 7] = [
        (Polarization::OneD, Layout::Staggered, &[7]),
        (Polarization::OneD, Layout::Staggered, &[1]),
        (Polarization::TMz, Layout::Yee, &[5, 8]),
        (Polarization::TEz, Layout::Yee, &[6, 4]),
        (Polarization::TMz, Layout::Yee, &[1, 3]),
        (Polarization::ThreeD, Layout::Yee, &[3, 4, 5]),
        (Polarization::ThreeD, Layout::Yee, &[2, 2, 2]),
    ];
    for (pol, layout, cells) in cases {
        let what = format!("{pol:?} {layout:?} {cells:?}");
        let m = lattice_model(pol, layout, cells, auto_b(layout, cells.len()));
        assert_closed_form_is_dense(&m, &what);
    }
}

/// Periodic axes (rings of even and odd length, alone or with cut axes) in 1-D, TMz,
/// TEz and 3-D: the closed form is the dense λ_max raised by its margin.
#[test]
fn closed_form_on_periodic_axes_is_the_dense_lambda_max() {
    let cases: [(Polarization, &[usize], &[bool]); 7] = [
        (Polarization::OneD, &[8], &[true]),
        (Polarization::OneD, &[7], &[true]),
        (Polarization::TMz, &[6, 5], &[true, false]),
        (Polarization::TMz, &[5, 4], &[true, true]),
        (Polarization::TEz, &[4, 7], &[false, true]),
        (Polarization::ThreeD, &[4, 3, 5], &[true, false, true]),
        (Polarization::ThreeD, &[3, 3, 3], &[true, true, true]),
    ];
    for (pol, cells, periodic) in cases {
        let layout = if pol == Polarization::OneD {
            Layout::Staggered
        } else {
            Layout::Yee
        };
        let what = format!("{pol:?} {cells:?} periodic {periodic:?}");
        let m = periodic_lattice_model(pol, layout, cells, periodic, auto_b(layout, cells.len()));
        assert_closed_form_is_dense(&m, &what);
    }
}

/// On a 3-D lattice too large for a dense solve (16 × 18 × 20 cells, 40 k entries on
/// the iterated side) the closed form lies inside the Lanczos enclosure of the whole
/// side once its margin of 1e-12 is taken off (the test allows 2e-12 above the upper
/// end), and that enclosure's gap is below 1e-6.
#[test]
fn closed_form_lies_in_the_lanczos_enclosure() {
    let m = lattice_model(
        Polarization::ThreeD,
        Layout::Yee,
        &[16, 18, 20],
        auto_b(Layout::Yee, 3),
    );
    let (ew, hw) = m.energy_weights();
    let closed = closed_form(&m).expect("closed form");
    let bounds = whole_side_lambda_bounds(&m.operators, &ew, &hw);
    println!(
        "3-D 16×18×20: Lanczos [{:.15e}, {:.15e}] ({} iterations), closed form {closed:.15e}",
        bounds.lower, bounds.upper, bounds.iterations
    );
    assert!(
        bounds.relative_gap() < 1e-6,
        "gap {:e}",
        bounds.relative_gap()
    );
    assert!(
        bounds.lower <= closed && closed <= bounds.upper * (1.0 + 2e-12),
        "closed form {closed:e} outside [{:e}, {:e}]",
        bounds.lower,
        bounds.upper
    );
}

/// Operators that are not the nearest-neighbour curl of their lattice get no closed
/// form: a wider kernel, one value changed by one part in 1e12, one entry removed,
/// and a pair whose H ← E values have the sign that makes K negative.
#[test]
fn other_operators_have_no_closed_form() {
    let layout = Layout::Yee;
    let wide = lattice_model(Polarization::TMz, layout, &[6, 6], 0.9);
    assert!(closed_form(&wide).is_none(), "wide kernel");
    assert_eq!(wide.stability.method, "lanczos");

    for pol in [Polarization::TMz, Polarization::TEz, Polarization::ThreeD] {
        let cells: &[usize] = if pol == Polarization::ThreeD {
            &[3, 3, 4]
        } else {
            &[6, 5]
        };
        let m = lattice_model(pol, layout, cells, auto_b(layout, cells.len()));
        let arr = &m.arrangement;
        assert!(lattice_lambda_max(&m.operators, arr).is_some(), "{pol:?}");

        let mut changed = m.operators.clone();
        let k = changed.c_eh.nnz() / 2;
        changed.c_eh.data_mut()[k] *= 1.0 + 1e-12;
        assert!(
            lattice_lambda_max(&changed, arr).is_none(),
            "{pol:?}: one value changed"
        );

        let mut dropped = m.operators.clone();
        dropped.c_he = without_entry(&dropped.c_he, dropped.c_he.nnz() / 3);
        assert!(
            lattice_lambda_max(&dropped, arr).is_none(),
            "{pol:?}: one entry removed"
        );

        let mut moved = m.operators.clone();
        moved.c_eh = with_last_column_moved(&moved.c_eh, moved.c_eh.rows() / 2);
        assert!(
            lattice_lambda_max(&moved, arr).is_none(),
            "{pol:?}: one entry moved off the neighbours"
        );

        let mut flipped = m.operators.clone();
        flipped.c_he.data_mut().iter_mut().for_each(|v| *v = -*v);
        assert!(
            lattice_lambda_max(&flipped, arr).is_none(),
            "{pol:?}: H ← E negated"
        );
    }
}

/// The check skips rows that repeat their predecessor moved one site along x (long
/// x-lines here, so most rows are such repeats): a value changed or an entry moved in
/// any single row of either operator, and one whole x-line of rows scaled together,
/// are still refused.
#[test]
fn every_changed_row_is_refused() {
    let layout = Layout::Yee;
    for (pol, cells) in [
        (Polarization::TMz, &[9usize, 4][..]),
        (Polarization::ThreeD, &[7, 3, 2][..]),
    ] {
        let m = lattice_model(pol, layout, cells, auto_b(layout, cells.len()));
        let arr = &m.arrangement;
        assert!(lattice_lambda_max(&m.operators, arr).is_some(), "{pol:?}");
        for eh in [true, false] {
            let pick = |ops: &mut sph_op::maxwell::CurlOperators| {
                if eh {
                    ops.c_eh.clone()
                } else {
                    ops.c_he.clone()
                }
            };
            let put = |ops: &mut sph_op::maxwell::CurlOperators, c| {
                if eh {
                    ops.c_eh = c;
                } else {
                    ops.c_he = c;
                }
            };
            let rows = pick(&mut m.operators.clone()).rows();
            for r in 0..rows {
                let mut changed = m.operators.clone();
                let mut c = pick(&mut changed);
                let at = c.indptr().outer_inds_sz(r).start;
                c.data_mut()[at] *= 1.0 + 1e-12;
                put(&mut changed, c);
                assert!(
                    lattice_lambda_max(&changed, arr).is_none(),
                    "{pol:?} eh {eh}: row {r} value changed"
                );
                let c = pick(&mut m.operators.clone());
                let last = c.indices()[c.indptr().outer_inds_sz(r).end - 1] as usize;
                if last + 1 < c.cols() {
                    let mut moved = m.operators.clone();
                    put(&mut moved, with_last_column_moved(&c, r));
                    assert!(
                        lattice_lambda_max(&moved, arr).is_none(),
                        "{pol:?} eh {eh}: row {r} entry moved"
                    );
                }
            }
            // The interior x-line of rows of the first block, every value scaled.
            let mut scaled = m.operators.clone();
            let mut c = pick(&mut scaled);
            let line = cells[0];
            let span =
                c.indptr().outer_inds_sz(line).start..c.indptr().outer_inds_sz(2 * line - 1).end;
            c.data_mut()[span]
                .iter_mut()
                .for_each(|v| *v *= 1.0 + 1e-12);
            put(&mut scaled, c);
            assert!(
                lattice_lambda_max(&scaled, arr).is_none(),
                "{pol:?} eh {eh}: one x-line scaled"
            );
        }
    }
}

/// `m` without its `k`-th stored entry.
fn without_entry(m: &sph_op::operator::SparseMatrix, k: usize) -> sph_op::operator::SparseMatrix {
    let mut tri = sprs::TriMatI::<f64, u32>::new((m.rows(), m.cols()));
    let mut n = 0;
    for (r, row) in m.outer_iterator().enumerate() {
        for (c, &v) in row.iter() {
            if n != k {
                tri.add_triplet(r, c, v);
            }
            n += 1;
        }
    }
    tri.to_csr()
}

/// `m` with the last entry of row `r` moved one column on: a row holds all of its
/// lattice neighbours, so the column after its largest is not one of them.
fn with_last_column_moved(
    m: &sph_op::operator::SparseMatrix,
    r: usize,
) -> sph_op::operator::SparseMatrix {
    let mut tri = sprs::TriMatI::<f64, u32>::new((m.rows(), m.cols()));
    for (i, row) in m.outer_iterator().enumerate() {
        let last = row.nnz() - 1;
        for (n, (c, &v)) in row.iter().enumerate() {
            let c = if i == r && n == last { c + 1 } else { c };
            assert!(c < m.cols(), "the moved column stays inside");
            tri.add_triplet(i, c, v);
        }
    }
    tri.to_csr()
}

/// Jitter, PEC walls and a dielectric object leave the lattice or change its values:
/// dt_max then comes from the Lanczos enclosure as before.
#[test]
fn scenes_off_the_plain_lattice_use_lanczos() {
    let scene = small_tmz_model;
    assert_eq!(scene("[kernel]\nb = \"auto\"").stability.method, "lattice");
    for (what, body) in [
        (
            "jitter",
            "jitter = 0.1\n[kernel]\nb = 1.2\npairing = \"skew\"",
        ),
        (
            "pec walls",
            "[kernel]\nb = \"auto\"\n[boundary]\nx = \"pec\"\ny = \"pec\"",
        ),
        (
            "dielectric",
            "[kernel]\nb = \"auto\"\n[[object]]\nshape = \"circle\"\ncenter = [0.6, 0.5]\n\
             radius = 0.2\neps_r = 4.0",
        ),
    ] {
        assert_eq!(scene(body).stability.method, "lanczos", "{what}");
    }
}

/// `sph-op check` on the operator file of a nearest-neighbour 3-D lattice recomputes
/// dt_max from the file's particles by the same closed form, bitwise the value
/// `sph-op build` stored.
#[test]
fn check_reproduces_the_stored_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("cube.toml");
    std::fs::write(
        &scene,
        "[domain]\npolarization = \"3d\"\nlayout = \"yee\"\nsize = [0.6, 0.5, 0.7]\n\
         dx = 0.1\n[kernel]\nb = \"auto\"\n[time]\nsteps = 1\n",
    )
    .unwrap();
    let file = dir.path().join("cube.sphop");
    let run = |args: &[&std::ffi::OsStr]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_sph-op"))
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let built = run(&[
        "build".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        file.as_os_str(),
    ]);
    assert!(built.contains("(lattice, 0 iterations"), "{built}");
    let report: serde_json::Value = serde_json::from_str(&run(&[
        "check".as_ref(),
        file.as_os_str(),
        "--json".as_ref(),
    ]))
    .unwrap();
    assert_eq!(report["dt_max_method"], "lattice");
    let (stored, again) = (
        report["dt_max_stored"].as_f64().unwrap(),
        report["dt_max"].as_f64().unwrap(),
    );
    assert_eq!(stored.to_bits(), again.to_bits(), "{stored:e} vs {again:e}");
}
