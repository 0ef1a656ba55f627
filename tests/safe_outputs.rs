//! Outputs never destroy or mix data: only regular files are written, an input is
//! never overwritten, an output folder belongs to one run at a time and holds only
//! that run's files, `summary.json` says how the run ended, probes survive an
//! interruption, and exports appear as a whole or not at all.

#[path = "common/capped_run.rs"]
mod capped_run;

use capped_run::run_capped;
use serde_json::Value;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(60);

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenes")
        .join(name)
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sph-op"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary"))
        .expect("summary is JSON")
}

fn snapshots(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir.join("snapshots")) else {
        return Vec::new();
    };
    let mut v: Vec<String> = entries
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".npy"))
        .collect();
    v.sort();
    v
}

/// A 1-D pulse scene of `steps` steps with snapshots every `every` steps.
fn long_scene(dir: &Path, steps: u64, every: u64) -> PathBuf {
    let text = std::fs::read_to_string(scene("pulse_1d.toml"))
        .unwrap()
        .replace("steps = 40", &format!("steps = {steps}"))
        .replace("snapshot_every = 20", &format!("snapshot_every = {every}"));
    let p = dir.join("long.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn device_fifo_and_symlink_targets_are_refused_and_kept() {
    let work = tempfile::tempdir().unwrap();
    let fifo = work.path().join("fifo");
    let c = std::ffi::CString::new(s(&fifo)).unwrap();
    // SAFETY: mkfifo on a path we own.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let target = work.path().join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    let link = work.path().join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    for (args, flag) in [
        (vec!["scan", "--csv", "/dev/null"], "--csv"),
        (vec!["scan", "--csv", s(&fifo)], "--csv"),
        (vec!["scan", "--csv", s(&link)], "--csv"),
        (
            vec!["build", s(&scene("pulse_1d.toml")), "-o", "/dev/null"],
            "--output",
        ),
        (
            vec!["build", s(&scene("pulse_1d.toml")), "-o", s(&link)],
            "--output",
        ),
    ] {
        let r = run_capped(&args, work.path(), &[], LIMIT);
        let line = r.expect_one_line_error(&args.join(" "));
        assert!(line.contains(flag), "{line}");
    }
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
}

#[test]
fn build_never_overwrites_its_scene() {
    let work = tempfile::tempdir().unwrap();
    let x = work.path().join("x.toml");
    std::fs::copy(scene("pulse_1d.toml"), &x).unwrap();
    let before = std::fs::read(&x).unwrap();
    let r = run_capped(&["build", s(&x), "-o", s(&x)], work.path(), &[], LIMIT);
    let line = r.expect_one_line_error("build x -o x");
    assert!(line.contains("also an input"), "{line}");
    assert_eq!(std::fs::read(&x).unwrap(), before);
}

