//! The streamed lattice assembly against the stored one: the same operators bitwise,
//! the same consistency report, and a stepper built from streamed stencil storage
//! that steps bitwise like one built from the CSR matrices.

use sph_op::kernel::KernelKind;
use sph_op::maxwell::{assemble_curl, assemble_curl_streamed, CurlOperators, Medium, RowBlock};
use sph_op::particles::{LatticeArrangement, Layout, Polarization};
use sph_op::simulation::weights;
use sph_op::stepper::{
    OperatorStorage, RunLengthWeights, StencilBuilder, StencilOperator, Stepper,
};

struct Streamed {
    c_eh: StencilOperator,
    c_he: StencilOperator,
    shell: CurlOperators,
    report: sph_op::maxwell::AssemblyReport,
}

fn streamed(
    lat: &LatticeArrangement,
    kernel: KernelKind,
    b: f64,
    drop: f64,
    block_rows: usize,
) -> Streamed {
    let medium = Medium::vacuum();
    let (e_len, h_len) = (lat.field_len(true), lat.field_len(false));
    let mut eh = StencilBuilder::new(e_len, h_len);
    let mut he = StencilBuilder::new(h_len, e_len);
    let mut blocks_seen = 0;
    let push = |b: &mut StencilBuilder, r: RowBlock<'_>| {
        assert_eq!(r.first_row, b.rows_pushed(), "blocks in order");
        b.push_rows(r.ptr, r.indices, r.data);
    };
    let out = assemble_curl_streamed(
        lat,
        kernel.kernel().as_ref(),
        b,
        medium,
        drop,
        block_rows,
        &mut |r| {
            blocks_seen += 1;
            push(&mut eh, r)
        },
        &mut |r| push(&mut he, r),
    )
    .expect("streamed assembly");
    assert!(blocks_seen >= e_len.div_ceil(block_rows));
    let shell = CurlOperators {
        polarization: out.polarization,
        e_blocks: out.e_blocks,
        h_blocks: out.h_blocks,
        c_eh: sph_op::operator::SparseMatrix::zero((0, 0)),
        c_he: sph_op::operator::SparseMatrix::zero((0, 0)),
        dt: 1.0,
    };
    Streamed {
        c_eh: eh.finish(),
        c_he: he.finish(),
        shell,
        report: out.report,
    }
}

