//! MatrixMarket export/import: round trips, scipy-written fixtures, bad files, and
//! `scipy.io.mmread` itself.

use sph_op::io::{read_matrix_market, write_matrix_market};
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

fn assert_identical(a: &SparseMatrix, b: &SparseMatrix) {
    assert_eq!(a.shape(), b.shape());
    assert_eq!(a.indptr().to_proper(), b.indptr().to_proper());
    assert_eq!(a.indices(), b.indices());
    assert_eq!(bits(a.data()), bits(b.data()));
}

fn random_matrix(rows: usize, cols: usize, per_row: usize, seed: u64) -> SparseMatrix {
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let specials = [
        -0.0,
        5e-324,
        f64::MAX,
        -1e-300,
        0.1,
        std::f64::consts::PI,
        123456789012345680.0,
    ];
    let mut tri = sprs::TriMatI::<f64, u32>::new((rows, cols));
    for i in 0..rows {
        for k in 0..per_row.min(cols) {
            let j = (next() % cols as u64) as usize;
            let v = if (i + k) % 5 == 0 {
                specials[(i + k) % specials.len()]
            } else {
                // Any finite bit pattern.
                let mut x = f64::from_bits(next());
                while !x.is_finite() {
                    x = f64::from_bits(next());
                }
                x
            };
            tri.add_triplet(i, j, v);
        }
    }
    tri.to_csr()
}

fn fixture_matrix() -> SparseMatrix {
    SparseMatrix::new(
        (3, 4),
        vec![0, 2, 2, 4],
        vec![0, 3, 1, 2],
        vec![1.5, -2.0, 3.25, 1e-300],
    )
}

fn test_matrices() -> Vec<(&'static str, SparseMatrix)> {
    vec![
        ("empty_0x0", SparseMatrix::zero((0, 0))),
        ("zero_4x3", SparseMatrix::zero((4, 3))),
        ("identity", SparseMatrix::eye(6)),
        ("fixture", fixture_matrix()),
        ("random", random_matrix(150, 90, 6, 11)),
    ]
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

#[test]
fn round_trips_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    for (name, m) in test_matrices() {
        let path = dir.path().join(format!("{name}.mtx"));
        write_matrix_market(&path, &m).unwrap();
        assert_identical(&read_matrix_market(&path).unwrap(), &m);
    }
}

#[test]
fn writes_coordinate_real_general() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("op.mtx");
    write_matrix_market(&path, &fixture_matrix()).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with("% ")).collect();
    assert_eq!(lines[0], "%%MatrixMarket matrix coordinate real general");
    assert_eq!(lines[1], "3 4 4");
    assert_eq!(&lines[2..5], ["1 1 1.5", "1 4 -2", "3 2 3.25"]);
    assert!(lines[5].starts_with("3 3 0.000"));
    assert_eq!(lines.len(), 6);
}

#[test]
fn reads_scipy_and_symmetric_files() {
    assert_identical(
        &read_matrix_market(&data("mtx", "scipy_written.mtx")).unwrap(),
        &fixture_matrix(),
    );
    // Lower triangle stored; the upper one is mirrored.
    let sym = read_matrix_market(&data("mtx", "symmetric.mtx")).unwrap();
    let expected = SparseMatrix::new(
        (3, 3),
        vec![0, 2, 3, 4],
        vec![0, 2, 1, 0],
        vec![2.0, -1.5, 4e-3, -1.5],
    );
    assert_identical(&sym, &expected);
    let skew = read_matrix_market(&data("mtx", "skew_symmetric.mtx")).unwrap();
    assert_identical(
        &skew,
        &SparseMatrix::new((2, 2), vec![0, 1, 2], vec![1, 0], vec![-3.0, 3.0]),
    );
}

