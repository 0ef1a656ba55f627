//! `sph-op bench`: one table from one run — triad bandwidth, step throughput per
//! case, scipy and MEEP on the same problems when they are installed, the active set
//! on the paper's 2-D scene, assembly speed and peak memory.

use clap::Args;
use sph_op::io::write_scipy_csr_npz;
use sph_op::perf::{run_case, standard_cases, triad_bandwidth, CaseResult};
use sph_op::scene::parse_scene;
use sph_op::simulation::{RunOptions, Simulation};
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
    /// Internal: run one case in this process and print its JSON line.
    #[arg(long, hide = true)]
    case: Option<String>,
    /// Internal: operator file of the io cases.
    #[arg(long, hide = true)]
    io_file: Option<PathBuf>,
}

const PAPER_2D: &str = include_str!("../../data/scenes/paper_2d_cubic_b0534.toml");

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
            "io-write" => io_write_child(&a),
            "io-read" => io_read_child(&a),
            _ => child(&a, name),
        };
    }
    let cases = standard_cases(a.quick)?;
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
        serde_json::Value::Null
    } else {
        meep_runs(&a, &results)
    };
    let active = active_set_comparison()?;
    if !a.json {
        eprintln!("bench: operator file write/load ...");
    }
    let io = io_benchmark(&a, &exe)?;
    let report = serde_json::json!({
        "machine": machine(),
        "cases": results,
        "meep": meep,
        "active_set": active,
        "operator_file": io,
    });
    if let Some(p) = &a.plot {
        plot_throughput(&report, p)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report).expect("json"));
    } else {
        print_table(&report);
    }
    Ok(())
}

/// Effective GB/s of each case family and the triads against working-set size.
fn plot_throughput(r: &serde_json::Value, path: &Path) -> Result<()> {
    use sph_op::plot::{LinePlot, Series};
    let mut groups: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    let (mut tx, mut t1, mut t2) = (Vec::new(), Vec::new(), Vec::new());
    for c in r["cases"].as_array().into_iter().flatten() {
        let x = &c["result"];
        let ws = x["bytes_per_step"].as_f64().unwrap_or(f64::NAN) / 1e6;
        let gbs = x["throughput"]["gb_per_s"].as_f64().unwrap_or(f64::NAN);
        let dim = x["case"]["cells"].as_array().map_or(0, |v| v.len());
        let f32 = x["case"]["f32_values"].as_bool().unwrap_or(false);
        let dict = x["case"]["dictionary"].as_bool().unwrap_or(false);
        let label = format!(
            "sph-op {}-D {}{}",
            dim,
            x["case"]["width"].as_str().unwrap_or("?"),
            if f32 {
                " f32"
            } else if dict {
                " dictionary"
            } else {
                ""
            }
        );
        match groups.iter_mut().find(|g| g.0 == label) {
            Some(g) => {
                g.1.push(ws);
                g.2.push(gbs);
            }
            None => groups.push((label, vec![ws], vec![gbs])),
        }
        tx.push(ws);
        t1.push(c["triad_1thread_gb_s"].as_f64().unwrap_or(f64::NAN));
        t2.push(c["triad_2thread_gb_s"].as_f64().unwrap_or(f64::NAN));
    }
    let mut order: Vec<usize> = (0..tx.len()).collect();
    order.sort_by(|&i, &j| tx[i].total_cmp(&tx[j]));
    let pick = |v: &[f64]| order.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let mut plot = LinePlot::new(
        "Step throughput (traffic model) and STREAM triad, same working sets",
        "working set per step (MB)",
        "GB/s",
    )
    .log_x(true)
    .log_y(true)
    .series(Series::dashed("triad, 2 threads", pick(&tx), pick(&t2)))
    .series(Series::dashed("triad, 1 thread", pick(&tx), pick(&t1)));
    for (label, x, y) in groups {
        plot = plot.series(Series::points(label, x, y));
    }
    plot.render_png(path, 1100, 650)
}

