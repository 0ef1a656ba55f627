//! Measurements behind `sph-op bench`: memory bandwidth, step throughput under a
//! stated traffic model, peak memory.

mod cases;
mod lattice_stepper;
mod memory;
mod throughput;
mod triad;

pub use cases::{run_case, safe_dt, standard_cases, Case, CaseResult};
pub use lattice_stepper::streamed_lattice_stepper;
pub use memory::{peak_rss_bytes, reset_peak_rss};
pub use throughput::{
    median, step_throughput, traffic_bytes_of, traffic_bytes_per_step, Throughput,
};
pub use triad::{triad_bandwidth, TriadResult};
