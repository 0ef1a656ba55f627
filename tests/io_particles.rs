//! Particle files (CSV and `.npy`) and the field/coordinate `.npy` outputs.

use sph_op::io::{
    read_npy_f64, read_particles, write_coordinates_npy, write_field_npy, write_npy_f64,
    write_particles_csv,
};
use sph_op::particles::ParticleSet;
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

fn assert_same_set(a: &ParticleSet, b: &ParticleSet) {
    assert_eq!(a.dim(), b.dim());
    assert_eq!(a.len(), b.len());
    for axis in 0..a.dim() {
        assert_eq!(bits(a.axis(axis)), bits(b.axis(axis)), "axis {axis}");
    }
    assert_eq!(bits(a.volumes()), bits(b.volumes()));
}

/// Awkward but valid particles: finite coordinates (including -0 and extremes),
/// positive volumes.
fn awkward_set(dim: usize, n: usize) -> ParticleSet {
    let special = [
        0.0,
        -0.0,
        1e-300,
        -1.7976931348623157e308,
        5e-324,
        0.1,
        -2.5e17,
    ];
    let mut state = 0x1234_5678_9abc_def1u64 ^ dim as u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let coords = (0..dim)
        .map(|a| {
            (0..n)
                .map(|i| {
                    if (i + a) % 3 == 0 {
                        special[(i + a) % special.len()]
                    } else {
                        (next() >> 11) as f64 / (1u64 << 40) as f64 - 4096.0
                    }
                })
                .collect()
        })
        .collect();
    let volumes = (0..n)
        .map(|i| match i % 4 {
            0 => 5e-324,
            1 => 1e300,
            _ => ((next() >> 11) as f64 + 1.0) / (1u64 << 53) as f64,
        })
        .collect();
    ParticleSet::new(coords, volumes)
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
fn csv_round_trips_bitwise_in_every_dimension() {
    let dir = tempfile::tempdir().unwrap();
    for dim in 1..=3 {
        let set = awkward_set(dim, 50);
        let path = dir.path().join(format!("p{dim}.csv"));
        write_particles_csv(&path, &set).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text.lines().next().unwrap(),
            ["x,volume", "x,y,volume", "x,y,z,volume"][dim - 1]
        );
        assert_same_set(&read_particles(&path, dim, None).unwrap(), &set);
        // The file's volumes win over a default.
        assert_same_set(&read_particles(&path, dim, Some(7.0)).unwrap(), &set);
    }
}

#[test]
fn npy_tables_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    for dim in 1..=3 {
        let set = awkward_set(dim, 20);
        let n = set.len();
        let mut table = Vec::with_capacity(n * (dim + 1));
        for i in 0..n {
            for a in 0..dim {
                table.push(set.axis(a)[i]);
            }
            table.push(set.volumes()[i]);
        }
        let path = dir.path().join(format!("t{dim}.npy"));
        write_npy_f64(&path, &[n, dim + 1], &table).unwrap();
        assert_same_set(&read_particles(&path, dim, None).unwrap(), &set);
        // Coordinates only (the coordinates writer), with a default volume.
        let coords = write_coordinates_npy(dir.path(), &format!("c{dim}"), &set).unwrap();
        let back = read_particles(&coords, dim, Some(0.25)).unwrap();
        for a in 0..dim {
            assert_eq!(bits(back.axis(a)), bits(set.axis(a)));
        }
        assert!(back.volumes().iter().all(|&v| v == 0.25));
    }
    // A 1-D array is a 1-D particle set.
    let line = write_field_npy(dir.path(), "line", &[0.0, 0.5, 1.0]).unwrap();
    let set = read_particles(&line, 1, Some(0.5)).unwrap();
    assert_eq!(set.axis(0), [0.0, 0.5, 1.0]);
}

