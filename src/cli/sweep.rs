//! `sph-op sweep`: relative L2 error against run time over kernel × b × particles per
//! wavelength on a validation scene, with MEEP on the same scene, and the Pareto front.

use clap::Args;
use sph_op::analysis::{
    pareto_front, pareto_plot, parse_sweep_csv, run_point, sweep_csv, BSpec, ParetoFigure,
    SweepConfig, SweepPoint, ValidationScene,
};
use sph_op::kernel::KernelKind;
use sph_op::perf::median;
use sph_op::{Error, Result};
use std::io::Write;
use std::path::PathBuf;
use std::process::Command;

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Validation scene: `1d` (Gaussian pulse) or `2d` (TMz line current).
    #[arg(long)]
    scene: String,
    /// Kernels, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "cubic,gaussian")]
    kernels: Vec<String>,
    /// Truncation radius of the Gaussian in units of b.
    #[arg(long, default_value_t = 4.0)]
    sigma: f64,
    /// Smoothing lengths b/Δx: numbers, `auto`, `rootN`.
    #[arg(long, value_delimiter = ',', default_value = "auto,0.6,0.92,1.2")]
    b: Vec<String>,
    /// Particles per wavelength (integers for MEEP in 2-D).
    #[arg(long, value_delimiter = ',', default_value = "10,14,20,28,40,56,80")]
    ppw: Vec<String>,
    /// dt as fractions of dt_max, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.9")]
    courant: Vec<String>,
    /// Timed runs per point (median reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Skip sph-op points whose predicted work, nonzeros × (steps + 550 for assembly
    /// and the Lanczos dt_max), exceeds this (3e9 is about 6 s per run here).
    #[arg(long, default_value_t = 3e9)]
    max_work: f64,
    /// Do not run MEEP.
    #[arg(long)]
    no_meep: bool,
    /// Update every row every step (no active set), as MEEP does.
    #[arg(long)]
    no_active_set: bool,
    /// Keep the other rows of this scene in the CSV, replacing only rows of the same
    /// solver, kernel, b, ppw, Courant fraction and active-set setting.
    #[arg(long)]
    append: bool,
    /// Python interpreter that imports meep (default: the first of python3,
    /// /usr/bin/python3 that does).
    #[arg(long)]
    meep_python: Option<String>,
    /// Largest ppw MEEP is run at.
    #[arg(long, default_value_t = 80.0)]
    meep_max_ppw: f64,
    /// Merge the points into this CSV (rows of the same scene are replaced).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw error against stepping time (log–log) of every setting at Courant fraction
    /// `--plot-courant`, with MEEP, to this PNG (from the merged CSV when --csv).
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// The Courant fraction drawn by --plot.
    #[arg(long, default_value_t = 0.9)]
    plot_courant: f64,
    /// Draw cubic b=auto and MEEP at every Courant fraction present to this PNG.
    #[arg(long, value_name = "FILE.png")]
    plot_courant_study: Option<PathBuf>,
    /// Run MEEP only (no sph-op points).
    #[arg(long)]
    meep_only: bool,
    /// Run nothing: draw the figures and print the front from the --csv file.
    #[arg(long)]
    plot_only: bool,
    /// Print the points as JSON.
    #[arg(long)]
    json: bool,
}

/// Parses each value of a comma-separated flag (split by clap) with `f`.
fn parse_list<T>(values: &[String], f: impl Fn(&str) -> Result<T>) -> Result<Vec<T>> {
    values.iter().map(|s| f(s.trim())).collect()
}

fn positive(s: &str, flag: &str) -> Result<f64> {
    s.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x > 0.0)
        .ok_or_else(|| Error::arg(flag, format!("`{s}` is not a positive number")))
}