fn child(a: &BenchArgs, name: &str) -> Result<()> {
    let cases = standard_cases(a.quick)?;
    let case = cases
        .iter()
        .find(|c| c.name == name)
        .ok_or_else(|| Error::arg("--case", format!("unknown case `{name}`")))?;
    let r: CaseResult = run_case(case, a.seconds, a.repeats)?;
    let t2 = triad_bandwidth(2, r.bytes_per_step as usize, a.repeats.max(5));
    let t1 = triad_bandwidth(1, r.bytes_per_step as usize, a.repeats.max(5));
    let plain = !case.f32_values && !case.dictionary;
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
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("bench/scipy_step.py");
    if !script.exists() {
        return Err(format!("{} not found", script.display()));
    }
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

/// MEEP on the same 2-D grids as the nearest-neighbour TMz cases.
fn meep_runs(a: &BenchArgs, results: &[serde_json::Value]) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("bench/meep_tmz.py");
    let Some(py) = meep_interpreter(a) else {
        return serde_json::json!({"skipped": "no python interpreter imports meep (apt-get install python3-meep)"});
    };
    if !script.exists() {
        return serde_json::json!({"skipped": format!("{} not found", script.display())});
    }
    let mut runs = Vec::new();
    for v in results {
        let r = &v["result"];
        let variant = r["case"]["f32_values"] == true || r["case"]["dictionary"] == true;
        if variant
            || r["case"]["width"] != "nearest"
            || r["case"]["cells"].as_array().map(|c| c.len()) != Some(2)
        {
            continue;
        }
        let n = r["case"]["cells"][0].as_u64().unwrap_or(0);
        let steps = r["throughput"]["steps"].as_u64().unwrap_or(10).max(10);
        let out = Command::new(&py)
            .arg(&script)
            .args([
                "--n",
                &n.to_string(),
                "--steps",
                &steps.to_string(),
                "--repeat",
                &a.repeats.to_string(),
            ])
            .output();
        let entry = match out {
            Ok(o) if o.status.success() => {
                let m: serde_json::Value =
                    serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
                let theirs = m["cell_steps_per_s"].as_f64().unwrap_or(f64::NAN);
                // Our cells: one Ez particle per cell.
                let cells = ((n + 1) * (n + 1)) as f64;
                let ours = cells
                    / r["throughput"]["seconds_per_step"]
                        .as_f64()
                        .unwrap_or(f64::NAN);
                serde_json::json!({"n": n, "meep_cell_steps_per_s": theirs, "sph_op_cell_steps_per_s": ours, "ratio": ours / theirs, "raw": m})
            }
            Ok(o) => {
                serde_json::json!({"n": n, "skipped": String::from_utf8_lossy(&o.stderr).trim().to_string()})
            }
            Err(e) => serde_json::json!({"n": n, "skipped": e.to_string()}),
        };
        runs.push(entry);
    }
    serde_json::json!({"python": py, "runs": runs})
}

/// The paper's 2-D scene (20 steps) with and without the active set.
fn active_set_comparison() -> Result<serde_json::Value> {
    let run = |active: bool| -> Result<(f64, Vec<f64>, Vec<f64>, u64)> {
        let mut scene = parse_scene(PAPER_2D, "<paper 2-D scene>", Path::new("."))?;
        scene.time.active_set = active;
        let mut sim = Simulation::new(scene)?;
        let steps = sim.steps;
        let t0 = std::time::Instant::now();
        let mut rows = 0u64;
        for _ in 0..steps {
            sim.stepper.step()?;
            let (e, h) = sim.stepper.active_rows();
            rows += (e + h) as u64;
        }
        let t = t0.elapsed().as_secs_f64();
        Ok((t, sim.stepper.e().to_vec(), sim.stepper.h().to_vec(), rows))
    };
    let mut full_t = Vec::new();
    let mut act_t = Vec::new();
    let mut same = true;
    let mut rows = (0, 0);
    for _ in 0..5 {
        let (tf, ef, hf, rf) = run(false)?;
        let (ta, ea, ha, ra) = run(true)?;
        same &= ef == ea && hf == ha;
        full_t.push(tf);
        act_t.push(ta);
        rows = (rf, ra);
    }
    let tf = sph_op::perf::median(&mut full_t);
    let ta = sph_op::perf::median(&mut act_t);
    let _ = RunOptions::default();
    Ok(serde_json::json!({
        "scene": "paper_2d_cubic_b0534 (20 steps)",
        "full_s": tf,
        "active_s": ta,
        "speedup": tf / ta,
        "rows_updated_full": rows.0,
        "rows_updated_active": rows.1,
        "fields_identical": same,
    }))
}

