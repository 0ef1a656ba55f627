//! The memory limit of this process and the check of an estimate against it.
//!
//! The limit is the smallest of: the override set by `--max-memory` (see
//! [`set_memory_limit`]) or the environment variable `SPH_OP_MAX_MEMORY`, the memory
//! the machine has available (`MemAvailable` of `/proc/meminfo`), and the address-space
//! limit of the process (`RLIMIT_AS`). A command estimates the bytes it will allocate
//! before allocating them and refuses with one line when the estimate is above the
//! limit.

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicU64, Ordering};

/// Override of the limit in bytes (0: none).
static OVERRIDE: AtomicU64 = AtomicU64::new(0);

/// Where the limit comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemoryLimit {
    /// Bytes.
    pub bytes: u64,
    /// What set it, e.g. `MemAvailable of /proc/meminfo`.
    pub source: &'static str,
}

/// Sets the limit for this process (the `--max-memory` flag).
pub fn set_memory_limit(bytes: u64) {
    OVERRIDE.store(bytes, Ordering::Relaxed);
}

/// Parses `2G`, `512M`, `1.5e9`, `64K` (powers of 1024 for the suffixes).
pub fn parse_bytes(text: &str, flag: &str) -> Result<u64> {
    let t = text.trim();
    let (num, mult) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let m = match c.to_ascii_uppercase() {
                'K' => 1024.0,
                'M' => 1024.0 * 1024.0,
                'G' => 1024.0 * 1024.0 * 1024.0,
                'T' => 1024.0 * 1024.0 * 1024.0 * 1024.0,
                'B' => 1.0,
                _ => {
                    return Err(Error::arg(
                        flag,
                        format!("`{t}`: unknown unit (expected a byte count or K, M, G, T)"),
                    ))
                }
            };
            (&t[..i], m)
        }
        _ => (t, 1.0),
    };
    let v: f64 = num.trim().parse().map_err(|_| {
        Error::arg(
            flag,
            format!("`{t}` is not a byte count such as 2G or 512M"),
        )
    })?;
    let bytes = v * mult;
    if !(1.0..1.0e18).contains(&bytes) {
        return Err(Error::arg(
            flag,
            format!("`{t}` must be a positive size below 1e18 bytes"),
        ));
    }
    Ok(bytes as u64)
}

fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb.saturating_mul(1024))
}

#[cfg(unix)]
fn address_space_limit() -> Option<u64> {
    let mut r = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes into the struct we own; no other memory is touched.
    let ok = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut r) } == 0;
    if ok && r.rlim_cur != libc::RLIM_INFINITY {
        // Code, stacks and thread arenas take part of the address space.
        #[allow(clippy::unnecessary_cast)]
        let cur = r.rlim_cur as u64;
        Some(cur.saturating_sub(256 << 20) / 10 * 8)
    } else {
        None
    }
}

#[cfg(not(unix))]
fn address_space_limit() -> Option<u64> {
    None
}

/// The memory this process may use (see the module documentation).
pub fn memory_limit() -> MemoryLimit {
    let mut best: Option<MemoryLimit> = None;
    let mut consider = |bytes: Option<u64>, source: &'static str| {
        if let Some(b) = bytes {
            let smaller = match &best {
                Some(l) => b < l.bytes,
                None => true,
            };
            if smaller {
                best = Some(MemoryLimit { bytes: b, source });
            }
        }
    };
    let o = OVERRIDE.load(Ordering::Relaxed);
    consider((o > 0).then_some(o), "--max-memory");
    let env = std::env::var("SPH_OP_MAX_MEMORY")
        .ok()
        .and_then(|t| parse_bytes(&t, "SPH_OP_MAX_MEMORY").ok());
    consider(env, "SPH_OP_MAX_MEMORY");
    consider(mem_available(), "MemAvailable of /proc/meminfo");
    consider(address_space_limit(), "the address-space limit (ulimit -v)");
    best.unwrap_or(MemoryLimit {
        bytes: u64::MAX,
        source: "no known limit",
    })
}

/// `1.23 GB` style.
pub fn format_bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.2} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.0} kB", (b / 1e3).max(1.0))
    }
}

/// Refuses when `estimate` bytes exceed the memory limit. `what` says what is estimated
/// (`"the operators of this scene (1.2e7 particles, 9.6e7 nonzeros)"`), `key` names the
/// scene key or flag to change.
pub fn check_budget(estimate: f64, what: &str, key: &str, scene_key: bool) -> Result<()> {
    let limit = memory_limit();
    if estimate.is_finite() && estimate <= limit.bytes as f64 {
        return Ok(());
    }
    let shown = if estimate.is_finite() {
        format_bytes(estimate)
    } else {
        "more than any machine has".to_string()
    };
    let reason = format!(
        "{what} need about {shown}, above the memory limit of {} ({}); change {key} \
         or raise the limit with --max-memory",
        format_bytes(limit.bytes as f64),
        limit.source
    );
    Err(if scene_key {
        Error::scene(key, reason)
    } else {
        Error::arg(key, reason)
    })
}
