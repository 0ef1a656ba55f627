//! scipy CSR `.npz` archives as written: members read back with the `zip` and `npyz`
//! crates (layout, dtypes, bitwise values, fixed bytes), and `scipy.sparse.load_npz`
//! itself. sph-op has no `.npz` reader of its own.

use sph_op::io::write_scipy_csr_npz;
use sph_op::operator::SparseMatrix;
use std::io::Read;
use std::path::Path;
use std::process::Command;

#[path = "common/python_modules.rs"]
mod python_modules;
use python_modules::python_can_import;

#[path = "common/allocation_guard.rs"]
mod allocation_guard;

#[global_allocator]
static GUARD: allocation_guard::Guard = allocation_guard::Guard;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Same shape, structure and value bits.
fn assert_identical(a: &SparseMatrix, b: &SparseMatrix) {
    assert_eq!(a.shape(), b.shape());
    assert!(a.is_csr() && b.is_csr());
    assert_eq!(a.indptr().to_proper(), b.indptr().to_proper());
    assert_eq!(a.indices(), b.indices());
    assert_eq!(bits(a.data()), bits(b.data()));
}

/// A deterministic random sparse matrix with awkward values.
fn random_matrix(rows: usize, cols: usize, per_row: usize, seed: u64) -> SparseMatrix {
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let specials = [-0.0, 5e-324, f64::MAX, -1e-300, std::f64::consts::E];
    let mut tri = sprs::TriMatI::<f64, u32>::new((rows, cols));
    for i in 0..rows {
        for k in 0..per_row.min(cols) {
            let j = (next() % cols as u64) as usize;
            let v = if (i + k) % 7 == 0 {
                specials[(i + k) % specials.len()]
            } else {
                (next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            tri.add_triplet(i, j, v);
        }
    }
    tri.to_csr()
}

/// The matrix of the scipy fixtures: [[1.5, 0, 0, -2], [0, 0, 0, 0], [0, 3.25, 1e-300, 0]].
fn fixture_matrix() -> SparseMatrix {
    SparseMatrix::new(
        (3, 4),
        vec![0, 2, 2, 4],
        vec![0, 3, 1, 2],
        vec![1.5, -2.0, 3.25, 1e-300],
    )
}

/// One `.npy` member as read by `npyz`: its dtype descriptor, shape and raw values.
struct Member {
    name: String,
    descr: String,
    shape: Vec<u64>,
    body: Vec<u8>,
}

impl Member {
    fn i64s(&self) -> Vec<i64> {
        let npy = npyz::NpyFile::new(&self.body[..]).unwrap();
        match self.descr.as_str() {
            "<i4" => npy
                .into_vec::<i32>()
                .unwrap()
                .into_iter()
                .map(i64::from)
                .collect(),
            "<i8" => npy.into_vec::<i64>().unwrap(),
            other => panic!("{}: index dtype {other}", self.name),
        }
    }

    fn f64s(&self) -> Vec<f64> {
        assert_eq!(self.descr, "<f8", "{}", self.name);
        npyz::NpyFile::new(&self.body[..])
            .unwrap()
            .into_vec::<f64>()
            .unwrap()
    }
}

/// Every member of an archive, in archive order, each checked to be stored.
fn members(path: &Path) -> Vec<Member> {
    let mut archive = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..archive.len())
        .map(|k| {
            let mut f = archive.by_index(k).unwrap();
            assert_eq!(f.compression(), zip::CompressionMethod::Stored);
            let mut body = Vec::new();
            f.read_to_end(&mut body).unwrap();
            let npy = npyz::NpyFile::new(&body[..]).unwrap();
            let name = f.name().to_string();
            let descr = match npy.header().dtype() {
                npyz::DType::Plain(t) => t.to_string(),
                other => panic!("{name}: dtype {other:?}"),
            };
            let shape = npy.shape().to_vec();
            Member {
                name,
                descr,
                shape,
                body,
            }
        })
        .collect()
}

/// The matrix an archive holds, rebuilt from its members.
fn read_back(path: &Path) -> SparseMatrix {
    let ms = members(path);
    let get = |k: &str| ms.iter().find(|m| m.name == k).unwrap();
    let shape = get("shape.npy").i64s();
    let indptr: Vec<usize> = get("indptr.npy")
        .i64s()
        .iter()
        .map(|&p| p as usize)
        .collect();
    let indices: Vec<u32> = get("indices.npy")
        .i64s()
        .iter()
        .map(|&j| j as u32)
        .collect();
    SparseMatrix::new(
        (shape[0] as usize, shape[1] as usize),
        indptr,
        indices,
        get("data.npy").f64s(),
    )
}

fn test_matrices() -> Vec<(&'static str, SparseMatrix)> {
    vec![
        ("empty_0x0", SparseMatrix::zero((0, 0))),
        ("empty_3x0", SparseMatrix::zero((3, 0))),
        ("empty_0x5", SparseMatrix::zero((0, 5))),
        ("zero_4x4", SparseMatrix::zero((4, 4))),
        ("identity", SparseMatrix::eye(7)),
        ("fixture", fixture_matrix()),
        ("random", random_matrix(300, 200, 9, 42)),
        ("wide_random", random_matrix(5, 100_000, 40, 7)),
    ]
}

#[test]
fn csr_round_trips_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    for (name, m) in test_matrices() {
        let path = dir.path().join(format!("{name}.npz"));
        write_scipy_csr_npz(&path, &m).unwrap();
        assert_identical(&read_back(&path), &m);
    }
}

