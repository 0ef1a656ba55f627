//! `.npy` arrays: round trips, numpy-written fixtures, bad files, and numpy itself.

use sph_op::io::{
    npy_bytes_byte_string, npy_bytes_f64, npy_bytes_i32, npy_bytes_i64, npy_bytes_u32, parse_npy,
    read_npy, read_npy_f64, write_npy_f64, NpyData, NpyDtype,
};
use sph_op::Error;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "common/python_modules.rs"]
mod python_modules;
use python_modules::python_can_import;

/// Refuses any single allocation above 256 MiB (the process aborts), so that a bad
/// file claiming a huge length cannot pass by allocating it.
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

/// Deterministic awkward values: specials first, then random bit patterns.
fn awkward(n: usize) -> Vec<f64> {
    let specials = [
        0.0,
        -0.0,
        1.0,
        -1.5,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::from_bits(0x7ff8_0000_dead_beef), // NaN with a payload
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        std::f64::consts::PI,
    ];
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    (0..n)
        .map(|i| {
            if i < specials.len() {
                specials[i]
            } else {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                f64::from_bits(state)
            }
        })
        .collect()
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
fn f64_round_trips_bitwise_for_every_shape() {
    let dir = tempfile::tempdir().unwrap();
    let shapes: [&[usize]; 7] = [&[], &[0], &[1], &[37], &[3, 4], &[2, 0, 5], &[2, 3, 4]];
    for shape in shapes {
        let n: usize = shape.iter().product();
        let values = awkward(n);
        let path = dir.path().join(format!("a{}.npy", shape.len()));
        write_npy_f64(&path, shape, &values).unwrap();
        let (back_shape, back) = read_npy_f64(&path).unwrap();
        assert_eq!(back_shape, shape);
        assert_eq!(bits(&back), bits(&values), "shape {shape:?}");
        // The file is exactly what the in-memory writer produces.
        assert_eq!(std::fs::read(&path).unwrap(), npy_bytes_f64(shape, &values));
        let any = read_npy(&path).unwrap();
        assert_eq!(any.dtype(), NpyDtype::F64);
        assert_eq!(any.len(), n);
    }
}

#[test]
fn header_is_v1_aligned_and_numpy_shaped() {
    let bytes = npy_bytes_f64(&[3, 4], &[0.0; 12]);
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + header_len) % 64, 0);
    assert_eq!(bytes.len(), 10 + header_len + 96);
    let text = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    assert!(text.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }"));
    assert!(text.ends_with('\n'));
    let one_d = npy_bytes_f64(&[5], &[0.0; 5]);
    assert!(String::from_utf8_lossy(&one_d).contains("'shape': (5,)"));
    let zero_d = npy_bytes_f64(&[], &[1.0]);
    assert!(String::from_utf8_lossy(&zero_d).contains("'shape': ()"));
}

#[test]
fn integer_and_string_writers_parse_back() {
    let u = [0u32, 1, u32::MAX];
    let a = parse_npy("u", &npy_bytes_u32(&u)).unwrap();
    assert_eq!(
        (a.shape.as_slice(), &a.data),
        (&[3][..], &NpyData::U32(u.to_vec()))
    );
    let i = [0i32, -1, i32::MAX, i32::MIN];
    let a = parse_npy("i", &npy_bytes_i32(&i)).unwrap();
    assert_eq!(
        (a.shape.as_slice(), &a.data),
        (&[4][..], &NpyData::I32(i.to_vec()))
    );
    let l = [0i64, -1, i64::MAX, i64::MIN];
    let a = parse_npy("l", &npy_bytes_i64(&l)).unwrap();
    assert_eq!(
        (a.shape.as_slice(), &a.data),
        (&[4][..], &NpyData::I64(l.to_vec()))
    );
    let s = parse_npy("s", &npy_bytes_byte_string(b"csr")).unwrap();
    assert!(s.shape.is_empty());
    assert_eq!(
        s.data,
        NpyData::Bytes {
            item_size: 3,
            bytes: b"csr".to_vec()
        }
    );
    assert!(String::from_utf8_lossy(&npy_bytes_byte_string(b"csr")).contains("'descr': '|S3'"));
    let empty = parse_npy("e", &npy_bytes_i32(&[])).unwrap();
    assert_eq!(empty.shape, [0]);
    assert!(empty.is_empty());
    for bytes in [
        npy_bytes_u32(&u),
        npy_bytes_i64(&l),
        npy_bytes_byte_string(b"x"),
    ] {
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
    }
}

