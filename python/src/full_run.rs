//! A full library run ([`Simulation::run`], what `sph-op step` does) on a worker
//! thread, while the calling thread keeps taking Python's signals: Ctrl-C asks the
//! run to stop at its next step boundary ([`request_interrupt`]) and re-raises
//! `KeyboardInterrupt` once the run has written its failed summary.

use crate::errors::to_py;
use pyo3::prelude::*;
use sph_op::simulation::{clear_interrupt, request_interrupt, RunOptions, RunSummary, Simulation};
use std::time::Duration;

/// How often the waiting thread checks Python's signals.
const POLL: Duration = Duration::from_millis(20);

/// Runs `sim` with `opts`; the library error of a failed run becomes `SphOpError`.
pub fn run_interruptible(
    py: Python<'_>,
    sim: &mut Simulation,
    opts: &RunOptions,
) -> PyResult<RunSummary> {
    clear_interrupt();
    let (result, interrupt) = std::thread::scope(|s| {
        let worker = s.spawn(|| sim.run(opts));
        let mut interrupt = None;
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(POLL));
            if interrupt.is_none() {
                if let Err(e) = py.check_signals() {
                    request_interrupt();
                    interrupt = Some(e);
                }
            }
        }
        let result = match worker.join() {
            Ok(r) => r,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        (result, interrupt)
    });
    clear_interrupt();
    if let Some(e) = interrupt {
        return Err(e);
    }
    result.map_err(to_py)
}
