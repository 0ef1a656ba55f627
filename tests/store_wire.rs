//! The operator file is what `src/store/mod.rs` documents: magic, version, header
//! length, a header and a payload in the bincode wire format (bincode 2.0.1,
//! little-endian, fixed-width integers), and a CRC-32 trailer. The payload is
//! decoded here with bincode's own serde decoder, independently of the reader's bulk
//! copies; and a model read back from its file is bitwise the model written and steps
//! to bitwise the same fields.

use sph_op::operator::SparseMatrix;
use sph_op::scene::{parse_scene, Scene};
use sph_op::simulation::{Model, Simulation};
use sph_op::store::{
    read_operator_file, write_operator_file, LoadedOperators, OperatorHeader, FORMAT_VERSION,
    FORMAT_VERSION_WITHOUT_ORDER, MAGIC,
};
use std::path::Path;

/// 6 m of 1-D line (61 + 60 particles) with a travelling Gaussian.
const SCENE_1D: &str = r#"
name = "wire_1d"
[domain]
polarization = "1d"
layout = "staggered"
size = [6.0]
dx = 0.1
[kernel]
name = "cubic"
b = 0.92
[time]
steps = 40
[initial]
center = 3.0
width = 0.5
direction = 1.0
amplitude = 1.0
"#;

/// 10 × 10 TMz cells with a Ricker line current at the centre; Gaussian kernel so
/// that sigma is stored too.
const SCENE_2D: &str = r#"
name = "wire_tmz"
[domain]
polarization = "tmz"
layout = "yee"
size = [1.0, 1.0]
dx = 0.1
[kernel]
name = "gaussian"
b = 0.6
[time]
steps = 40
[[source]]
component = "Ez"
type = "current"
position = [0.5, 0.5]
profile = { kind = "ricker", frequency = 1.5e9 }
"#;

fn config() -> impl bincode::config::Config {
    bincode::config::standard()
        .with_little_endian()
        .with_fixed_int_encoding()
}

struct Written {
    scene: Scene,
    model: Model,
    bytes: Vec<u8>,
    loaded: LoadedOperators,
    _dir: tempfile::TempDir,
}

/// Builds `text` as `sph-op build` does (dt = courant · dt_max folded in), writes it,
/// and reads it back.
fn write(text: &str) -> Written {
    let scene = parse_scene(text, "<store_wire>", Path::new(".")).expect("scene parses");
    let mut model = Model::build(&scene).expect("model builds");
    let dt = scene.time.courant * model.dt_max();
    model.operators.set_dt(dt);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ops.sphop");
    let size = write_operator_file(&path, &model, text).expect("write");
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(
        size,
        bytes.len() as u64,
        "write_operator_file returns the size"
    );
    let loaded = read_operator_file(&path).expect("read back");
    Written {
        scene,
        model,
        bytes,
        loaded,
        _dir: dir,
    }
}

fn hlen(b: &[u8]) -> usize {
    u64::from_le_bytes(b[12..20].try_into().unwrap()) as usize
}