#[test]
fn members_follow_the_scipy_layout() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("op.npz");
    let m = fixture_matrix();
    write_scipy_csr_npz(&path, &m).unwrap();
    let ms = members(&path);
    let names: Vec<&str> = ms.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "indices.npy",
            "indptr.npy",
            "format.npy",
            "shape.npy",
            "data.npy"
        ]
    );
    let get = |k: &str| ms.iter().find(|m| m.name == k).unwrap();
    assert_eq!(get("indices.npy").descr, "<i4");
    assert_eq!(get("indices.npy").i64s(), [0, 3, 1, 2]);
    assert_eq!(get("indptr.npy").descr, "<i4");
    assert_eq!(get("indptr.npy").i64s(), [0, 2, 2, 4]);
    assert_eq!(get("shape.npy").descr, "<i8");
    assert_eq!(get("shape.npy").shape, [2]);
    assert_eq!(get("shape.npy").i64s(), [3, 4]);
    assert_eq!(bits(&get("data.npy").f64s()), bits(m.data()));
    let format = get("format.npy");
    assert!(format.shape.is_empty());
    assert_eq!(format.descr, "|S3");
    assert!(format.body.ends_with(b"csr"));
    // Same content, same bytes (fixed timestamps).
    let again = dir.path().join("again.npz");
    write_scipy_csr_npz(&again, &m).unwrap();
    assert_eq!(
        std::fs::read(&path).unwrap(),
        std::fs::read(&again).unwrap()
    );
}

#[test]
fn more_than_2_pow_31_columns_use_i8_indices() {
    let cols = 3_000_000_000usize;
    let m = SparseMatrix::new(
        (2, cols),
        vec![0, 1, 2],
        vec![5, (cols - 1) as u32],
        vec![1.0, -1.0],
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wide.npz");
    write_scipy_csr_npz(&path, &m).unwrap();
    let ms = members(&path);
    let get = |k: &str| ms.iter().find(|m| m.name == k).unwrap();
    assert_eq!(get("indices.npy").descr, "<i8");
    assert_eq!(get("indices.npy").i64s(), [5, cols as i64 - 1]);
    assert_eq!(get("indptr.npy").descr, "<i8");
    assert_eq!(get("indptr.npy").i64s(), [0, 1, 2]);
    assert_identical(&read_back(&path), &m);
}

#[test]
fn csc_input_is_written_as_csr() {
    let m = random_matrix(20, 30, 4, 3);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("from_csc.npz");
    write_scipy_csr_npz(&path, &m.to_csc()).unwrap();
    assert_identical(&read_back(&path), &m);
}

#[test]
fn scipy_load_npz_reads_what_we_write() {
    if !python_can_import("scipy.sparse, numpy", "the scipy.sparse.load_npz check") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut matrices = test_matrices();
    matrices.push((
        "wide_cols",
        SparseMatrix::new(
            (2, 3_000_000_000),
            vec![0, 1, 2],
            vec![5, 2_999_999_999],
            vec![1.0, -1.0],
        ),
    ));
    let script = r#"
import sys, zipfile, numpy as np, scipy.sparse as sp
for p in sys.argv[1:]:
    assert zipfile.ZipFile(p).testzip() is None
    z = np.load(p, allow_pickle=False)
    assert z['format'].dtype.str == '|S3' and z['format'].shape == () and z['format'][()] == b'csr'
    assert z['shape'].dtype.str == '<i8'
    m = sp.load_npz(p)
    assert m.format == 'csr' and m.has_sorted_indices and m.dtype == np.float64
    print(m.shape[0], m.shape[1], m.indices.dtype.str, m.indptr.tolist(), m.indices.tolist(),
          m.data.view('<u8').tolist())
"#;
    let mut cmd = Command::new("python3");
    cmd.args(["-c", script]);
    for (name, m) in &matrices {
        let path = dir.path().join(format!("{name}.npz"));
        write_scipy_csr_npz(&path, m).unwrap();
        cmd.arg(path);
    }
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), matrices.len());
    for ((name, m), line) in matrices.iter().zip(lines) {
        let dtype = if m.cols() > i32::MAX as usize {
            "<i8"
        } else {
            "<i4"
        };
        let expected = format!(
            "{} {} {dtype} {:?} {:?} {:?}",
            m.rows(),
            m.cols(),
            m.indptr().to_proper(),
            m.indices(),
            bits(m.data())
        );
        assert_eq!(line, expected, "{name}");
    }
    eprintln!(
        "scipy.sparse.load_npz agrees on {} matrices",
        matrices.len()
    );
}