pub fn run(a: SweepArgs) -> Result<()> {
    let scene = ValidationScene::parse(&a.scene, "--scene")?;
    let config = SweepConfig {
        scene,
        kernels: parse_list(&a.kernels, |s| KernelKind::parse(s, a.sigma, "--kernels"))?,
        b: parse_list(&a.b, |s| BSpec::parse(s, "--b"))?,
        ppw: parse_list(&a.ppw, |s| positive(s, "--ppw"))?,
        courant: parse_list(&a.courant, |s| positive(s, "--courant"))?,
        repeats: a.repeats.max(1),
        max_work: a.max_work,
        active_set: !a.no_active_set,
    };
    if config.ppw.iter().any(|&p| p < 2.0) {
        return Err(Error::arg(
            "--ppw",
            "need at least 2 particles per wavelength",
        ));
    }
    let t0 = std::time::Instant::now();
    let mut points = Vec::new();
    if a.plot_only && a.csv.is_none() {
        return Err(Error::arg("--plot-only", "needs --csv"));
    }
    let run_kernels: &[KernelKind] = if a.plot_only || a.meep_only {
        &[]
    } else {
        &config.kernels
    };
    for &kernel in run_kernels {
        for &b in &config.b {
            for &q in &config.courant {
                for &ppw in &config.ppw {
                    let p = match run_point(&config, kernel, b, ppw, q) {
                        Ok(p) => p,
                        Err(e) => {
                            eprintln!("sweep: {} b={} ppw={ppw}: {e}", kernel.name(), b.label());
                            continue;
                        }
                    };
                    if !a.json {
                        eprintln!(
                            "sweep {}: {} b={} q={q} ppw={ppw}: rel_l2 {:.3e}, step {:.4} s, build {:.4} s {}",
                            scene.name(),
                            kernel.name(),
                            b.label(),
                            p.rel_l2,
                            p.step_s,
                            p.build_s,
                            p.note
                        );
                    }
                    points.push(p);
                }
            }
        }
    }
    if !a.no_meep && !a.plot_only {
        match meep_interpreter(a.meep_python.as_deref()) {
            Some(py) => {
                for &q in &config.courant {
                    for &ppw in config.ppw.iter().filter(|&&p| p <= a.meep_max_ppw) {
                        match meep_point(&py, scene, ppw, q, config.repeats) {
                            Ok(p) => {
                                if !a.json {
                                    eprintln!(
                                        "sweep {}: MEEP q={q} ppw={ppw}: rel_l2 {:.3e}, step {:.4} s",
                                        scene.name(),
                                        p.rel_l2,
                                        p.step_s
                                    );
                                }
                                points.push(p);
                            }
                            Err(e) => eprintln!("sweep: MEEP ppw={ppw}: {e}"),
                        }
                    }
                }
            }
            None => eprintln!(
                "sweep: MEEP skipped: no python interpreter imports meep \
                 (Debian: /usr/bin/python3 with python3-meep)"
            ),
        }
    }
    let all = match &a.csv {
        Some(path) => {
            let mut merged = match std::fs::read_to_string(path) {
                Ok(text) => parse_sweep_csv(path, &text)?,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
                Err(e) => return Err(Error::io(path, e)),
            };
            let same = |p: &SweepPoint, q: &SweepPoint| {
                (&p.scene, &p.solver, &p.kernel, &p.b, p.active_set)
                    == (&q.scene, &q.solver, &q.kernel, &q.b, q.active_set)
                    && p.ppw == q.ppw
                    && p.courant == q.courant
            };
            if a.plot_only {
                // Nothing new to merge.
            } else if a.append {
                merged.retain(|p| !points.iter().any(|q| same(p, q)));
            } else {
                merged.retain(|p| p.scene != scene.name());
            }
            merged.extend(points.iter().cloned());
            if !a.plot_only {
                sph_op::io::write_atomic(path, sweep_csv(&merged).as_bytes())?;
            }
            merged
        }
        None => points.clone(),
    };
    let mine: Vec<SweepPoint> = all
        .into_iter()
        .filter(|p| p.scene == scene.name())
        .collect();
    let title = match scene {
        ValidationScene::Pulse1d => "1-D Gaussian pulse (validation_1d_pulse)",
        ValidationScene::LineCurrentTmz => "TMz line current (validation_2d_line_current_tmz)",
    };
    if let Some(path) = &a.plot {
        pareto_plot(
            &mine,
            &format!("Error vs run time: {title}, dt = {} dt_max", a.plot_courant),
            ParetoFigure::Settings {
                courant: a.plot_courant,
            },
        )
        .render_png(path, 1200, 750)?;
    }
    if let Some(path) = &a.plot_courant_study {
        pareto_plot(
            &mine,
            &format!("Courant fraction: {title}, cubic b = auto"),
            ParetoFigure::Courant {
                kernel: "cubic",
                b: "auto",
            },
        )
        .render_png(path, 1200, 750)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&mine).expect("json"));
    } else {
        print_front(&mine);
        eprintln!(
            "sweep {}: {:.1} s",
            scene.name(),
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// The Pareto front of the sph-op points as a markdown table, with MEEP at the same
/// ppw beside it.
fn print_front(points: &[SweepPoint]) {
    let sph: Vec<&SweepPoint> = points.iter().filter(|p| p.solver == "sph-op").collect();
    let front = pareto_front(&sph.iter().map(|p| (p.step_s, p.rel_l2)).collect::<Vec<_>>());
    let mut on: Vec<&SweepPoint> = sph
        .iter()
        .zip(&front)
        .filter(|(_, &f)| f)
        .map(|(p, _)| *p)
        .collect();
    on.sort_by(|a, b| a.step_s.total_cmp(&b.step_s));
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "| kernel | b | b/Δx | ppw | dt/dt_max | active set | rel L2 | step s | build s | MEEP rel L2 (same ppw, dt) | MEEP step s |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|");
    for p in on {
        let m = points.iter().find(|m| {
            m.solver == "meep"
                && (m.ppw - p.ppw).abs() < 1e-9
                && (m.courant - p.courant).abs() < 1e-9
        });
        let (me, mt) = m.map_or(("-".to_string(), "-".to_string()), |m| {
            (format!("{:.3e}", m.rel_l2), format!("{:.4}", m.step_s))
        });
        let _ = writeln!(
            out,
            "| {} | {} | {:.4} | {} | {} | {} | {:.3e} | {:.4} | {:.4} | {} | {} |",
            p.kernel,
            p.b,
            p.b_over_dx,
            p.ppw,
            p.courant,
            if p.active_set { "on" } else { "off" },
            p.rel_l2,
            p.step_s,
            p.build_s,
            me,
            mt
        );
    }
}

fn meep_interpreter(given: Option<&str>) -> Option<String> {
    let candidates: Vec<String> = match given {
        Some(p) => vec![p.to_string()],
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

/// Runs the MEEP script of the scene `repeats` times at the same ppw and the same dt
/// as sph-op's lattice at Courant fraction `q` (MEEP Courant number `q` in 1-D,
/// `q/√2` in 2-D, the Yee limits being 1 and 1/√2).
fn meep_point(
    py: &str,
    scene: ValidationScene,
    ppw: f64,
    q: f64,
    repeats: usize,
) -> std::result::Result<SweepPoint, String> {
    let (name, s) = match scene {
        ValidationScene::Pulse1d => ("meep_pulse_1d.py", q),
        ValidationScene::LineCurrentTmz => ("meep_line_current_error.py", q / 2f64.sqrt()),
    };
    let script = crate::cli::bench_scripts::script_path(name).ok_or_else(|| {
        format!(
            "bench/{name} not found (set {} to the folder holding it)",
            crate::cli::bench_scripts::BENCH_DIR_VAR
        )
    })?;
    let ppw_arg = if scene == ValidationScene::LineCurrentTmz {
        if ppw.fract() != 0.0 {
            return Err("the 2-D MEEP script takes integer ppw".into());
        }
        format!("{}", ppw as i64)
    } else {
        format!("{ppw}")
    };
    let mut walls = Vec::new();
    let mut first: Option<serde_json::Value> = None;
    for _ in 0..repeats.max(1) {
        let out = Command::new(py)
            .arg(&script)
            .args(["--ppw", &ppw_arg, "--courant", &format!("{s}")])
            .output()
            .map_err(|e| e.to_string())?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
        }
        let text = String::from_utf8_lossy(&out.stdout);
        let line = text.lines().last().unwrap_or("");
        let v: serde_json::Value =
            serde_json::from_str(line).map_err(|e| format!("bad MEEP output: {e}"))?;
        walls.push(v["wall_s"].as_f64().unwrap_or(f64::NAN));
        first.get_or_insert(v);
    }
    let v = first.expect("one run");
    let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let points = match scene {
        ValidationScene::Pulse1d => v["cells"].as_u64().unwrap_or(0) as usize + 1,
        ValidationScene::LineCurrentTmz => {
            let g = &v["grid"];
            (g[0].as_u64().unwrap_or(0) * g[1].as_u64().unwrap_or(0)) as usize
        }
    };
    let comps = if scene == ValidationScene::Pulse1d {
        2
    } else {
        3
    };
    Ok(SweepPoint {
        scene: scene.name().into(),
        solver: "meep".into(),
        kernel: "yee".into(),
        b: "-".into(),
        b_over_dx: f64::NAN,
        ppw,
        dx: scene.wavelength() / ppw,
        courant: q,
        unknowns: points * comps,
        nnz: 0,
        steps: v["steps"].as_u64().unwrap_or(0) as usize,
        rel_l2: f("rel_l2"),
        step_s: median(&mut walls),
        build_s: f64::NAN,
        repeats: walls.len(),
        active_set: false,
        note: format!(
            "meep {} Courant {s:.6} (1 thread)",
            v["meep_version"].as_str().unwrap_or("?")
        ),
    })
}