#[test]
fn good_fixtures() {
    let set = read_particles(&data("particles", "with_header.csv"), 2, None).unwrap();
    assert_eq!(set.axis(0), [0.0, 0.5, 1.5]);
    assert_eq!(set.axis(1), [0.0, -1e-3, 2.0]);
    assert_eq!(set.volumes(), [0.25, 0.25, 0.5]);
    let path = data("particles", "comments_spaces.csv");
    let set = read_particles(&path, 2, Some(0.5)).unwrap();
    assert_eq!(set.axis(0), [0.0, 0.5]);
    assert_eq!(set.axis(1), [0.0, 1.0]);
    assert_eq!(set.volumes(), [0.5, 0.5]);
    expect_bad(
        read_particles(&path, 2, None),
        "comments_spaces.csv",
        "line 3: 2 column(s) hold only the coordinates; a volume column (column 3) is needed",
    );
    let set = read_particles(&data("particles", "table.npy"), 2, None).unwrap();
    assert_eq!(set.axis(1), [1.0, 3.0]);
    assert_eq!(set.volumes(), [0.5, 0.5]);
    let set = read_particles(&data("particles", "coords_only.npy"), 2, Some(2.0)).unwrap();
    assert_eq!(set.len(), 3);
    assert_eq!(set.axis(0), [0.0, 2.0, 4.0]);
    // The same N×3 table is a 3-D set without volumes, or a 2-D set with them.
    let set = read_particles(&data("particles", "table.npy"), 3, Some(1.0)).unwrap();
    assert_eq!(set.axis(2), [0.5, 0.5]);
}

#[test]
fn bad_files_are_rejected_with_file_and_line() {
    let cases = [
        ("empty.csv", "no particles"),
        ("comments_only.csv", "no particles"),
        ("header_only.csv", "no particles"),
        (
            "inconsistent_columns.csv",
            "line 3: 2 columns, but line 1 has 3",
        ),
        (
            "wrong_column_count.csv",
            "line 1: 4 columns, expected 2 (coordinates) or 3",
        ),
        ("header_mismatch.csv", "line 2: 3 columns, but line 1 has 2"),
        (
            "not_a_number.csv",
            "line 3: column 2: 'oops' is not a number",
        ),
        ("empty_field.csv", "line 1: column 2 is empty"),
        (
            "nan_coordinate.csv",
            "line 2: coordinate x = NaN is not finite",
        ),
        (
            "inf_coordinate.csv",
            "line 1: coordinate y = inf is not finite",
        ),
        ("negative_volume.csv", "line 2: volume -0.5 is not positive"),
        ("zero_volume.csv", "line 1: volume 0 is not positive"),
        (
            "no_volume.csv",
            "line 1: 2 column(s) hold only the coordinates",
        ),
        (
            "wrong_shape.npy",
            "array shape [3, 4] is not a particle table",
        ),
        ("zero_rows.npy", "no particles"),
        ("nan_row.npy", "row 1: coordinate x = NaN is not finite"),
        ("negative_volume.npy", "row 0: volume -1 is not positive"),
    ];
    for (name, fragment) in cases {
        expect_bad(
            read_particles(&data("bad_particles", name), 2, None),
            name,
            fragment,
        );
    }
    // Coordinates-only files are fine once a default volume is given.
    let set = read_particles(&data("bad_particles", "no_volume.csv"), 2, Some(0.1)).unwrap();
    assert_eq!(set.volumes(), [0.1, 0.1]);
    // A bad .npy file is reported by the .npy reader.
    expect_bad(
        read_particles(&data("bad_npy", "truncated_data.npy"), 1, Some(1.0)),
        "truncated_data.npy",
        "truncated data",
    );
}

#[test]
fn csv_lines_are_bounded_and_comments_end_them() {
    let dir = tempfile::tempdir().unwrap();
    // One 1 MiB line: refused at the line limit, not read into one record.
    let long = dir.path().join("long.csv");
    std::fs::write(&long, vec![b'1'; 1 << 20]).unwrap();
    expect_bad(
        read_particles(&long, 2, Some(1.0)),
        "long.csv",
        "line 1: longer than 4096 bytes",
    );
    let late = dir.path().join("late.csv");
    let mut text = "0,1\n".repeat(3);
    text.push_str(&"9".repeat(5000));
    std::fs::write(&late, text).unwrap();
    expect_bad(
        read_particles(&late, 2, Some(1.0)),
        "late.csv",
        "line 4: longer than 4096 bytes",
    );
    // A comment ends the line wherever it starts, commas and quotes in it included;
    // a line without a comma is split at whitespace; quotes are not CSV quoting.
    let commented = dir.path().join("commented.csv");
    std::fs::write(
        &commented,
        "x,y # names, then\n\n0 1 # a, b\n  # \"unbalanced\n2,3 # \"x\n",
    )
    .unwrap();
    let set = read_particles(&commented, 2, Some(0.5)).unwrap();
    assert_eq!(set.axis(0), [0.0, 2.0]);
    assert_eq!(set.axis(1), [1.0, 3.0]);
    // Lines are counted as written: blank and comment lines, CRLF line breaks.
    let crlf = dir.path().join("crlf.csv");
    std::fs::write(&crlf, "0,1\r\n\r\n# c\r\n\n2,x\r\n").unwrap();
    expect_bad(
        read_particles(&crlf, 2, Some(1.0)),
        "crlf.csv",
        "line 5: column 2: 'x' is not a number",
    );
    let quoted = dir.path().join("quoted.csv");
    std::fs::write(&quoted, "0,1\n\"2\",3\n").unwrap();
    expect_bad(
        read_particles(&quoted, 2, Some(1.0)),
        "quoted.csv",
        "line 2: column 1: '\"2\"' is not a number",
    );
}

