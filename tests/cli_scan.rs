//! `sph-op scan` end to end: the JSON object, the table, the CSV file, and the
//! rejection of bad flags with a one-line `error: ...` and exit code 2.

use serde_json::Value;
use sph_op::kernel::KernelKind;
use sph_op::particles::Layout;
use sph_op::scan::{scan, ScanConfig};
use std::collections::BTreeSet;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph-op"))
        .args(args)
        .output()
        .expect("run sph-op")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("utf-8 stdout")
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("utf-8 stderr")
}

fn keys(v: &Value) -> BTreeSet<String> {
    v.as_object()
        .unwrap_or_else(|| panic!("not an object: {v}"))
        .keys()
        .cloned()
        .collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Equality up to the parser: serde_json (without its `float_roundtrip` feature) may
/// read a correctly printed f64 back one or two ulps off, so numbers that went through
/// JSON are compared to 1e-15 relative (≈ 4 ulps); anything else compares exactly.
fn same(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-15 * a.abs().max(b.abs())
}

/// Runs `scan --json` with `args` and returns the parsed object after checking that it
/// is exactly one JSON object on one line, with exit status 0 and no stderr.
fn scan_json(args: &[&str]) -> Value {
    let mut all = vec!["scan", "--json"];
    all.extend_from_slice(args);
    let o = run(&all);
    assert!(o.status.success(), "{all:?}: {}", stderr(&o));
    assert!(stderr(&o).is_empty(), "{all:?}: stderr {}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.trim_end().lines().count(), 1, "not one line: {out}");
    let v: Value = serde_json::from_str(&out).expect("stdout is one JSON value");
    assert!(v.is_object());
    v
}

/// Checks the documented shape of the JSON object; returns the samples' b/Δx.
fn check_shape(v: &Value) -> Vec<f64> {
    assert_eq!(
        keys(v),
        set(&[
            "dim",
            "kernel",
            "layout",
            "tol",
            "samples",
            "intervals",
            "roots"
        ])
    );
    let samples = v["samples"].as_array().expect("samples is a list");
    assert!(!samples.is_empty());
    let mut bs = Vec::new();
    for s in samples {
        assert_eq!(keys(s), set(&["b_over_dx", "order0", "grad0", "grad1"]));
        for k in ["order0", "grad0", "grad1"] {
            let x = num(&s[k]);
            assert!(x.is_finite() && x >= 0.0, "{k} = {x}");
        }
        bs.push(num(&s["b_over_dx"]));
    }
    assert!(bs.windows(2).all(|w| w[0] < w[1]), "samples not ascending");
    let intervals = &v["intervals"];
    assert_eq!(keys(intervals), set(&["order0", "grad0", "grad1"]));
    for k in ["order0", "grad0", "grad1"] {
        for iv in intervals[k].as_array().expect("interval list") {
            let pair = iv.as_array().expect("[lo, hi]");
            assert_eq!(pair.len(), 2, "{iv}");
            let (lo, hi) = (num(&pair[0]), num(&pair[1]));
            assert!(lo <= hi, "{iv}");
            assert!(
                lo >= bs[0] && hi <= *bs.last().unwrap(),
                "{iv} outside the sweep"
            );
        }
    }
    assert_eq!(keys(&v["roots"]), set(&["grad1"]));
    for r in v["roots"]["grad1"].as_array().expect("root list") {
        let r = num(r);
        assert!(r >= bs[0] && r <= *bs.last().unwrap());
    }
    bs
}

#[test]
fn json_has_exactly_the_documented_keys_and_matches_the_library() {
    let v = scan_json(&["--from", "0.3", "--to", "1.2", "--step", "0.05"]);
    let bs = check_shape(&v);
    // Defaults: 1-D, cubic, staggered, tol 1e-2.
    assert_eq!(v["dim"], 1);
    assert_eq!(v["kernel"], "cubic");
    assert_eq!(v["layout"], "staggered");
    assert_eq!(num(&v["tol"]), 1e-2);
    assert_eq!(bs.len(), 19);
    // The same sweep through the library gives the same numbers.
    let lib = scan(&ScanConfig {
        dim: 1,
        kernel: KernelKind::Cubic,
        layout: Layout::Staggered,
        from: 0.3,
        to: 1.2,
        step: 0.05,
        tol: 1e-2,
    })
    .unwrap();
    assert_eq!(lib.samples.len(), bs.len());
    for (s, j) in lib.samples.iter().zip(v["samples"].as_array().unwrap()) {
        for (x, k) in [
            (s.b_over_dx, "b_over_dx"),
            (s.order0, "order0"),
            (s.grad0, "grad0"),
            (s.grad1, "grad1"),
        ] {
            assert!(same(x, num(&j[k])), "{k}: library {x} vs JSON {}", j[k]);
        }
    }
    let roots = v["roots"]["grad1"].as_array().unwrap();
    assert_eq!(roots.len(), lib.roots.grad1.len());
    for (j, &r) in roots.iter().zip(&lib.roots.grad1) {
        assert!(same(num(j), r), "root {j} vs {r}");
    }
    for (k, want) in [
        ("order0", &lib.intervals.order0),
        ("grad0", &lib.intervals.grad0),
        ("grad1", &lib.intervals.grad1),
    ] {
        let got = v["intervals"][k].as_array().unwrap();
        assert_eq!(got.len(), want.len(), "{k}");
        for (p, w) in got.iter().zip(want.iter()) {
            assert!(
                same(num(&p[0]), w[0]) && same(num(&p[1]), w[1]),
                "{k}: {p} vs {w:?}"
            );
        }
    }
}

#[test]
fn json_reports_the_chosen_configuration() {
    let v = scan_json(&[
        "--dim",
        "2",
        "--kernel",
        "gaussian",
        "--layout",
        "collocated",
        "--tol",
        "1e-3",
        "--from",
        "0.3",
        "--to",
        "0.6",
        "--step",
        "0.1",
    ]);
    check_shape(&v);
    assert_eq!(v["dim"], 2);
    assert_eq!(v["kernel"], "gaussian");
    assert_eq!(v["layout"], "collocated");
    assert_eq!(num(&v["tol"]), 1e-3);
    assert_eq!(v["samples"].as_array().unwrap().len(), 4);
    // 2-D defaults to the Yee layout.
    let v = scan_json(&[
        "--dim", "2", "--from", "0.5", "--to", "0.6", "--step", "0.1",
    ]);
    assert_eq!(v["layout"], "yee");
}

#[test]
fn table_without_json() {
    let o = run(&["scan", "--from", "0.3", "--to", "1.2", "--step", "0.05"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        serde_json::from_str::<Value>(&out).is_err(),
        "table is JSON"
    );
    let first = out.lines().next().expect("output");
    assert!(
        first.contains("cubic") && first.contains("staggered"),
        "{first}"
    );
    let v = scan_json(&["--from", "0.3", "--to", "1.2", "--step", "0.05"]);
    let bs = check_shape(&v);
    // One row per sample, led by its b/Δx.
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .and_then(|w| w.parse::<f64>().ok())
                .is_some()
        })
        .collect();
    assert_eq!(rows.len(), bs.len(), "{out}");
    for (row, b) in rows.iter().zip(&bs) {
        let lead: f64 = row.split_whitespace().next().unwrap().parse().unwrap();
        assert!((lead - b).abs() < 1e-4, "{row} vs {b}");
        assert_eq!(row.split_whitespace().count(), 7, "{row}");
    }
    assert!(out.contains("roots"), "{out}");
}

#[test]
fn csv_has_a_header_and_one_line_per_sample() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scan.csv");
    let p = path.to_str().unwrap();
    let args = ["--from", "0.4", "--to", "1.0", "--step", "0.02", "--csv", p];
    let v = scan_json(&args);
    let bs = check_shape(&v);
    let text = std::fs::read_to_string(&path).expect("csv written");
    let mut lines = text.lines();
    let header = lines.next().expect("header");
    let cols: Vec<&str> = header.split(',').collect();
    assert_eq!(cols[0], "b_over_dx");
    assert!(cols.iter().all(|c| c.parse::<f64>().is_err()), "{header}");
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), bs.len());
    for (line, b) in body.iter().zip(&bs) {
        let fields: Vec<f64> = line
            .split(',')
            .map(|f| f.parse().unwrap_or_else(|_| panic!("bad field in {line}")))
            .collect();
        assert_eq!(fields.len(), cols.len(), "{line}");
        assert!(same(fields[0], *b), "{line} vs {b}");
    }
    // No temporary files left beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1);
    // With the table too.
    std::fs::remove_file(&path).unwrap();
    let o = run(&[
        "scan", "--from", "0.4", "--to", "1.0", "--step", "0.02", "--csv", p,
    ]);
    assert!(o.status.success());
    let again = std::fs::read_to_string(&path).unwrap();
    assert_eq!(again, text);
}

