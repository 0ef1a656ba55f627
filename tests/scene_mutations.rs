//! Mutated valid scenes (keys dropped, values replaced by extreme numbers, types
//! swapped) run through `sph-op step` under an address-space limit and a wall-clock
//! bound: each ends in exit code 2 with one `error:` line, or in a completed run —
//! never a signal, never a panic, never a timeout.

#[path = "common/capped_run.rs"]
mod capped_run;

use capped_run::run_capped;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// Wall-clock bound of one mutated run.
const CASE_LIMIT: Duration = Duration::from_secs(20);

/// Mutations run (at 2 cores and release mode this takes well under a minute).
const CASES: u32 = 300;

/// Small valid scenes; every line `key = value` is a mutation site.
const BASES: [&str; 2] = [
    r#"name = "m1"
[domain]
polarization = "1d"
size = [2.0]
dx = 0.05
jitter = 0.0
[kernel]
name = "cubic"
b = "auto"
[time]
steps = 12
courant = 0.9
[[source]]
component = "Ex"
type = "hard"
position = [1.0]
profile = { kind = "gaussian", width = 1e-9 }
[[probe]]
component = "Ex"
position = [0.5]
[output]
snapshot_every = 4
[reference]
kind = "hard_source_1d"
min_radius = 0.0
"#,
    r#"name = "m2"
[domain]
polarization = "tmz"
layout = "yee"
size = [1.0, 1.0]
dx = 0.05
[kernel]
name = "gaussian"
sigma = 4.0
b = 0.92
[medium]
eps_r = 1.0
mu_r = 1.0
[time]
steps = 8
courant = 0.5
[[source]]
component = "Ez"
type = "current"
position = [0.5, 0.5]
profile = { kind = "ricker", frequency = 3.0e8 }
[[probe]]
component = "Ez"
position = [0.7, 0.5]
[reference]
kind = "line_current"
min_radius = 0.1
max_radius = 0.4
"#,
];

/// Replacement values: extreme numbers and swapped types.
const VALUES: [&str; 22] = [
    "0",
    "-1",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "0.0",
    "1e9",
    "3",
    "18446744073709551615",
    "-9223372036854775808",
    "\"\"",
    "\"banana\"",
    "\"auto\"",
    "true",
    "[]",
    "[1e300, 1e300]",
    "[nan]",
    "{}",
    "\"../../x\"",
];

#[derive(Debug, Clone)]
enum Mutation {
    Drop(usize),
    Replace(usize, usize),
    DuplicateLine(usize),
}

fn mutate(base: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = base.lines().collect();
    let sites: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains(" = "))
        .collect();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    match *m {
        Mutation::Drop(k) => {
            out.remove(sites[k % sites.len()]);
        }
        Mutation::Replace(k, v) => {
            let i = sites[k % sites.len()];
            let key = lines[i].split(" = ").next().unwrap();
            out[i] = format!("{key} = {}", VALUES[v % VALUES.len()]);
        }
        Mutation::DuplicateLine(k) => {
            let i = sites[k % sites.len()];
            out.insert(i, lines[i].to_string());
        }
    }
    out.join("\n") + "\n"
}

fn mutation() -> impl Strategy<Value = (usize, Vec<Mutation>)> {
    let one = prop_oneof![
        (0usize..64).prop_map(Mutation::Drop),
        (0usize..64, 0usize..64).prop_map(|(k, v)| Mutation::Replace(k, v)),
        (0usize..64).prop_map(Mutation::DuplicateLine),
    ];
    (0usize..BASES.len(), proptest::collection::vec(one, 1..3))
}

#[test]
fn mutated_scenes_never_abort_panic_or_hang() {
    let work = tempfile::tempdir().expect("tempdir");
    let scene = work.path().join("scene.toml");
    let out = work.path().join("out");
    let runs = AtomicUsize::new(0);
    let (refused, completed) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let mut runner = TestRunner::new(Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&mutation(), |(b, ms)| {
            let mut text = BASES[b].to_string();
            for m in &ms {
                text = mutate(&text, m);
            }
            std::fs::write(&scene, &text).expect("write scene");
            let r = run_capped(
                &[
                    "step",
                    scene.to_str().unwrap(),
                    "--json",
                    "--no-plots",
                    "-o",
                    out.to_str().unwrap(),
                ],
                work.path(),
                // A small budget, so that a mutation that grows the scene is refused
                // by the estimate rather than run for minutes.
                &[("SPH_OP_MAX_MEMORY", "256M")],
                CASE_LIMIT,
            );
            runs.fetch_add(1, Ordering::Relaxed);
            let what = format!("{ms:?}\n{text}");
            prop_assert!(!r.timed_out, "timeout: {what}");
            prop_assert!(
                r.signal.is_none(),
                "signal {:?}: {what}\n{}",
                r.signal,
                r.stderr
            );
            prop_assert!(
                !r.stderr.contains("panicked"),
                "panic: {what}\n{}",
                r.stderr
            );
            match r.code {
                Some(0) => {
                    let v: serde_json::Value = serde_json::from_str(r.stdout.trim())
                        .map_err(|e| TestCaseError::fail(format!("{e}: {what}")))?;
                    prop_assert_eq!(v["status"].as_str(), Some("completed"), "{}", what);
                    let summary = std::fs::read_to_string(out.join("summary.json"))
                        .map_err(|e| TestCaseError::fail(format!("{e}: {what}")))?;
                    prop_assert!(summary.contains("\"completed\""), "{}", what);
                    completed.fetch_add(1, Ordering::Relaxed);
                }
                Some(2) => {
                    let lines: Vec<&str> = r.stderr.lines().collect();
                    prop_assert_eq!(lines.len(), 1, "{}\n{}", what, r.stderr);
                    prop_assert!(lines[0].starts_with("error: "), "{}", what);
                    refused.fetch_add(1, Ordering::Relaxed);
                }
                other => prop_assert!(false, "exit {other:?}: {what}\n{}", r.stderr),
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    println!(
        "{} mutations: {} refused with one error line, {} completed, none aborted",
        runs.load(Ordering::Relaxed),
        refused.load(Ordering::Relaxed),
        completed.load(Ordering::Relaxed)
    );
}