#[test]
fn bad_files_are_rejected_with_a_line_number() {
    let cases = [
        ("empty.mtx", "empty file"),
        ("not_matrix_market.mtx", "not a MatrixMarket file"),
        (
            "array_format.mtx",
            "line 1: the dense 'array' format is not supported",
        ),
        (
            "complex_field.mtx",
            "line 1: field 'complex' is not supported",
        ),
        (
            "integer_field.mtx",
            "line 1: field 'integer' is not supported",
        ),
        (
            "pattern_field.mtx",
            "line 1: field 'pattern' is not supported",
        ),
        ("header_only.mtx", "no size line"),
        ("bad_size_line.mtx", "line 2: expected the size line"),
        (
            "huge_entry_count.mtx",
            "line 2: the size line declares 1000000000000 entries",
        ),
        ("truncated.mtx", "declares 5 entries"),
        (
            "extra_entries.mtx",
            "line 4: more entries than the 1 declared",
        ),
        (
            "row_out_of_range.mtx",
            "line 4: row index 4 is outside 1..=3",
        ),
        ("zero_index.mtx", "line 3: row index 0 is outside"),
        ("nan_value.mtx", "line 3: value 'nan' is not finite"),
        ("bad_value.mtx", "line 3: value 'one' is not a number"),
        ("too_many_fields.mtx", "line 3: expected 'row col value'"),
        ("huge_dims.mtx", "does not fit the u32 indices"),
        (
            "skew_diagonal.mtx",
            "line 3: a skew-symmetric file cannot store a diagonal",
        ),
    ];
    for (name, fragment) in cases {
        expect_bad(read_matrix_market(&data("bad_mtx", name)), name, fragment);
    }
}

#[test]
fn truncated_entry_lists_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("short.mtx");
    // Enough bytes for the declared count, but only two entries.
    std::fs::write(
        &path,
        "%%MatrixMarket matrix coordinate real general\n3 3 3\n1 1 1.0\n2 2 2.0\n\n\n\n\n\n\n",
    )
    .unwrap();
    expect_bad(
        read_matrix_market(&path),
        "short.mtx",
        "declares 3 entries but the file has 2",
    );
    // Cutting a written file anywhere is an error, never a panic or a hang.
    let full = dir.path().join("full.mtx");
    write_matrix_market(&full, &fixture_matrix()).unwrap();
    let bytes = std::fs::read(&full).unwrap();
    let body_start = bytes.iter().position(|&b| b == b'\n').unwrap() + 1;
    for len in (0..bytes.len()).filter(|&l| l < body_start || bytes[l - 1] == b'\n') {
        std::fs::write(&path, &bytes[..len]).unwrap();
        assert!(read_matrix_market(&path).is_err(), "cut at {len}");
    }
}

#[test]
fn non_finite_values_are_not_exported() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nan.mtx");
    let m = SparseMatrix::new((2, 2), vec![0, 1, 2], vec![0, 1], vec![1.0, f64::NAN]);
    let err = write_matrix_market(&path, &m).unwrap_err();
    assert!(matches!(err, Error::NonFinite(_)));
    assert!(err.to_string().contains("nan.mtx") && err.to_string().contains("(1, 1)"));
    assert!(!path.exists());
}

#[test]
fn missing_file_is_an_io_error() {
    let err = read_matrix_market(Path::new("/nonexistent/op.mtx")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/op.mtx"));
    let err =
        write_matrix_market(Path::new("/nonexistent/dir/op.mtx"), &fixture_matrix()).unwrap_err();
    assert!(err.to_string().contains("op.mtx"));
}

#[test]
fn scipy_mmread_reads_what_we_write() {
    if !python_can_import("scipy.io, scipy.sparse, numpy", "the scipy.io.mmread check") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let matrices = test_matrices();
    let script = r#"
import sys, numpy as np, scipy.io, scipy.sparse as sp
for p in sys.argv[1:]:
    m = sp.csr_matrix(scipy.io.mmread(p))
    m.sort_indices()
    assert m.dtype == np.float64
    print(m.shape[0], m.shape[1], m.indptr.tolist(), m.indices.tolist(),
          m.data.view('<u8').tolist())
"#;
    let mut cmd = Command::new("python3");
    cmd.args(["-c", script]);
    for (name, m) in &matrices {
        let path = dir.path().join(format!("{name}.mtx"));
        write_matrix_market(&path, m).unwrap();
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
        let expected = format!(
            "{} {} {:?} {:?} {:?}",
            m.rows(),
            m.cols(),
            m.indptr().to_proper(),
            m.indices(),
            bits(m.data())
        );
        assert_eq!(line, expected, "{name}");
    }
    eprintln!("scipy.io.mmread agrees on {} matrices", matrices.len());
}
