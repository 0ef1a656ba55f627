//! The operator-file benchmark: one child process writes a file of about `--io-bytes`,
//! another loads it from the page cache, so that the loader's peak memory is its own.

use super::BenchArgs;
use sph_op::{Error, Result};
use std::path::Path;
use std::process::Command;

/// Writes an operator file of about `--io-bytes` in one child process and loads it in
/// another (from the page cache), so that the loader's peak memory is its own.
pub(super) fn io_benchmark(a: &BenchArgs, exe: &Path) -> Result<serde_json::Value> {
    let bytes = if a.quick {
        a.io_bytes.min(1e8) as u64
    } else {
        a.io_bytes as u64
    };
    let file = std::env::temp_dir().join(format!("sph-op-bench-io-{}.sphop", std::process::id()));
    let run = |case: &str| -> Result<serde_json::Value> {
        let out = Command::new(exe)
            .args([
                "bench",
                "--case",
                case,
                "--io-bytes",
                &bytes.to_string(),
                "--io-file",
            ])
            .arg(&file)
            .args(["--repeats", &a.repeats.to_string()])
            .output()
            .map_err(|e| Error::io(exe, e))?;
        if !out.status.success() {
            return Err(Error::arg(
                "bench",
                format!(
                    "{case} failed: {}",
                    String::from_utf8_lossy(&out.stderr).trim()
                ),
            ));
        }
        serde_json::from_slice(&out.stdout)
            .map_err(|e| Error::arg("bench", format!("{case}: bad output: {e}")))
    };
    let w = run("io-write");
    let r = w.as_ref().ok().map(|_| run("io-read"));
    let _ = std::fs::remove_file(&file);
    let w = w?;
    let r = r.expect("read after write")?;
    Ok(serde_json::json!({"write": w, "read": r}))
}

/// A TMz Yee model with the wide kernel, sized to about `bytes` in the file.
fn io_model(bytes: u64) -> Result<sph_op::simulation::Model> {
    use sph_op::kernel::KernelKind;
    use sph_op::maxwell::{assemble_curl, Medium};
    use sph_op::particles::{Arrangement, Layout, Polarization};
    // ≈ 16 nonzeros × 12 B + 40 B of particles per unknown, 3 unknowns per cell.
    let n = ((bytes as f64 / (3.0 * 232.0)).sqrt() as usize).max(10);
    let arr = Arrangement::lattice(Layout::Yee, Polarization::TMz, &[n, n], 1.0, &[0.0, 0.0])?;
    let kernel = KernelKind::Cubic;
    let medium = Medium::vacuum();
    let t0 = std::time::Instant::now();
    let (mut ops, report) = assemble_curl(&arr, kernel.kernel().as_ref(), 0.902892, medium, 0.0);
    let dt_max = sph_op::perf::safe_dt(&ops);
    ops.set_dt(0.9 * dt_max);
    Ok(sph_op::simulation::Model {
        arrangement: arr,
        kernel,
        b_over_dx: 0.902892,
        medium,
        operators: ops,
        report: Some(report),
        stability: sph_op::stepper::StabilityEstimate {
            dt_max,
            lambda_max: f64::NAN,
            iterations: 0,
            method: "bound",
            skew_defect: f64::NAN,
            seconds: 0.0,
        },
        global_correction: None,
        walls: None,
        build_seconds: t0.elapsed().as_secs_f64(),
        materials: None,
    })
}

pub(super) fn io_write_child(a: &BenchArgs) -> Result<()> {
    let file = a
        .io_file
        .clone()
        .ok_or_else(|| Error::arg("--io-file", "missing"))?;
    let model = io_model(a.io_bytes as u64)?;
    let mut times = Vec::new();
    let mut size = 0;
    for _ in 0..a.repeats.clamp(1, 3) {
        let t0 = std::time::Instant::now();
        size = sph_op::store::write_operator_file(&file, &model, "")?;
        times.push(t0.elapsed().as_secs_f64());
    }
    let t = sph_op::perf::median(&mut times);
    println!(
        "{}",
        serde_json::json!({"bytes": size, "median_s": t, "gb_per_s": size as f64 / t / 1e9, "includes_fsync": true})
    );
    Ok(())
}

pub(super) fn io_read_child(a: &BenchArgs) -> Result<()> {
    let file = a
        .io_file
        .clone()
        .ok_or_else(|| Error::arg("--io-file", "missing"))?;
    let base = sph_op::perf::peak_rss_bytes().unwrap_or(0);
    let mut times = Vec::new();
    let mut size = 0;
    for _ in 0..a.repeats.clamp(1, 5) {
        let t0 = std::time::Instant::now();
        let loaded = sph_op::store::read_operator_file(&file)?;
        times.push(t0.elapsed().as_secs_f64());
        size = loaded.bytes;
        drop(loaded);
    }
    let peak = sph_op::perf::peak_rss_bytes().unwrap_or(0);
    let t = sph_op::perf::median(&mut times);
    println!(
        "{}",
        serde_json::json!({
            "bytes": size, "median_s": t, "gb_per_s": size as f64 / t / 1e9,
            "peak_rss": peak, "peak_rss_before": base,
            "peak_over_file": (peak - base) as f64 / size as f64,
        })
    );
    Ok(())
}
