//! Runs the `sph-op` binary under an address-space limit (`RLIMIT_AS`) and a wall-clock
//! bound, so that an allocation the memory estimate missed shows as a signal (an
//! abort) and a run that hangs shows as a timeout. Included with `#[path]`.
#![allow(dead_code)]

use std::io::Read;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Address space of each run (bytes).
pub const ADDRESS_SPACE: u64 = 3 << 30;

/// How a capped run ended.
#[derive(Debug)]
pub struct Capped {
    /// Exit code, if it exited.
    pub code: Option<i32>,
    /// Signal, if one ended it.
    pub signal: Option<i32>,
    /// Killed after the wall-clock bound.
    pub timed_out: bool,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
    /// Wall time (s).
    pub seconds: f64,
}

/// Runs `sph-op ARGS` in `cwd` with `envs`, at most `limit` long.
pub fn run_capped(args: &[&str], cwd: &Path, envs: &[(&str, &str)], limit: Duration) -> Capped {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sph-op"));
    cmd.args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (k, v) in envs {
        cmd.env(k, v);
    }
    // SAFETY: setrlimit is async-signal-safe and touches only the child's limits.
    unsafe {
        cmd.pre_exec(|| {
            let r = libc::rlimit {
                rlim_cur: ADDRESS_SPACE as libc::rlim_t,
                rlim_max: ADDRESS_SPACE as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &r) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let t0 = Instant::now();
    let mut child = cmd.spawn().expect("sph-op starts");
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let ro = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = out.read_to_end(&mut s);
        s
    });
    let re = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err.read_to_end(&mut s);
        s
    });
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if t0.elapsed() > limit {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("wait after kill");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let text = |v: Vec<u8>| String::from_utf8_lossy(&v).into_owned();
    Capped {
        code: status.code(),
        signal: if timed_out { None } else { status.signal() },
        timed_out,
        stdout: text(ro.join().expect("stdout reader")),
        stderr: text(re.join().expect("stderr reader")),
        seconds: t0.elapsed().as_secs_f64(),
    }
}

impl Capped {
    /// Panics unless the run ended with exit code 2 and exactly one `error:` line on
    /// stderr, no panic and no signal; returns that line.
    pub fn expect_one_line_error(&self, what: &str) -> String {
        assert!(
            !self.timed_out,
            "{what}: still running after {:.0} s",
            self.seconds
        );
        assert_eq!(
            self.signal, None,
            "{what}: killed by signal\n{}",
            self.stderr
        );
        assert!(
            !self.stderr.contains("panicked"),
            "{what}: panic\n{}",
            self.stderr
        );
        assert_eq!(self.code, Some(2), "{what}: exit code\n{}", self.stderr);
        let lines: Vec<&str> = self.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{what}: not one line:\n{}", self.stderr);
        assert!(lines[0].starts_with("error: "), "{what}: {}", lines[0]);
        lines[0].to_string()
    }
}