/// Writes an operator file of about `--io-bytes` in one child process and loads it in
/// another (from the page cache), so that the loader's peak memory is its own.
fn io_benchmark(a: &BenchArgs, exe: &Path) -> Result<serde_json::Value> {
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
        },
        global_correction: None,
        walls: None,
        build_seconds: t0.elapsed().as_secs_f64(),
        materials: None,
    })
}

fn io_write_child(a: &BenchArgs) -> Result<()> {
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

fn io_read_child(a: &BenchArgs) -> Result<()> {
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

fn print_table(r: &serde_json::Value) {
    println!(
        "machine: {} ({} threads)",
        r["machine"]["cpu"].as_str().unwrap_or("?"),
        r["machine"]["threads"]
    );
    println!(
        "{:<20} {:>10} {:>10} {:>9} {:>10} {:>9} {:>8} {:>8} {:>6} {:>8} {:>9} {:>7}",
        "case",
        "unknowns",
        "nnz",
        "ms/step",
        "Munk-st/s",
        "Gnnz/s",
        "GB/s",
        "triad2",
        "ratio",
        "triad1",
        "Mpairs/s",
        "mem/id"
    );
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    for c in r["cases"].as_array().into_iter().flatten() {
        let x = &c["result"];
        let mem = x["peak_rss"]
            .as_f64()
            .map(|p| p / f(&x["ideal_bytes"]))
            .unwrap_or(f64::NAN);
        println!(
            "{:<20} {:>10} {:>10} {:>9.3} {:>10.1} {:>9.3} {:>8.2} {:>8.2} {:>6.2} {:>8.2} {:>9.2} {:>7.2}",
            x["case"]["name"].as_str().unwrap_or("?"),
            x["unknowns"],
            x["nnz"],
            1e3 * f(&x["throughput"]["seconds_per_step"]),
            f(&x["throughput"]["unknown_steps_per_s"]) / 1e6,
            f(&x["throughput"]["nnz_per_s"]) / 1e9,
            f(&x["throughput"]["gb_per_s"]),
            f(&c["triad_2thread_gb_s"]),
            f(&c["ratio_to_triad"]),
            f(&c["triad_1thread_gb_s"]),
            f(&x["pairs_per_s"]) / 1e6,
            mem,
        );
        if let Some(s) = c["scipy"].as_object() {
            if let Some(sp) = s.get("speedup") {
                println!(
                    "{:<20} scipy.sparse: {:.1} M unknown-steps/s, sph-op is {:.2}x",
                    "",
                    f(&s["unknown_steps_per_s"]) / 1e6,
                    f(sp)
                );
            } else if let Some(sk) = s.get("skipped") {
                println!("{:<20} scipy skipped: {}", "", sk);
            }
        }
    }
    match r["meep"]["runs"].as_array() {
        Some(runs) => {
            for m in runs {
                if m.get("ratio").is_some() {
                    println!(
                        "MEEP TMz {}²: {:.1} M cell-steps/s; sph-op {:.1} M cell-steps/s; ratio {:.2}",
                        m["n"], f(&m["meep_cell_steps_per_s"]) / 1e6, f(&m["sph_op_cell_steps_per_s"]) / 1e6, f(&m["ratio"])
                    );
                } else {
                    println!("MEEP {}: skipped: {}", m["n"], m["skipped"]);
                }
            }
        }
        None => println!("MEEP: {}", r["meep"]),
    }
    let io = &r["operator_file"];
    println!(
        "operator file {:.2} GB: write {:.2} GB/s (with fsync), load {:.2} GB/s from the page cache, peak memory while loading {:.2}x the file",
        f(&io["write"]["bytes"]) / 1e9, f(&io["write"]["gb_per_s"]), f(&io["read"]["gb_per_s"]), f(&io["read"]["peak_over_file"])
    );
    let a = &r["active_set"];
    println!(
        "active set, {}: full {:.4} s, active {:.4} s, speedup {:.1}x, rows updated {} vs {}, fields identical: {}",
        a["scene"].as_str().unwrap_or(""), f(&a["full_s"]), f(&a["active_s"]), f(&a["speedup"]),
        a["rows_updated_full"], a["rows_updated_active"], a["fields_identical"]
    );
}