fn payload(b: &[u8]) -> &[u8] {
    &b[20 + hlen(b)..b.len() - 4]
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn indptr(m: &SparseMatrix) -> Vec<u64> {
    m.indptr().raw_storage().iter().map(|&p| p as u64).collect()
}

#[test]
fn framing_is_magic_version_header_length_and_crc32() {
    for text in [SCENE_1D, SCENE_2D] {
        let w = write(text);
        let b = &w.bytes;
        let n = b.len();
        assert_eq!(&b[..8], &MAGIC);
        assert_eq!(&b[..8], b"SPHOP\0\r\n");
        // Lattices are stepped in the order given: version 1, without the order
        // section.
        assert_eq!(
            u32::from_le_bytes(b[8..12].try_into().unwrap()),
            FORMAT_VERSION_WITHOUT_ORDER
        );
        assert_eq!((FORMAT_VERSION_WITHOUT_ORDER, FORMAT_VERSION), (1, 2));
        assert!(20 + hlen(b) < n - 4);
        let crc = u32::from_le_bytes(b[n - 4..].try_into().unwrap());
        assert_eq!(
            crc,
            crc32fast::hash(&b[8..n - 4]),
            "CRC-32 of bytes 8 … end−4"
        );
        assert_eq!(w.loaded.bytes, n as u64);
    }
}

#[test]
fn the_header_is_bincode_and_describes_the_model() {
    for text in [SCENE_1D, SCENE_2D] {
        let w = write(text);
        let hb = &w.bytes[20..20 + hlen(&w.bytes)];
        let (h, used): (OperatorHeader, usize) =
            bincode::serde::decode_from_slice(hb, config()).expect("header decodes");
        assert_eq!(
            used,
            hb.len(),
            "the header length covers exactly the header"
        );
        assert_eq!(h, w.loaded.header, "the reader's header is bincode's");
        let again = bincode::serde::encode_to_vec(&h, config()).unwrap();
        assert_eq!(
            again, hb,
            "encoding the decoded header gives the same bytes"
        );

        let m = &w.model;
        let ops = &m.operators;
        assert_eq!(h.crate_version, env!("CARGO_PKG_VERSION"));
        assert_eq!(h.kernel, m.kernel.name());
        match m.kernel {
            sph_op::kernel::KernelKind::Gaussian { sigma } => {
                assert_eq!(h.sigma.to_bits(), sigma.to_bits())
            }
            _ => assert_eq!(h.sigma, 0.0),
        }
        assert_eq!(h.b.to_bits(), m.b().to_bits());
        assert_eq!(h.b_over_dx.to_bits(), m.b_over_dx.to_bits());
        assert_eq!(h.layout, m.arrangement.layout);
        assert_eq!(h.polarization, m.arrangement.polarization);
        assert_eq!(h.dim as usize, h.polarization.dim());
        assert_eq!(h.dx.to_bits(), m.arrangement.dx.to_bits());
        assert_eq!(h.dt.to_bits(), ops.dt.to_bits());
        assert_eq!(h.dt_max.to_bits(), m.dt_max().to_bits());
        assert_eq!(h.eps.to_bits(), m.medium.eps.to_bits());
        assert_eq!(h.mu.to_bits(), m.medium.mu.to_bits());
        let cs: Vec<_> = m
            .arrangement
            .component_set
            .iter()
            .map(|&(c, s)| (c, s as u64))
            .collect();
        assert_eq!(h.component_set, cs);
        assert_eq!(h.e_blocks, ops.e_blocks);
        assert_eq!(h.h_blocks, ops.h_blocks);
        let sizes: Vec<u64> = m.arrangement.sets.iter().map(|s| s.len() as u64).collect();
        assert_eq!(h.set_sizes, sizes);
        assert_eq!(h.matrices.len(), 2);
        for (info, (name, mat)) in h
            .matrices
            .iter()
            .zip([("C_EH", &ops.c_eh), ("C_HE", &ops.c_he)])
        {
            assert_eq!(info.name, name);
            assert_eq!(
                (info.rows, info.cols, info.nnz),
                (mat.rows() as u64, mat.cols() as u64, mat.nnz() as u64)
            );
        }
        let report = m.report.as_ref().expect("a built model has its report");
        assert_eq!(h.consistency.len(), report.terms.len());
        for ((term, v), t) in h.consistency.iter().zip(&report.terms) {
            assert_eq!(term, &t.term);
            assert_eq!(v.to_bits(), t.grad1.interior_max.to_bits());
        }
        assert_eq!(h.scene, text);
    }
}

type Vf = Vec<f64>;
type Vu = Vec<u64>;
type Vi = Vec<u32>;
/// 1-D payload: (E set: z, V), (H set: z, V), C_EH (indptr, indices, data), C_HE (…).
type Payload1d = (Vf, Vf, Vf, Vf, Vu, Vi, Vf, Vu, Vi, Vf);
/// TMz/Yee payload: three sets of (x, y, V), then the two matrices.
type Payload2d = (Vf, Vf, Vf, Vf, Vf, Vf, Vf, Vf, Vf, Vu, Vi, Vf, Vu, Vi, Vf);

fn matrix_parts(m: &SparseMatrix) -> (Vu, Vi, Vf) {
    (indptr(m), m.indices().to_vec(), m.data().to_vec())
}

fn same_matrix(name: &str, got: (&Vu, &Vi, &Vf), m: &SparseMatrix) {
    assert_eq!(got.0, &indptr(m), "{name} indptr");
    assert_eq!(got.1, m.indices(), "{name} indices");
    assert_eq!(bits(got.2), bits(m.data()), "{name} data");
}

#[test]
fn the_1d_payload_decodes_with_bincode_serde_in_the_documented_order() {
    let w = write(SCENE_1D);
    let p = payload(&w.bytes);
    let (d, used): (Payload1d, usize) =
        bincode::serde::decode_from_slice(p, config()).expect("payload decodes");
    assert_eq!(used, p.len(), "the tuple is the whole payload");
    let sets = &w.model.arrangement.sets;
    assert_eq!(sets.len(), 2);
    assert_eq!(bits(&d.0), bits(sets[0].axis(0)), "set 0 z");
    assert_eq!(bits(&d.1), bits(sets[0].volumes()), "set 0 volumes");
    assert_eq!(bits(&d.2), bits(sets[1].axis(0)), "set 1 z");
    assert_eq!(bits(&d.3), bits(sets[1].volumes()), "set 1 volumes");
    same_matrix("C_EH", (&d.4, &d.5, &d.6), &w.model.operators.c_eh);
    same_matrix("C_HE", (&d.7, &d.8, &d.9), &w.model.operators.c_he);
    // and bincode's encoder writes the very same bytes
    let (a, b) = (
        matrix_parts(&w.model.operators.c_eh),
        matrix_parts(&w.model.operators.c_he),
    );
    let mine: Payload1d = (
        sets[0].axis(0).to_vec(),
        sets[0].volumes().to_vec(),
        sets[1].axis(0).to_vec(),
        sets[1].volumes().to_vec(),
        a.0,
        a.1,
        a.2,
        b.0,
        b.1,
        b.2,
    );
    assert_eq!(bincode::serde::encode_to_vec(&mine, config()).unwrap(), p);
}

#[test]
fn the_2d_payload_decodes_with_bincode_serde_in_the_documented_order() {
    let w = write(SCENE_2D);
    let p = payload(&w.bytes);
    let (d, used): (Payload2d, usize) =
        bincode::serde::decode_from_slice(p, config()).expect("payload decodes");
    assert_eq!(used, p.len());
    let sets = &w.model.arrangement.sets;
    assert_eq!(sets.len(), 3);
    let got = [&d.0, &d.1, &d.2, &d.3, &d.4, &d.5, &d.6, &d.7, &d.8];
    for (k, set) in sets.iter().enumerate() {
        assert_eq!(bits(got[3 * k]), bits(set.axis(0)), "set {k} x");
        assert_eq!(bits(got[3 * k + 1]), bits(set.axis(1)), "set {k} y");
        assert_eq!(bits(got[3 * k + 2]), bits(set.volumes()), "set {k} volumes");
    }
    same_matrix("C_EH", (&d.9, &d.10, &d.11), &w.model.operators.c_eh);
    same_matrix("C_HE", (&d.12, &d.13, &d.14), &w.model.operators.c_he);
}

/// Every array, shape, block and number of `a` and `b` is bitwise the same.
fn assert_bitwise_same_model(a: &Model, b: &Model) {
    let (sa, sb) = (&a.arrangement, &b.arrangement);
    assert_eq!(sa.polarization, sb.polarization);
    assert_eq!(sa.layout, sb.layout);
    assert_eq!(sa.dx.to_bits(), sb.dx.to_bits());
    assert_eq!(sa.component_set, sb.component_set);
    assert_eq!(sa.sets.len(), sb.sets.len());
    for (k, (x, y)) in sa.sets.iter().zip(&sb.sets).enumerate() {
        assert_eq!(x.dim(), y.dim(), "set {k}");
        for d in 0..x.dim() {
            assert_eq!(bits(x.axis(d)), bits(y.axis(d)), "set {k} axis {d}");
        }
        assert_eq!(bits(x.volumes()), bits(y.volumes()), "set {k} volumes");
    }
    assert_eq!(a.kernel, b.kernel);
    assert_eq!(a.b_over_dx.to_bits(), b.b_over_dx.to_bits());
    assert_eq!(a.medium.eps.to_bits(), b.medium.eps.to_bits());
    assert_eq!(a.medium.mu.to_bits(), b.medium.mu.to_bits());
    assert_eq!(a.dt_max().to_bits(), b.dt_max().to_bits());
    let (oa, ob) = (&a.operators, &b.operators);
    assert_eq!(oa.polarization, ob.polarization);
    assert_eq!(oa.e_blocks, ob.e_blocks);
    assert_eq!(oa.h_blocks, ob.h_blocks);
    assert_eq!(oa.dt.to_bits(), ob.dt.to_bits());
    for (name, x, y) in [("C_EH", &oa.c_eh, &ob.c_eh), ("C_HE", &oa.c_he, &ob.c_he)] {
        assert_eq!(x.shape(), y.shape(), "{name} shape");
        assert!(y.is_csr(), "{name} is CSR");
        same_matrix(
            name,
            (&indptr(y), &y.indices().to_vec(), &y.data().to_vec()),
            x,
        );
    }
}

#[test]
fn read_of_write_is_bitwise_the_model_and_its_header() {
    for text in [SCENE_1D, SCENE_2D] {
        let w = write(text);
        assert_bitwise_same_model(&w.model, &w.loaded.model);
        // and a second trip changes nothing more (the stored consistency is not kept
        // by a loaded model, so compare the models, not the files)
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("again.sphop");
        write_operator_file(&p, &w.loaded.model, text).unwrap();
        let again = read_operator_file(&p).unwrap();
        assert_bitwise_same_model(&w.model, &again.model);
        let mut h = again.header.clone();
        h.consistency = w.loaded.header.consistency.clone();
        assert_eq!(h, w.loaded.header);
    }
}

#[test]
fn stepping_from_the_reloaded_model_gives_bitwise_the_same_fields() {
    for text in [SCENE_1D, SCENE_2D] {
        let w = write(text);
        let mut fresh = Simulation::from_model(w.scene.clone(), w.model.clone()).unwrap();
        let mut reloaded = Simulation::from_model(w.scene.clone(), w.loaded.model).unwrap();
        assert_eq!(
            fresh.stepper.dt().to_bits(),
            reloaded.stepper.dt().to_bits()
        );
        for n in 0..40 {
            fresh.stepper.step().unwrap();
            reloaded.stepper.step().unwrap();
            assert_eq!(
                bits(fresh.stepper.e()),
                bits(reloaded.stepper.e()),
                "E after {n} steps"
            );
            assert_eq!(
                bits(fresh.stepper.h()),
                bits(reloaded.stepper.h()),
                "H after {n} steps"
            );
        }
        let peak = fresh.stepper.e().iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak > 0.0, "the comparison is of non-zero fields");
    }
}