#[test]
fn rerun_with_fewer_steps_leaves_only_its_own_files() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("out");
    let sc = scene("pulse_1d.toml");
    let r = run_capped(
        &["step", s(&sc), "-q", "-o", s(&out)],
        work.path(),
        &[],
        LIMIT,
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert_eq!(snapshots(&out).len(), 4, "{:?}", snapshots(&out));
    // Leftovers of an interrupted write are cleaned too.
    std::fs::write(out.join("snapshots/.Ex_001600.npy.tmp123"), b"x").unwrap();
    std::fs::write(out.join(".probes.csv.tmp9"), b"x").unwrap();
    let r = run_capped(
        &["step", s(&sc), "-q", "--steps", "20", "-o", s(&out)],
        work.path(),
        &[],
        LIMIT,
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert_eq!(snapshots(&out), vec!["Ex_000020.npy", "Hy_000020.npy"]);
    assert!(!out.join(".probes.csv.tmp9").exists());
    let v = summary(&out);
    assert_eq!(v["status"], "completed");
    assert_eq!(v["steps"], 20);
    assert_eq!(v["snapshots"], 1);
    let rows = std::fs::read_to_string(out.join("probes.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 21, "header and 20 samples");
}

#[test]
fn summary_lists_only_files_written() {
    let work = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scene("pulse_1d.toml")).unwrap();
    let cut = text.find("[[probe]]").unwrap();
    let end = text.find("[output]").unwrap();
    let p = work.path().join("np.toml");
    std::fs::write(&p, format!("{}{}", &text[..cut], &text[end..])).unwrap();
    let out = work.path().join("o");
    let r = run_capped(&["step", s(&p), "-o", s(&out)], work.path(), &[], LIMIT);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(!r.stdout.contains("probes.csv"), "{}", r.stdout);
    assert!(!out.join("probes.csv").exists());
    let files = summary(&out)["files"].clone();
    assert!(!files.to_string().contains("probes.csv"), "{files}");
}

#[test]
fn a_second_run_on_the_same_folder_is_refused_and_sigint_keeps_probes() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("out");
    let sc = long_scene(work.path(), 100_000_000, 50);
    let a = bin()
        .args(["step", s(&sc), "-q", "-o", s(&out)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while snapshots(&out).len() < 4 {
        assert!(t0.elapsed() < LIMIT, "run A wrote no snapshots");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(!out.join("summary.json").exists(), "summary while running");
    let r = run_capped(
        &["step", s(&sc), "-q", "-o", s(&out)],
        work.path(),
        &[],
        LIMIT,
    );
    let line = r.expect_one_line_error("second run");
    assert!(line.contains("--out") && line.contains("in use"), "{line}");
    // SAFETY: signalling our own child.
    unsafe { libc::kill(a.id() as i32, libc::SIGINT) };
    let o = a.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.starts_with("error: interrupted"), "{err}");
    let v = summary(&out);
    assert_eq!(v["status"], "failed");
    assert!(v["reason"].as_str().unwrap().contains("interrupted"), "{v}");
    let rows = std::fs::read_to_string(out.join("probes.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows as u64 - 1, v["probe_rows"].as_u64().unwrap());
    // Four snapshot files (steps 50 and 100) were on disk before the signal.
    let last = v["last_good_step"].as_u64().unwrap();
    assert!(last >= 100, "{v}");
    assert_eq!(
        last,
        v["probe_rows"].as_u64().unwrap(),
        "one probe row per step"
    );
}

#[test]
fn sigkill_keeps_probes_up_to_the_last_snapshot() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("out");
    let sc = long_scene(work.path(), 100_000_000, 100);
    let mut a = bin()
        .args(["step", s(&sc), "-q", "-o", s(&out)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while snapshots(&out).len() < 6 {
        assert!(t0.elapsed() < LIMIT, "no snapshots");
        std::thread::sleep(Duration::from_millis(20));
    }
    a.kill().unwrap();
    a.wait().unwrap();
    assert!(!out.join("summary.json").exists());
    let text = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    assert!(text.lines().count() > 200, "probes up to the last flush");
}

#[test]
fn a_run_that_goes_non_finite_replaces_the_old_summary_with_a_failed_one() {
    let work = tempfile::tempdir().unwrap();
    let out = work.path().join("out");
    let sc = scene("pulse_1d.toml");
    let r = run_capped(
        &["step", s(&sc), "-q", "-o", s(&out)],
        work.path(),
        &[],
        LIMIT,
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert_eq!(summary(&out)["status"], "completed");
    let bad = work.path().join("bad.toml");
    let text = std::fs::read_to_string(&sc)
        .unwrap()
        .replace("steps = 40", "steps = 100000")
        .replace("courant = 0.9", "courant = 1.5");
    std::fs::write(&bad, text).unwrap();
    // Without the flag the scene is refused; with it, it runs (and blows up).
    let r = run_capped(
        &["step", s(&bad), "-q", "-o", s(&out)],
        work.path(),
        &[],
        LIMIT,
    );
    assert!(r
        .expect_one_line_error("courant 1.5")
        .contains("time.courant"));
    let r = run_capped(
        &["step", s(&bad), "-q", "--allow-unstable", "-o", s(&out)],
        work.path(),
        &[],
        LIMIT,
    );
    let line = r.expect_one_line_error("non-finite");
    assert!(line.contains("last good snapshot"), "{line}");
    let v = summary(&out);
    assert_eq!(v["status"], "failed", "{v}");
    let last = v["last_good_step"].as_u64().unwrap();
    assert!(last > 0 && last < 100_000, "{v}");
}

#[test]
fn a_scene_must_fit_the_operator_file_it_runs_on() {
    let work = tempfile::tempdir().unwrap();
    let ops = work.path().join("small.sphop");
    let small = scene("pulse_1d.toml");
    let r = run_capped(
        &["build", s(&small), "-o", s(&ops)],
        work.path(),
        &[],
        LIMIT,
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let big = work.path().join("big.toml");
    let text = std::fs::read_to_string(&small)
        .unwrap()
        .replace("size = [12.0]", "size = [1000.0]")
        .replace("position = [6.0]", "position = [900.0]");
    std::fs::write(&big, text).unwrap();
    let r = run_capped(
        &[
            "step",
            "--ops",
            s(&ops),
            s(&big),
            "-q",
            "-o",
            s(&work.path().join("o")),
        ],
        work.path(),
        &[],
        LIMIT,
    );
    let line = r.expect_one_line_error("big scene on small file");
    assert!(line.contains("domain.size"), "{line}");
    // The matching scene runs.
    let r = run_capped(
        &[
            "step",
            "--ops",
            s(&ops),
            s(&small),
            "-q",
            "-o",
            s(&work.path().join("o")),
        ],
        work.path(),
        &[],
        LIMIT,
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
}

#[test]
fn exports_appear_whole_or_not_at_all() {
    let work = tempfile::tempdir().unwrap();
    let ops = work.path().join("m.sphop");
    let r = run_capped(
        &["build", s(&scene("line_current_tmz.toml")), "-o", s(&ops)],
        work.path(),
        &[],
        LIMIT,
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let dir = work.path().join("export");
    // A "full disk": writes beyond 64 kB fail with EFBIG (SIGXFSZ ignored).
    let o = {
        use std::os::unix::process::CommandExt;
        let mut c = bin();
        c.args(["export", s(&ops), "--format", "npz", "-o", s(&dir)]);
        // SAFETY: setrlimit and signal are async-signal-safe.
        unsafe {
            c.pre_exec(|| {
                libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
                let r = libc::rlimit {
                    rlim_cur: 64 << 10,
                    rlim_max: 64 << 10,
                };
                libc::setrlimit(libc::RLIMIT_FSIZE, &r);
                Ok(())
            });
        }
        c.output().unwrap()
    };
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!dir.exists(), "a partial export was left");
    let stray: Vec<_> = std::fs::read_dir(work.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
    // A complete export, then a second one replacing it.
    for _ in 0..2 {
        let r = run_capped(
            &["export", s(&ops), "--format", "npz", "-o", s(&dir)],
            work.path(),
            &[],
            LIMIT,
        );
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        assert!(dir.join("meta.json").exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 8);
    }
    // A folder that is not an export is not replaced.
    let other = work.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let r = run_capped(
        &["export", s(&ops), "--format", "npz", "-o", s(&other)],
        work.path(),
        &[],
        LIMIT,
    );
    let line = r.expect_one_line_error("export onto a foreign folder");
    assert!(
        line.contains("neither empty nor an earlier export"),
        "{line}"
    );
    assert_eq!(
        std::fs::read_to_string(other.join("notes.txt")).unwrap(),
        "mine"
    );
}
