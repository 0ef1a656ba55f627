//! STREAM-style triad `a_i = b_i + s·c_i` on rayon threads.

use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Bandwidth of the triad.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TriadResult {
    /// Threads used.
    pub threads: usize,
    /// Bytes of the three arrays.
    pub working_set_bytes: usize,
    /// Median bandwidth, counting 24 bytes per element (STREAM's convention).
    pub gb_per_s: f64,
}

/// Median triad bandwidth over `repeats` passes on arrays totalling about
/// `working_set_bytes`, on a pool of `threads` threads.
pub fn triad_bandwidth(threads: usize, working_set_bytes: usize, repeats: usize) -> TriadResult {
    let n = (working_set_bytes / 24).max(1024);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let (a, b, c) = pool.install(|| {
        let a: Vec<f64> = (0..n).into_par_iter().map(|_| 0.0).collect();
        let b: Vec<f64> = (0..n).into_par_iter().map(|i| i as f64).collect();
        let c: Vec<f64> = (0..n).into_par_iter().map(|i| 1.0 - i as f64).collect();
        (a, b, c)
    });
    let mut a = a;
    let chunk = (n / (threads * 8)).max(4096);
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let t0 = Instant::now();
        pool.install(|| {
            a.par_chunks_mut(chunk)
                .zip(b.par_chunks(chunk))
                .zip(c.par_chunks(chunk))
                .for_each(|((a, b), c)| {
                    for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                        *a = b + 3.0 * c;
                    }
                })
        });
        times.push(t0.elapsed().as_secs_f64());
    }
    std::hint::black_box(&a);
    let t = super::median(&mut times);
    TriadResult {
        threads,
        working_set_bytes: 24 * n,
        gb_per_s: 24.0 * n as f64 / t / 1e9,
    }
}
