//! MEEP as the peer on the nearest-neighbour TMz and 3-D cases: `bench/meep_tmz.py`
//! (`--dim 2` or `3`) on one process and on two MPI ranks (`mpirun -np 2`), against
//! the CSR and the stencil storage of sph-op measured in the same `sph-op bench` run.
//!
//! The bench installs nothing: without an interpreter that imports meep, or without
//! `mpirun`, the comparison says what is missing and how to get it.

use super::BenchArgs;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::process::Command;

/// How to get MEEP on Debian/Ubuntu.
const MEEP_HINT: &str = "no python interpreter imports meep: apt-get install python3-meep-mpi-default openmpi-bin (or pass --meep-python)";

/// The fields of one `bench/meep_tmz.py` line that the comparison uses (the whole
/// line is kept as `raw`).
#[derive(Debug, Clone, Deserialize)]
struct MeepLine {
    cell_steps_per_s: f64,
    cell_steps_per_s_best: f64,
    init_s: f64,
    #[serde(default)]
    peak_rss_bytes: Option<f64>,
    load_avg_1min: f64,
}

/// MEEP on `ranks` processes against sph-op on the same grid.
#[derive(Debug, Clone, Serialize)]
pub struct MeepRun {
    /// Dimension of the grid (2: TMz, 3: all six components).
    pub dim: usize,
    /// Cells per side.
    pub n: usize,
    /// MPI ranks (1: plain process, no mpirun).
    pub ranks: usize,
    /// MEEP cell-steps per second (median block).
    pub meep_cell_steps_per_s: f64,
    /// MEEP cell-steps per second (fastest block).
    pub meep_cell_steps_per_s_best: f64,
    /// MEEP's `init_sim` seconds (slowest rank).
    pub meep_init_s: f64,
    /// Sum over ranks of MEEP's peak resident memory (bytes).
    pub meep_peak_rss_bytes: Option<f64>,
    /// 1-minute load average when MEEP finished.
    pub load_avg_1min: f64,
    /// sph-op CSR cell-steps per second ((n+1)² Ez particles per step in 2-D; in 3-D
    /// the unknowns over 6, the particles of one component).
    pub csr_cell_steps_per_s: f64,
    /// sph-op stencil-storage cell-steps per second, when that case ran.
    pub stencil_cell_steps_per_s: Option<f64>,
    /// Peak resident memory of the sph-op stencil case's process (bytes), assembly
    /// included.
    pub stencil_peak_rss_bytes: Option<f64>,
    /// Peak resident memory of the sph-op stencil case while stepping (bytes): from
    /// the end of the build through the timed steps.
    pub stencil_stepping_peak_rss_bytes: Option<f64>,
    /// `csr / meep`.
    pub csr_ratio: f64,
    /// `stencil / meep`.
    pub stencil_ratio: Option<f64>,
    /// The script's JSON line.
    pub raw: serde_json::Value,
}

/// The outcome of the MEEP comparison.
#[derive(Debug, Clone, Serialize)]
pub struct MeepComparison {
    /// Interpreter that imports meep.
    pub python: Option<String>,
    /// Runs, one per grid and rank count.
    pub runs: Vec<MeepRun>,
    /// Why runs are missing (no MEEP, no mpirun, a failed run).
    pub skipped: Vec<String>,
}