fn lattices() -> Vec<(LatticeArrangement, KernelKind, f64)> {
    let lat = |layout, pol, cells: &[usize]| {
        LatticeArrangement::new(
            layout,
            pol,
            cells,
            0.05,
            &vec![-0.4; cells.len()],
            &vec![false; cells.len()],
        )
        .expect("lattice")
    };
    vec![
        (
            lat(Layout::Yee, Polarization::TMz, &[37, 23]),
            KernelKind::Cubic,
            0.6,
        ),
        (
            lat(Layout::Yee, Polarization::TMz, &[41, 19]),
            KernelKind::Cubic,
            1.0,
        ),
        (
            lat(Layout::Yee, Polarization::TEz, &[30, 33]),
            KernelKind::WendlandC2,
            0.9,
        ),
        (
            lat(Layout::Staggered, Polarization::OneD, &[301]),
            KernelKind::Cubic,
            0.55,
        ),
        (
            lat(Layout::Yee, Polarization::ThreeD, &[9, 7, 6]),
            KernelKind::Cubic,
            0.6,
        ),
        // Nearest neighbours (b = 0.27 Δx, the automatic b of the Yee layout).
        (
            lat(Layout::Yee, Polarization::TMz, &[25, 9]),
            KernelKind::Cubic,
            0.0135,
        ),
        (
            lat(Layout::Yee, Polarization::ThreeD, &[12, 5, 4]),
            KernelKind::Cubic,
            0.0135,
        ),
        // Far from the origin: offsets between sites carry rounding above the snapping
        // tolerance, so no row is taken as its predecessor moved.
        (
            LatticeArrangement::new(
                Layout::Yee,
                Polarization::TMz,
                &[25, 9],
                0.05,
                &[3.0e6, -1.0e6],
                &[false, false],
            )
            .expect("lattice"),
            KernelKind::Cubic,
            0.0135,
        ),
    ]
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn streamed_rows_are_the_stored_assembly_bitwise_with_its_report() {
    for (lat, kind, b) in lattices() {
        let arr = lat.clone().into_arrangement();
        for drop in [0.0, 1e-9] {
            let (ops, report) =
                assemble_curl(&arr, kind.kernel().as_ref(), b, Medium::vacuum(), drop);
            for block_rows in [1, 97, 2048, 1 << 20] {
                let s = streamed(&lat, kind, b, drop, block_rows);
                let what = format!(
                    "{:?} b {b} drop {drop} block {block_rows}",
                    lat.polarization
                );
                for (st, m) in [(&s.c_eh, &ops.c_eh), (&s.c_he, &ops.c_he)] {
                    let back = st.to_csr();
                    assert_eq!(
                        back.indptr().raw_storage(),
                        m.indptr().raw_storage(),
                        "{what}"
                    );
                    assert_eq!(back.indices(), m.indices(), "{what}");
                    assert_eq!(bits(back.data()), bits(m.data()), "{what}");
                }
                assert_eq!(s.shell.e_blocks, ops.e_blocks);
                assert_eq!(s.shell.h_blocks, ops.h_blocks);
                assert_eq!(s.report.stats.pairs, report.stats.pairs, "{what}");
                assert_eq!(s.report.stats.nnz, report.stats.nnz, "{what}");
                assert_eq!(s.report.stats.dropped, report.stats.dropped, "{what}");
                assert_eq!(s.report.terms.len(), report.terms.len());
                for (a, e) in s.report.terms.iter().zip(&report.terms) {
                    assert_eq!(a.term, e.term);
                    for (x, y) in [(&a.grad0, &e.grad0), (&a.grad1, &e.grad1)] {
                        assert_eq!(x.interior_max, y.interior_max, "{what} {}", a.term);
                        assert_eq!(x.boundary_max, y.boundary_max, "{what} {}", a.term);
                        assert_eq!(x.interior_rows, y.interior_rows, "{what} {}", a.term);
                        assert_eq!(x.boundary_rows, y.boundary_rows, "{what} {}", a.term);
                        let close = |p: f64, q: f64| (p - q).abs() <= 1e-12 * q.abs().max(1e-300);
                        assert!(close(x.interior_rms, y.interior_rms), "{what} {}", a.term);
                        assert!(close(x.boundary_rms, y.boundary_rms), "{what} {}", a.term);
                    }
                }
            }
        }
    }
}

#[test]
fn a_generated_lattice_is_searched_by_index_arithmetic_with_the_cell_list_operators_bitwise() {
    for (lat, kind, b) in lattices() {
        let arr = lat.clone().into_arrangement();
        assert!(arr.lattice_sources().is_some(), "{:?}", lat.polarization);
        let mut searched = arr.clone();
        searched.lattice_sites.clear();
        assert!(searched.lattice_sources().is_none());
        for drop in [0.0, 1e-9] {
            let assemble = |a: &sph_op::particles::Arrangement| {
                assemble_curl(a, kind.kernel().as_ref(), b, Medium::vacuum(), drop)
            };
            let ((by_index, r1), (by_cells, r2)) = (assemble(&arr), assemble(&searched));
            let what = format!("{:?} b {b} drop {drop}", lat.polarization);
            for (m, n) in [
                (&by_index.c_eh, &by_cells.c_eh),
                (&by_index.c_he, &by_cells.c_he),
            ] {
                assert_eq!(m.indptr().raw_storage(), n.indptr().raw_storage(), "{what}");
                assert_eq!(m.indices(), n.indices(), "{what}");
                assert_eq!(bits(m.data()), bits(n.data()), "{what}");
            }
            assert_eq!(r1.stats.pairs, r2.stats.pairs, "{what}");
            assert_eq!(r1.stats.dropped, r2.stats.dropped, "{what}");
            for (a, e) in r1.terms.iter().zip(&r2.terms) {
                assert_eq!(a.grad0.interior_max, e.grad0.interior_max, "{what}");
                assert_eq!(a.grad1.boundary_max, e.grad1.boundary_max, "{what}");
            }
        }
    }
}

#[test]
fn a_changed_or_periodic_lattice_is_searched_with_cell_lists() {
    let lat = |periodic: &[bool]| {
        LatticeArrangement::new(
            Layout::Yee,
            Polarization::TMz,
            &[12, 10],
            0.1,
            &[0.0, 0.0],
            periodic,
        )
        .expect("lattice")
        .into_arrangement()
    };
    assert!(lat(&[false, false]).lattice_sources().is_some());
    assert!(
        lat(&[true, false]).lattice_sources().is_none(),
        "periodic axis"
    );
    let mut moved = lat(&[false, false]);
    let set = &moved.sets[0];
    let mut coords: Vec<Vec<f64>> = (0..2)
        .map(|a| (0..set.len()).map(|i| set.position(i)[a]).collect())
        .collect();
    coords[0][5] += 1e-3;
    let volumes = set.volumes().to_vec();
    moved.sets[0] = sph_op::particles::ParticleSet::new(coords, volumes);
    assert!(moved.lattice_sources().is_none(), "a moved particle");
    let mut reweighted = lat(&[false, false]);
    let set = &reweighted.sets[1];
    let coords: Vec<Vec<f64>> = (0..2)
        .map(|a| (0..set.len()).map(|i| set.position(i)[a]).collect())
        .collect();
    let mut volumes = set.volumes().to_vec();
    volumes[0] *= 1.5;
    reweighted.sets[1] = sph_op::particles::ParticleSet::new(coords, volumes);
    assert!(reweighted.lattice_sources().is_none(), "a changed volume");
}

#[test]
fn a_stepper_from_streamed_stencils_steps_bitwise_like_the_csr_built_one() {
    for (lat, kind, b) in lattices() {
        let arr = lat.clone().into_arrangement();
        let medium = Medium::vacuum();
        let (mut ops, _) = assemble_curl(&arr, kind.kernel().as_ref(), b, medium, 0.0);
        let ew = weights(&arr, &ops.e_blocks, medium.eps);
        let hw = weights(&arr, &ops.h_blocks, medium.mu);
        let dt = 0.3 * arr.dx / sph_op::units::C0;
        ops.set_dt(dt);
        let mut s = streamed(&lat, kind, b, 0.0, 1000);
        s.c_eh.scale_values(dt);
        s.c_he.scale_values(dt);
        s.shell.dt = dt;
        let runs = |blocks: &[sph_op::maxwell::ComponentBlock], m: f64| {
            RunLengthWeights::from_runs(
                blocks.iter().map(|b| (b.len, lat.sets[b.set].volume() * m)),
            )
        };
        let (rew, rhw) = (
            runs(&s.shell.e_blocks, medium.eps),
            runs(&s.shell.h_blocks, medium.mu),
        );
        assert_eq!(rew, RunLengthWeights::from_slice(&ew));
        assert_eq!(rhw, RunLengthWeights::from_slice(&hw));
        let mut from_csr = Stepper::new(ops, ew, hw);
        from_csr.set_operator_storage(OperatorStorage::Stencil);
        let mut from_stream = Stepper::from_stencil(s.shell, s.c_eh, s.c_he, rew, rhw);
        assert_eq!(from_csr.operator_shapes(), from_stream.operator_shapes());
        for (k, v) in from_csr.e_mut().iter_mut().enumerate() {
            *v = (k as f64 * 0.37).sin();
        }
        for (k, v) in from_csr.h_mut().iter_mut().enumerate() {
            *v = 2.6e-3 * (k as f64 * 0.11).cos();
        }
        from_stream.e_mut().copy_from_slice(from_csr.e());
        from_stream.h_mut().copy_from_slice(from_csr.h());
        for n in 0..30 {
            if n % 10 == 9 {
                let (a, c) = (
                    from_csr.step_with_energy().unwrap(),
                    from_stream.step_with_energy().unwrap(),
                );
                assert_eq!(a.to_bits(), c.to_bits(), "energy at step {n}");
            } else {
                from_csr.step().unwrap();
                from_stream.step().unwrap();
            }
        }
        assert_eq!(
            bits(from_csr.e()),
            bits(from_stream.e()),
            "{:?}",
            lat.polarization
        );
        assert_eq!(
            bits(from_csr.h()),
            bits(from_stream.h()),
            "{:?}",
            lat.polarization
        );
        assert_eq!(from_csr.operators().c_eh, from_stream.operators().c_eh);
    }
}

/// The error `assemble_curl_streamed` refuses `lat` with, before any row is
/// assembled.
fn refusal(lat: &LatticeArrangement) -> String {
    assemble_curl_streamed(
        lat,
        KernelKind::Cubic.kernel().as_ref(),
        0.6,
        Medium::vacuum(),
        0.0,
        100,
        &mut |_| panic!("no row may be assembled"),
        &mut |_| panic!("no row may be assembled"),
    )
    .unwrap_err()
    .to_string()
}

#[test]
fn a_periodic_lattice_is_refused_naming_the_key() {
    let lat = LatticeArrangement::new(
        Layout::Yee,
        Polarization::TMz,
        &[8, 8],
        0.1,
        &[0.0, 0.0],
        &[true, false],
    )
    .unwrap();
    let err = refusal(&lat);
    assert!(err.contains("periodic"), "{err}");
}

#[test]
fn more_unknowns_than_the_indices_hold_are_refused_before_allocating() {
    // 3 × 40 001² ≈ 4.8e9 unknowns: the lattice itself stores nothing per particle.
    let lat = LatticeArrangement::new(
        Layout::Yee,
        Polarization::TMz,
        &[40_000, 40_000],
        1.0,
        &[0.0, 0.0],
        &[false, false],
    )
    .unwrap();
    let err = refusal(&lat);
    assert!(err.contains("cells") && err.contains("2³² − 1"), "{err}");
}
