//! SIGINT and SIGTERM end a run at the next step boundary, so that its probes are
//! flushed and its summary says where it stopped (see [`install_interrupt_handler`]).

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_signal(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::Relaxed);
}

/// Makes SIGINT and SIGTERM set a flag that the run loop checks between steps (the
/// command-line tool calls this; a library user keeps the default handlers unless it
/// calls it too).
pub fn install_interrupt_handler() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        let h = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, h);
        libc::signal(libc::SIGTERM, h);
    }
}

/// Whether a SIGINT or SIGTERM arrived since the handler was installed.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// Sets the flag as a signal would: the run loop stops at the next step boundary (for
/// an embedding that receives interrupts its own way, e.g. Python's
/// `KeyboardInterrupt`, and must not replace the process's signal handlers).
pub fn request_interrupt() {
    INTERRUPTED.store(true, Ordering::Relaxed);
}

/// Clears the flag, so that a later run in the same process starts uninterrupted.
pub fn clear_interrupt() {
    INTERRUPTED.store(false, Ordering::Relaxed);
}