/// Runs `scan args`, expects exit code 2, empty stdout and one `error: ...` line on
/// stderr that names every string in `names`.
fn assert_rejected(args: &[&str], names: &[&str]) {
    let mut all = vec!["scan"];
    all.extend_from_slice(args);
    let o = run(&all);
    let err = stderr(&o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{all:?}: status {:?}, stderr {err}",
        o.status
    );
    assert!(!err.contains("panicked"), "{all:?}: {err}");
    let lines: Vec<&str> = err.trim_end().lines().collect();
    assert_eq!(lines.len(), 1, "{all:?}: not one line:\n{err}");
    assert!(lines[0].starts_with("error: "), "{all:?}: {err}");
    for n in names {
        assert!(
            lines[0].contains(n),
            "{all:?}: `{}` does not name {n}",
            lines[0]
        );
    }
    assert!(stdout(&o).is_empty(), "{all:?}: stdout {}", stdout(&o));
}

#[test]
fn bad_flags_exit_2_with_a_one_line_error_naming_the_flag() {
    let cases: &[(&[&str], &[&str])] = &[
        (&["--step", "0"], &["--step"]),
        (&["--from", "2", "--to", "1"], &["--from", "--to"]),
        (&["--from", "0"], &["--from"]),
        (&["--to", "0"], &["--to"]),
        (&["--kernel", "foo"], &["--kernel", "foo"]),
        (&["--layout", "foo"], &["--layout", "foo"]),
        (&["--dim", "4"], &["--dim"]),
        (
            &["--dim", "3", "--layout", "collocated"],
            &["--layout", "collocated"],
        ),
        (&["--dim", "0"], &["--dim"]),
        (&["--dim", "1", "--layout", "yee"], &["--layout", "yee"]),
        (&["--dim", "2", "--layout", "staggered"], &["--layout"]),
        (&["--tol", "0"], &["--tol"]),
        (&["--step", "nan"], &["--step"]),
        (&["--from", "inf"], &["--from"]),
        (&["--kernel", "gaussian", "--sigma", "0"], &["sigma"]),
    ];
    for (args, names) in cases {
        assert_rejected(args, names);
    }
}

#[test]
fn negative_values_are_rejected_by_validation_not_by_the_parser() {
    // `--step -1` must reach the range check (one line naming --step), not be taken
    // for an unknown flag `-1` by the argument parser (multi-line usage error).
    assert_rejected(&["--step", "-1"], &["--step"]);
    assert_rejected(&["--step=-1"], &["--step"]);
    assert_rejected(&["--tol", "-1e-3"], &["--tol"]);
    assert_rejected(&["--from", "-0.5"], &["--from"]);
}

#[test]
fn unwritable_csv_path_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing-dir").join("scan.csv");
    let p = path.to_str().unwrap();
    let o = run(&[
        "scan", "--from", "0.5", "--to", "0.6", "--step", "0.1", "--csv", p,
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(!err.contains("panicked"));
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: ") && err.contains("scan.csv"),
        "{err}"
    );
}