#[test]
#[should_panic(expected = "holds 6 elements but 5 were given")]
fn shape_mismatch_is_a_contract_violation() {
    npy_bytes_f64(&[2, 3], &[0.0; 5]);
}

#[test]
fn reads_numpy_written_files() {
    let special = [
        0.0,
        -0.0,
        1.5,
        -2.25,
        f64::INFINITY,
        f64::NEG_INFINITY,
        5e-324,
        f64::MAX,
        std::f64::consts::PI,
        1e-300,
        123456789.125,
        -1.0,
    ];
    for name in ["f8_3x4_v1.npy", "f8_3x4_v2.npy", "f8_3x4_v3.npy"] {
        let (shape, values) = read_npy_f64(&data("npy", name)).unwrap();
        assert_eq!(shape, [3, 4], "{name}");
        assert_eq!(bits(&values), bits(&special), "{name}");
    }
    let (shape, values) = read_npy_f64(&data("npy", "f4_5.npy")).unwrap();
    assert_eq!(shape, [5]);
    let f4 = [0.1f32, -0.5, 3.0, 1e-30, 65504.0];
    assert_eq!(bits(&values), bits(&f4.map(f64::from)));
    assert_eq!(
        read_npy_f64(&data("npy", "f8_0d.npy")).unwrap(),
        (vec![], vec![2.5])
    );
    assert_eq!(
        read_npy_f64(&data("npy", "f8_2x0.npy")).unwrap(),
        (vec![2, 0], vec![])
    );
    assert_eq!(
        read_npy_f64(&data("npy", "f8_3_fortran_1d.npy")).unwrap(),
        (vec![3], vec![1.0, 2.0, 3.0])
    );
    let cases = [
        ("i4_4.npy", NpyData::I32(vec![0, -1, i32::MAX, i32::MIN])),
        ("i8_3.npy", NpyData::I64(vec![0, -1, 1 << 62])),
        ("u4_3.npy", NpyData::U32(vec![0, 1, u32::MAX])),
        ("b1_3.npy", NpyData::Bool(vec![true, false, true])),
    ];
    for (name, expected) in cases {
        let a = read_npy(&data("npy", name)).unwrap();
        assert_eq!(a.data, expected, "{name}");
    }
    let s = read_npy(&data("npy", "s3_0d.npy")).unwrap();
    assert!(s.shape.is_empty());
    assert_eq!(s.dtype(), NpyDtype::Bytes(3));
}

#[test]
fn bad_files_are_rejected_with_a_reason() {
    let cases = [
        ("empty.npy", "empty file"),
        ("short_magic.npy", "truncated header"),
        ("wrong_magic.npy", "not a .npy file"),
        ("bad_version.npy", "unsupported .npy format version 4.0"),
        ("truncated_preamble.npy", "truncated header"),
        ("truncated_header.npy", "truncated header"),
        ("truncated_data.npy", "truncated data"),
        ("trailing_data.npy", "unexpected bytes after the array"),
        ("big_endian.npy", "big-endian"),
        ("fortran_order.npy", "fortran_order is True"),
        ("int_dtype.npy", "not a floating-point array"),
        ("complex_dtype.npy", "unsupported dtype '<c16'"),
        ("structured.npy", "structured"),
        ("huge_shape.npy", "truncated data"),
        ("overflow_shape.npy", "overflows"),
        ("huge_header_len.npy", "truncated header"),
        ("bad_syntax.npy", "cannot parse the header"),
        ("missing_shape.npy", "missing key 'shape'"),
        ("negative_shape.npy", "dimension cannot be negative"),
        ("non_ascii_header.npy", "not ASCII"),
    ];
    for (name, fragment) in cases {
        let path = data("bad_npy", name);
        expect_bad(read_npy_f64(&path), name, fragment);
        // The same file in memory gives the same verdict (except the dtype check,
        // which only read_npy_f64 makes).
        if name != "int_dtype.npy" {
            let bytes = std::fs::read(&path).unwrap();
            expect_bad(parse_npy(name, &bytes), name, fragment);
            expect_bad(read_npy(&path), name, fragment);
        }
    }
    assert_eq!(
        read_npy(&data("bad_npy", "int_dtype.npy")).unwrap().data,
        NpyData::I64(vec![0, 1, 2, 3])
    );
}

