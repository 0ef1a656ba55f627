//! `sph-op bench`: one table from one run — triad bandwidth, step throughput per
//! case (CSR and compressed storage), scipy and MEEP (1 process and 2 MPI ranks) on
//! the same problems when they are installed, the active set on the paper's 2-D
//! scene, operator-file speed and peak memory.

mod active_set;
mod case_child;
mod meep_peer;
mod operator_file;
mod report;

use clap::Args;
use sph_op::perf::standard_cases;
use sph_op::{Error, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Small sizes only (1-D 1e5, 2-D 200² and 400²).
    #[arg(long)]
    quick: bool,
    /// Timed repeats per measurement (the median is reported).
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Target seconds per timed repeat.
    #[arg(long, default_value_t = 0.3)]
    seconds: f64,
    /// Skip the scipy and MEEP comparisons.
    #[arg(long)]
    no_python: bool,
    /// Python interpreter that imports meep (default: the first of python3,
    /// /usr/bin/python3 that does).
    #[arg(long)]
    meep_python: Option<String>,
    /// Also plot effective bandwidth against working-set size with the triad lines.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Size of the operator file for the load/write benchmark (bytes).
    #[arg(long, default_value_t = 1e9)]
    io_bytes: f64,
    /// Run only the cases whose names contain one of these (comma-separated), e.g.
    /// `tmz-1000-nearest,tmz-2000-nearest` (their stencil variants included).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Internal: run one case in this process and print its JSON line.
    #[arg(long, hide = true)]
    case: Option<String>,
    /// Internal: operator file of the io cases.
    #[arg(long, hide = true)]
    io_file: Option<PathBuf>,
}

pub fn run(a: BenchArgs) -> Result<()> {
    if a.repeats == 0 {
        return Err(Error::arg("--repeats", "must be at least 1"));
    }
    if !(a.seconds.is_finite() && a.seconds > 0.0) {
        return Err(Error::arg("--seconds", "must be a positive number"));
    }
    if !(a.io_bytes.is_finite() && a.io_bytes >= 1e6) {
        return Err(Error::arg(
            "--io-bytes",
            format!("must be a number of bytes ≥ 1e6, got {}", a.io_bytes),
        ));
    }
    // The writer holds a model of about the file's size, the reader the file.
    sph_op::memory::check_budget(
        1.5 * a.io_bytes,
        "the operator-file benchmark's model and file",
        "--io-bytes",
        false,
    )?;
    if let Some(p) = &a.plot {
        sph_op::plot::check_png_path(p, "--plot")?;
    }
    if let Some(name) = &a.case {
        return match name.as_str() {
            "io-write" => operator_file::io_write_child(&a),
            "io-read" => operator_file::io_read_child(&a),
            _ => case_child::child(&a, name),
        };
    }
    let mut cases = standard_cases(a.quick)?;
    if !a.only.is_empty() {
        cases.retain(|c| a.only.iter().any(|o| c.name.contains(o.as_str())));
        if cases.is_empty() {
            return Err(Error::arg(
                "--only",
                "matches no case (see `sph-op bench --json` for the names)",
            ));
        }
    }
    let exe = std::env::current_exe().map_err(|e| Error::io(Path::new("sph-op"), e))?;
    let mut results = Vec::new();
    for c in &cases {
        if !a.json {
            eprintln!("bench: {} ...", c.name);
        }
        let mut cmd = Command::new(&exe);
        cmd.args([
            "bench",
            "--case",
            &c.name,
            "--repeats",
            &a.repeats.to_string(),
        ])
        .args(["--seconds", &a.seconds.to_string()]);
        if a.quick {
            cmd.arg("--quick");
        }
        if a.no_python {
            cmd.arg("--no-python");
        }
        let out = cmd.output().map_err(|e| Error::io(&exe, e))?;
        if !out.status.success() {
            return Err(Error::arg(
                "bench",
                format!(
                    "case {} failed: {}",
                    c.name,
                    String::from_utf8_lossy(&out.stderr).trim()
                ),
            ));
        }
        let v: serde_json::Value = serde_json::from_slice(&out.stdout)
            .map_err(|e| Error::arg("bench", format!("case {}: bad output: {e}", c.name)))?;
        results.push(v);
    }
    let meep = if a.no_python {
        serde_json::json!({"skipped": ["--no-python"]})
    } else {
        serde_json::to_value(meep_peer::meep_runs(&a, &results)).expect("json")
    };
    let active = active_set::active_set_comparison()?;
    if !a.json {
        eprintln!("bench: operator file write/load ...");
    }
    let io = operator_file::io_benchmark(&a, &exe)?;
    let report = serde_json::json!({
        "machine": machine(),
        "cases": results,
        "meep": meep,
        "active_set": active,
        "operator_file": io,
    });
    if let Some(p) = &a.plot {
        report::plot_throughput(&report, p)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report).expect("json"));
    } else {
        report::print_table(&report);
    }
    Ok(())
}

fn machine() -> serde_json::Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    serde_json::json!({"cpu": cpu, "threads": rayon::current_num_threads()})
}