fn meep_interpreter(a: &BenchArgs) -> Option<String> {
    let candidates: Vec<String> = match &a.meep_python {
        Some(p) => vec![p.clone()],
        None => vec!["python3".into(), "/usr/bin/python3".into()],
    };
    candidates.into_iter().find(|p| {
        Command::new(p)
            .args(["-c", "import meep"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    })
}

/// An sph-op case of the bench run: (dim, n, cells, storage, s/step, peak RSS of the
/// process and of its stepping phase).
struct OurCase {
    dim: usize,
    n: usize,
    cells: f64,
    storage: String,
    seconds_per_step: f64,
    peak_rss: Option<f64>,
    stepping_peak_rss: Option<f64>,
}

fn our_cases(results: &[serde_json::Value]) -> Vec<OurCase> {
    results
        .iter()
        .map(|v| &v["result"])
        .filter(|r| {
            let dim = r["case"]["cells"].as_array().map_or(0, |c| c.len());
            // The generator's order only: MEEP's grid has no particle order.
            let generated = r["case"]["order"].as_str().unwrap_or("generated") == "generated";
            r["case"]["width"] == "nearest" && generated && (dim == 2 || dim == 3)
        })
        .map(|r| {
            let dim = r["case"]["cells"].as_array().map_or(0, |c| c.len());
            let n = r["case"]["cells"][0].as_u64().unwrap_or(0) as usize;
            (r, dim, n)
        })
        .map(|(r, dim, n)| OurCase {
            dim,
            n,
            cells: if dim == 2 {
                ((n + 1) * (n + 1)) as f64
            } else {
                r["unknowns"].as_f64().unwrap_or(f64::NAN) / 6.0
            },
            storage: r["case"]["storage"].as_str().unwrap_or("?").to_string(),
            seconds_per_step: r["throughput"]["seconds_per_step"]
                .as_f64()
                .unwrap_or(f64::NAN),
            peak_rss: r["peak_rss"].as_f64(),
            stepping_peak_rss: r["stepping_peak_rss"].as_f64(),
        })
        .collect()
}

/// Runs the script on `ranks` processes; returns its JSON line.
fn run_script(
    py: &str,
    script: &Path,
    ranks: usize,
    dim: usize,
    n: usize,
    steps: usize,
    repeats: usize,
) -> Result<serde_json::Value, String> {
    let mut cmd = if ranks == 1 {
        Command::new(py)
    } else {
        let mut c = Command::new("mpirun");
        // SAFETY: geteuid has no preconditions.
        if unsafe { libc::geteuid() } == 0 {
            c.arg("--allow-run-as-root");
        }
        c.args(["-np", &ranks.to_string(), py]);
        c
    };
    cmd.arg(script).args([
        "--dim",
        &dim.to_string(),
        "--n",
        &n.to_string(),
        "--steps",
        &steps.to_string(),
        "--repeat",
        &repeats.to_string(),
    ]);
    let out = cmd.output().map_err(|e| match ranks {
        1 => format!("{py}: {e}"),
        _ => format!("mpirun: {e} (apt-get install openmpi-bin python3-meep-mpi-default)"),
    })?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with('{'))
        .ok_or_else(|| "no JSON line in the script's output".to_string())?;
    serde_json::from_str(line).map_err(|e| format!("bad MEEP output: {e}"))
}

/// MEEP on the same grids as the nearest-neighbour TMz and 3-D CSR cases, on 1 and 2
/// ranks.
pub(super) fn meep_runs(a: &BenchArgs, results: &[serde_json::Value]) -> MeepComparison {
    let script = crate::cli::bench_scripts::script_path("meep_tmz.py");
    let mut out = MeepComparison {
        python: meep_interpreter(a),
        runs: Vec::new(),
        skipped: Vec::new(),
    };
    let Some(py) = out.python.clone() else {
        out.skipped.push(MEEP_HINT.to_string());
        return out;
    };
    let Some(script) = script else {
        out.skipped.push(
            "bench/meep_tmz.py not found next to the executable or in the source tree (set SPH_OP_BENCH_DIR to the folder holding it)".into(),
        );
        return out;
    };
    let ours = our_cases(results);
    for csr in ours.iter().filter(|c| c.storage == "csr") {
        let stencil = ours
            .iter()
            .find(|c| c.dim == csr.dim && c.n == csr.n && c.storage == "stencil");
        let cells = csr.cells;
        let label = if csr.dim == 2 {
            format!("TMz {}²", csr.n)
        } else {
            format!("3-D {}³", csr.n)
        };
        // About 0.5 s per block at 300 M cell-steps/s, at least 10 steps.
        let steps = ((1.5e8 / cells) as usize).clamp(10, 1000);
        for ranks in [1, 2] {
            if !a.json {
                eprintln!("bench: MEEP {label} on {ranks} rank(s) ...");
            }
            match run_script(&py, &script, ranks, csr.dim, csr.n, steps, a.repeats) {
                Ok(raw) => {
                    let m: MeepLine = match serde_json::from_value(raw.clone()) {
                        Ok(m) => m,
                        Err(e) => {
                            out.skipped.push(format!("{label} {ranks} ranks: {e}"));
                            continue;
                        }
                    };
                    let ours_csr = cells / csr.seconds_per_step;
                    let ours_st = stencil.map(|s| cells / s.seconds_per_step);
                    out.runs.push(MeepRun {
                        dim: csr.dim,
                        n: csr.n,
                        ranks,
                        meep_cell_steps_per_s: m.cell_steps_per_s,
                        meep_cell_steps_per_s_best: m.cell_steps_per_s_best,
                        meep_init_s: m.init_s,
                        meep_peak_rss_bytes: m.peak_rss_bytes,
                        load_avg_1min: m.load_avg_1min,
                        csr_cell_steps_per_s: ours_csr,
                        stencil_cell_steps_per_s: ours_st,
                        stencil_peak_rss_bytes: stencil.and_then(|s| s.peak_rss),
                        stencil_stepping_peak_rss_bytes: stencil.and_then(|s| s.stepping_peak_rss),
                        csr_ratio: ours_csr / m.cell_steps_per_s,
                        stencil_ratio: ours_st.map(|s| s / m.cell_steps_per_s),
                        raw,
                    });
                }
                Err(e) => out.skipped.push(format!("{label} {ranks} ranks: {e}")),
            }
        }
    }
    out
}
