//! scipy CSR `.npz` archives: round trips, scipy-written fixtures, bad archives, and
//! `scipy.sparse.load_npz` itself.

use sph_op::io::{read_npz_members, read_scipy_csr_npz, write_scipy_csr_npz, NpyData, NpyDtype};
use sph_op::operator::SparseMatrix;
use sph_op::Error;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "common/python_modules.rs"]
mod python_modules;
use python_modules::python_can_import;

#[path = "common/allocation_guard.rs"]
mod allocation_guard;

#[global_allocator]
static GUARD: allocation_guard::Guard = allocation_guard::Guard;

fn data(folder: &str, name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(folder)
        .join(name)
}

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

fn expect_bad<T: std::fmt::Debug>(result: sph_op::Result<T>, file: &str, fragment: &str) {
    match result {
        Err(Error::BadFile { path, reason }) => {
            assert!(path.contains(file), "{file}: error names '{path}'");
            assert!(
                reason.contains(fragment),
                "{file}: reason '{reason}' lacks '{fragment}'"
            );
        }
        other => panic!("{file}: expected a bad-file error with '{fragment}', got {other:?}"),
    }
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
        let back = read_scipy_csr_npz(&path).unwrap();
        assert_identical(&back, &m);
    }
}

#[test]
fn members_follow_the_scipy_layout() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("op.npz");
    let m = fixture_matrix();
    write_scipy_csr_npz(&path, &m).unwrap();
    let members = read_npz_members(&path).unwrap();
    let names: Vec<&str> = members.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["indices", "indptr", "format", "shape", "data"]);
    let get = |k: &str| &members.iter().find(|(n, _)| n == k).unwrap().1;
    assert_eq!(get("indices").data, NpyData::I32(vec![0, 3, 1, 2]));
    assert_eq!(get("indptr").data, NpyData::I32(vec![0, 2, 2, 4]));
    assert_eq!(get("shape").data, NpyData::I64(vec![3, 4]));
    assert_eq!(get("shape").shape, [2]);
    assert_eq!(get("data").data, NpyData::F64(m.data().to_vec()));
    let format = get("format");
    assert!(format.shape.is_empty());
    assert_eq!(format.dtype(), NpyDtype::Bytes(3));
    assert_eq!(
        format.data,
        NpyData::Bytes {
            item_size: 3,
            bytes: b"csr".to_vec()
        }
    );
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
    let members = read_npz_members(&path).unwrap();
    let get = |k: &str| &members.iter().find(|(n, _)| n == k).unwrap().1;
    assert_eq!(get("indices").data, NpyData::I64(vec![5, cols as i64 - 1]));
    assert_eq!(get("indptr").data, NpyData::I64(vec![0, 1, 2]));
    assert_identical(&read_scipy_csr_npz(&path).unwrap(), &m);
}

#[test]
fn csc_input_is_written_as_csr() {
    let m = random_matrix(20, 30, 4, 3);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("from_csc.npz");
    write_scipy_csr_npz(&path, &m.to_csc()).unwrap();
    assert_identical(&read_scipy_csr_npz(&path).unwrap(), &m);
}

#[test]
fn reads_scipy_and_numpy_written_archives() {
    let m = fixture_matrix();
    for name in ["scipy_csr_matrix.npz", "scipy_csr_array.npz"] {
        assert_identical(&read_scipy_csr_npz(&data("npz", name)).unwrap(), &m);
    }
    let array = read_npz_members(&data("npz", "scipy_csr_array.npz")).unwrap();
    assert!(array
        .iter()
        .any(|(n, a)| n == "_is_array" && a.data == NpyData::Bool(vec![true])));
    let members = read_npz_members(&data("npz", "numpy_savez.npz")).unwrap();
    assert_eq!(members.len(), 2);
    assert_eq!(members[0].0, "a");
    assert_eq!(members[0].1.data, NpyData::F64(vec![0.0, 1.0, 2.0]));
    assert_eq!(members[1].0, "b");
    assert_eq!(members[1].1.data, NpyData::I32(vec![1, 2]));
    // Unsorted columns are sorted, duplicates summed (scipy's meaning).
    let u = read_scipy_csr_npz(&data("npz", "unsorted_duplicates.npz")).unwrap();
    assert_identical(
        &u,
        &SparseMatrix::new((2, 4), vec![0, 2, 3], vec![0, 3, 1], vec![2.0, 1.5, 4.0]),
    );
}

#[test]
fn bad_archives_are_rejected_with_a_reason() {
    let cases = [
        ("empty.npz", "empty file"),
        ("not_zip.npz", "not a ZIP/.npz archive"),
        ("truncated.npz", "truncated ZIP archive"),
        ("compressed.npz", "only stored (uncompressed) members"),
        ("bad_crc.npz", "CRC-32 mismatch"),
        (
            "huge_member.npz",
            "members claim more bytes than the whole file",
        ),
        (
            "overlapping_members.npz",
            "members claim more bytes than the whole file",
        ),
        (
            "huge_entry_count.npz",
            "central directory claims 60000 members",
        ),
        ("member_not_npy.npz", "'notes.txt' is not a .npy array"),
        ("csc_format.npz", "sparse format 'csc' is not supported"),
        ("missing_indptr.npz", "no 'indptr' member"),
        (
            "index_out_of_range.npz",
            "is column 7 but the matrix has 4 columns",
        ),
        ("indptr_decreasing.npz", "'indptr' decreases at row 1"),
        (
            "data_wrong_length.npz",
            "'indices' has 2 entries but 'data' has 3",
        ),
    ];
    for (name, fragment) in cases {
        expect_bad(read_scipy_csr_npz(&data("bad_npz", name)), name, fragment);
    }
    // Archive-level problems are found by the member reader too.
    for (name, fragment) in &cases[..9] {
        expect_bad(read_npz_members(&data("bad_npz", name)), name, fragment);
    }
}

#[test]
fn truncating_or_corrupting_an_archive_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("op.npz");
    write_scipy_csr_npz(&path, &fixture_matrix()).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.npz");
    for len in 0..bytes.len() {
        std::fs::write(&cut, &bytes[..len]).unwrap();
        assert!(
            matches!(read_npz_members(&cut), Err(Error::BadFile { .. })),
            "cut at {len}"
        );
    }
    // Any single flipped byte is caught (CRC, structure or a CSR check) or harmless
    // (e.g. inside a timestamp); it never panics.
    for k in 0..bytes.len() {
        let mut bad = bytes.clone();
        bad[k] ^= 0x5a;
        std::fs::write(&cut, &bad).unwrap();
        let _ = read_scipy_csr_npz(&cut);
    }
}

#[test]
fn missing_file_is_an_io_error() {
    let err = read_scipy_csr_npz(Path::new("/nonexistent/op.npz")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/op.npz"));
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
