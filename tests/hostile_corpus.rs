//! The hostile corpus: every scene in `tests/data/bad_scenes/` and every command line in
//! `tests/data/bad_scenes/cli.txt` ends in exit code 2 with one `error:` line that
//! contains each `# expect:` text of the case — under an address-space limit (an abort
//! would show as a signal) and a wall-clock bound per case.

#[path = "common/capped_run.rs"]
mod capped_run;

use capped_run::run_capped;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Wall-clock bound of one case.
const CASE_LIMIT: Duration = Duration::from_secs(30);

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_scenes")
}

/// The `# expect: TEXT` lines at the top of a case.
fn expectations(text: &str) -> Vec<String> {
    text.lines()
        .map_while(|l| l.strip_prefix("# expect: "))
        .map(str::to_string)
        .collect()
}

#[test]
fn every_bad_scene_is_one_line_error_naming_its_key() {
    let dir = corpus();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("corpus folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 77, "corpus has only {} scenes", files.len());
    let work = tempfile::tempdir().expect("tempdir");
    for f in &files {
        let text = std::fs::read_to_string(f).expect("case");
        let expect = expectations(&text);
        assert!(!expect.is_empty(), "{}: no `# expect:` line", f.display());
        let out = work.path().join("out");
        let r = run_capped(
            &[
                "step",
                f.to_str().unwrap(),
                "--json",
                "-o",
                out.to_str().unwrap(),
            ],
            work.path(),
            &[],
            CASE_LIMIT,
        );
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let line = r.expect_one_line_error(&name);
        for e in &expect {
            assert!(line.contains(e.as_str()), "{name}: `{line}` lacks `{e}`");
        }
        println!("{name}: {line} ({:.2} s)", r.seconds);
    }
    println!("{} hostile scenes, none aborted", files.len());
}

#[test]
fn every_bad_command_line_is_one_line_error_naming_its_flag() {
    let list = std::fs::read_to_string(corpus().join("cli.txt")).expect("cli.txt");
    let work = tempfile::tempdir().expect("tempdir");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let mut n = 0;
    for line in list
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
    {
        let (expect, args) = line.split_once('|').expect("EXPECT | ARGS");
        let args: Vec<String> = args
            .split_whitespace()
            .map(|a| {
                a.replace("{data}", data.to_str().unwrap())
                    .replace("{work}", work.path().to_str().unwrap())
            })
            .collect();
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let r = run_capped(&argv, work.path(), &[], CASE_LIMIT);
        let got = r.expect_one_line_error(line);
        for e in expect.split(";;").map(str::trim) {
            assert!(got.contains(e), "`{line}`: `{got}` lacks `{e}`");
        }
        println!("{}: {got} ({:.2} s)", args.join(" "), r.seconds);
        n += 1;
    }
    assert!(n >= 25, "only {n} command lines");
    println!("{n} hostile command lines, none aborted");
}