#[test]
fn truncating_a_good_file_anywhere_is_an_error() {
    let bytes = npy_bytes_f64(&[2, 3], &awkward(6));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.npy");
    for len in 0..bytes.len() {
        std::fs::write(&path, &bytes[..len]).unwrap();
        assert!(
            matches!(read_npy_f64(&path), Err(Error::BadFile { .. })),
            "cut at {len}"
        );
        assert!(parse_npy("cut", &bytes[..len]).is_err(), "cut at {len}");
    }
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let err = read_npy_f64(Path::new("/nonexistent/field.npy")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/field.npy"));
    let err = write_npy_f64(Path::new("/nonexistent/dir/out.npy"), &[1], &[1.0]).unwrap_err();
    assert!(err.to_string().contains("out.npy"));
}

#[test]
fn numpy_loads_what_we_write() {
    if !python_can_import("numpy", "the numpy check") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let values = awkward(24);
    let f8 = dir.path().join("f8.npy");
    write_npy_f64(&f8, &[2, 3, 4], &values).unwrap();
    let scalar = dir.path().join("scalar.npy");
    write_npy_f64(&scalar, &[], &[-0.0]).unwrap();
    let mut others = Vec::new();
    for (name, bytes) in [
        ("u4.npy", npy_bytes_u32(&[0, 7, u32::MAX])),
        ("i4.npy", npy_bytes_i32(&[i32::MIN, -1, 5])),
        ("i8.npy", npy_bytes_i64(&[i64::MIN, 0, i64::MAX])),
        ("s3.npy", npy_bytes_byte_string(b"csr")),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        others.push(p);
    }
    let script = r#"
import sys, numpy as np
a = np.load(sys.argv[1], allow_pickle=False)
print(a.dtype.str, a.shape, a.flags.c_contiguous, a.view('<u8').ravel().tolist())
s = np.load(sys.argv[2], allow_pickle=False)
print(s.dtype.str, s.shape, s.view('<u8').tolist())
for p in sys.argv[3:]:
    a = np.load(p, allow_pickle=False)
    print(a.dtype.str, a.shape, a.tolist())
"#;
    let mut cmd = Command::new("python3");
    cmd.args(["-c", script]).arg(&f8).arg(&scalar).args(&others);
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], format!("<f8 (2, 3, 4) True {:?}", bits(&values)));
    assert_eq!(lines[1], format!("<f8 () {}", (-0.0f64).to_bits()));
    assert_eq!(lines[2], "<u4 (3,) [0, 7, 4294967295]");
    assert_eq!(lines[3], "<i4 (3,) [-2147483648, -1, 5]");
    assert_eq!(
        lines[4],
        "<i8 (3,) [-9223372036854775808, 0, 9223372036854775807]"
    );
    assert_eq!(lines[5], "|S3 () b'csr'");
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn in_memory_round_trip(shape in proptest::collection::vec(0usize..5, 0..4),
                                seed in any::<u64>()) {
            let n: usize = shape.iter().product();
            let values: Vec<f64> = (0..n as u64)
                .map(|k| f64::from_bits(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(k)))
                .collect();
            let a = parse_npy("p", &npy_bytes_f64(&shape, &values)).unwrap();
            prop_assert_eq!(&a.shape, &shape);
            match a.data {
                NpyData::F64(v) => prop_assert_eq!(bits(&v), bits(&values)),
                other => prop_assert!(false, "dtype {:?}", other),
            }
        }
    }
}
