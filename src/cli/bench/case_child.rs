//! One benchmark case in a child process: step throughput, the triads on the same
//! working set, and scipy on the same operators.

use super::BenchArgs;
use sph_op::io::write_scipy_csr_npz;
use sph_op::perf::{run_case, standard_cases, triad_bandwidth, CaseResult};
use sph_op::{Error, Result};
use std::process::Command;

pub(super) fn child(a: &BenchArgs, name: &str) -> Result<()> {
    let cases = standard_cases(a.quick)?;
    let case = cases
        .iter()
        .find(|c| c.name == name)
        .ok_or_else(|| Error::arg("--case", format!("unknown case `{name}`")))?;
    let r: CaseResult = run_case(case, a.seconds, a.repeats)?;
    let t2 = triad_bandwidth(2, r.bytes_per_step as usize, a.repeats.max(5));
    let t1 = triad_bandwidth(1, r.bytes_per_step as usize, a.repeats.max(5));
    let plain = case.is_csr();
    let scipy = if !a.no_python && plain && case.width == "nearest" && case.cells.len() == 2 {
        scipy_run(case, &r).unwrap_or_else(|e| serde_json::json!({"skipped": e}))
    } else {
        serde_json::Value::Null
    };
    let v = serde_json::json!({
        "result": r,
        "triad_1thread_gb_s": t1.gb_per_s,
        "triad_2thread_gb_s": t2.gb_per_s,
        "ratio_to_triad": r.throughput.gb_per_s / t2.gb_per_s,
        "scipy": scipy,
    });
    println!("{v}");
    Ok(())
}

/// Exports the case's operators and times scipy on them with bench/scipy_step.py.
fn scipy_run(
    case: &sph_op::perf::Case,
    r: &CaseResult,
) -> std::result::Result<serde_json::Value, String> {
    let script = crate::cli::bench_scripts::script_path("scipy_step.py")
        .ok_or("bench/scipy_step.py not found (set SPH_OP_BENCH_DIR to the folder holding it)")?;
    let dir = std::env::temp_dir().join(format!("sph-op-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    // Rebuild the operators (the timed ones were consumed by the stepper).
    let arr = sph_op::particles::Arrangement::lattice(
        sph_op::particles::Layout::Yee,
        case.polarization,
        &case.cells,
        1.0,
        &[0.0, 0.0],
    )
    .map_err(|e| e.to_string())?;
    let (mut ops, _) = sph_op::maxwell::assemble_curl(
        &arr,
        case.kernel.kernel().as_ref(),
        case.b_over_dx,
        sph_op::maxwell::Medium::vacuum(),
        0.0,
    );
    ops.set_dt(0.9 * sph_op::perf::safe_dt(&ops));
    write_scipy_csr_npz(&dir.join("C_EH.npz"), &ops.c_eh).map_err(|e| e.to_string())?;
    write_scipy_csr_npz(&dir.join("C_HE.npz"), &ops.c_he).map_err(|e| e.to_string())?;
    let steps = r.throughput.steps.max(3).to_string();
    let out = Command::new("python3")
        .arg(&script)
        .arg(&dir)
        .args(["--steps", &steps, "--repeat", "5"])
        .output()
        .map_err(|e| e.to_string())?;
    let _ = std::fs::remove_dir_all(&dir);
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("bad scipy output: {e}"))?;
    let theirs = v["unknown_steps_per_s"].as_f64().unwrap_or(f64::NAN);
    Ok(serde_json::json!({
        "unknown_steps_per_s": theirs,
        "speedup": r.throughput.unknown_steps_per_s / theirs,
        "raw": v,
    }))
}