#[test]
fn bad_arguments_are_invalid_argument_errors() {
    let path = data("particles", "with_header.csv");
    for dim in [0, 4] {
        let err = read_particles(&path, dim, None).unwrap_err();
        assert!(matches!(err, Error::InvalidArgument { ref name, .. } if name == "dim"));
    }
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = read_particles(&path, 2, Some(v)).unwrap_err();
        assert!(matches!(err, Error::InvalidArgument { ref name, .. } if name == "default_volume"));
    }
    let err = read_particles(Path::new("/nonexistent/p.csv"), 2, None).unwrap_err();
    assert!(matches!(err, Error::Io { .. }) && err.to_string().contains("/nonexistent/p.csv"));
}

#[test]
fn field_and_coordinate_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("snapshots/step_10");
    let values = [1.0, -0.0, f64::NAN, 5e-324];
    let p = write_field_npy(&out, "ez_000010", &values).unwrap();
    assert_eq!(p, out.join("ez_000010.npy"));
    let (shape, back) = read_npy_f64(&p).unwrap();
    assert_eq!(shape, [4]);
    assert_eq!(bits(&back), bits(&values));
    // `.npy` is not doubled.
    assert_eq!(
        write_field_npy(&out, "hx.npy", &values).unwrap(),
        out.join("hx.npy")
    );
    let set = awkward_set(2, 7);
    let p = write_coordinates_npy(&out, "ez_xy", &set).unwrap();
    let (shape, xy) = read_npy_f64(&p).unwrap();
    assert_eq!(shape, [7, 2]);
    for i in 0..7 {
        assert_eq!(xy[2 * i].to_bits(), set.axis(0)[i].to_bits());
        assert_eq!(xy[2 * i + 1].to_bits(), set.axis(1)[i].to_bits());
    }
    for bad in ["", "a/b", "..", "x\\y"] {
        let err = write_field_npy(&out, bad, &values).unwrap_err();
        assert!(matches!(err, Error::InvalidArgument { ref name, .. } if name == "name"));
    }
}

#[test]
fn numpy_reads_our_outputs() {
    if !python_can_import("numpy", "the numpy check of our outputs") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let set = awkward_set(3, 12);
    let csv = dir.path().join("p.csv");
    write_particles_csv(&csv, &set).unwrap();
    let coords = write_coordinates_npy(dir.path(), "xyz", &set).unwrap();
    let field = write_field_npy(dir.path(), "ez", set.volumes()).unwrap();
    let script = r#"
import sys, numpy as np
t = np.loadtxt(sys.argv[1], delimiter=',', skiprows=1)
print(t.shape, t.view('<u8').ravel().tolist())
c = np.load(sys.argv[2])
print(c.shape, c.view('<u8').ravel().tolist())
f = np.load(sys.argv[3])
print(f.shape, f.view('<u8').tolist())
"#;
    let out = Command::new("python3")
        .args(["-c", script])
        .args([&csv, &coords, &field])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let n = set.len();
    let mut table = Vec::new();
    let mut xyz = Vec::new();
    for i in 0..n {
        for a in 0..3 {
            table.push(set.axis(a)[i]);
            xyz.push(set.axis(a)[i]);
        }
        table.push(set.volumes()[i]);
    }
    assert_eq!(lines[0], format!("({n}, 4) {:?}", bits(&table)));
    assert_eq!(lines[1], format!("({n}, 3) {:?}", bits(&xyz)));
    assert_eq!(lines[2], format!("({n},) {:?}", bits(set.volumes())));
}
