//! Our versions of the paper's simulation figures (Figs. 4–6 and 9–12), run from the
//! scenes in `data/scenes/`, with every run's error summary in
//! `data/figures/paper_runs.csv`.
//!
//! ```text
//! cargo run --release --example paper_runs
//! ```
//!
//! | file | paper | content |
//! |---|---|---|
//! | `fig04_b092.png` | Fig. 4 | 1-D Ex profiles, b = 0.92 Δx, both kernels, exact s(t − \|z − z0\|/c) |
//! | `fig05_b060.png` | Fig. 5 | the same at b = 0.6 Δx |
//! | `fig06_b120.png` | Fig. 6 | the same at b = 1.2 Δx |
//! | `fig04_bauto.png` | — | the same at b = "auto" (first root of (9)) |
//! | `fig04_dispersion_phase.png`, `fig04_dispersion_group.png` | — | numerical phase and group velocity of the assembled 1-D operators and the leapfrog at the dt of each run |
//! | `fig09_section.png` | Fig. 9 | Ez along y = 20 m at step 20, every 2-D run, against the source formula |
//! | `fig09_section_sph.png` | — | the SPH curves of Fig. 9 on their own scale |
//! | `fig10_formula.png` | Fig. 10 | the source formula ("theoretical") at the time of the Gaussian run |
//! | `fig10_formula_t_cubic.png` | — | the formula at the (earlier) time of the cubic b = 0.534 run |
//! | `fig11_cubic_b0534.png`, `fig11_cubic_bauto.png` | Fig. 11 | SPH Ez, cubic |
//! | `fig12_gaussian_b0385.png`, `fig12_gaussian_bauto.png` | Fig. 12 | SPH Ez, Gaussian |
//!
//! The validation scenes (`validation_*.toml`, exact references) are run as well and
//! appear in the CSV only.
//!
//! 1-D snapshots are taken at the step whose E time (n − ½)·dt is nearest to
//! T = 2, 3.5 and 5 periods 1/f0; the exact curve of each run is drawn at that run's own
//! snapshot time (the two kernels' curves differ by less than dt/2 and overlap).

use sph_op::particles::Component;
use sph_op::plot::{palette, FieldMap, LinePlot, Rgb, Series};
use sph_op::scene::load_scene;
use sph_op::simulation::{ExactSolution, RunOptions, RunSummary, Simulation};
use sph_op::units::C0;
use sph_op::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// 1-D excitation frequency f0 (Hz), as in the scenes.
const F0_1D: f64 = 7.0e6;
/// Snapshot times of the 1-D figures, in periods 1/f0.
const SNAP_PERIODS: [f64; 3] = [2.0, 3.5, 5.0];
/// Figure size (px).
const SIZE: (u32, u32) = (1400, 760);
/// Map size (px).
const MAP_SIZE: (u32, u32) = (1000, 800);
/// Half-width (m) of the window of the 2-D maps and the section, around the centre.
const WINDOW: f64 = 3.0;
/// Centre of the 2-D domain (m), where the region source is centred.
const CENTRE_2D: [f64; 2] = [20.0, 20.0];

const EXACT_COLOR: Rgb = [40, 40, 40];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One finished run: its summary (wall time over all chunks) and what the figures need.
struct Run {
    file: String,
    summary: RunSummary,
    /// dt/dt_max.
    courant: f64,
    /// 1-D snapshots: (E time, z of the Ex particles, Ex).
    snaps: Vec<(f64, Vec<f64>, Vec<f64>)>,
    /// Exact solution and the scene's source position (nearest particle).
    exact: Option<ExactSolution>,
    /// Phase/group velocity of the operators: (kΔx, v_phase/c, v_group/c).
    dispersion: Option<Vec<(f64, f64, f64)>>,
    /// 2-D: Ez particles x, y and values at the last step.
    field2d: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
}

/// Loads and builds a scene, runs it to the end in chunks ending at `stops` (step
/// counts), calling `at_stop` after each chunk.
fn run_scene(
    file: &str,
    stops: impl Fn(&Simulation) -> Vec<usize>,
    mut at_stop: impl FnMut(&Simulation),
) -> Result<(Simulation, RunSummary)> {
    let path = root().join("data/scenes").join(file);
    let scene = load_scene(&path)?;
    let mut sim = Simulation::new(scene)?;
    let mut stops = stops(&sim);
    stops.push(sim.steps);
    stops.sort_unstable();
    stops.dedup();
    let mut wall = 0.0;
    let mut last = None;
    for s in stops {
        let todo = s.saturating_sub(sim.stepper.steps());
        let summary = sim.run(&RunOptions {
            steps: Some(todo),
            out_dir: None,
            progress: false,
            ..Default::default()
        })?;
        // Every chunk's wall time includes the one assembly; count it once.
        wall += summary.wall_s - if last.is_some() { summary.build_s } else { 0.0 };
        at_stop(&sim);
        last = Some(summary);
    }
    let mut summary = last.expect("at least one chunk");
    summary.wall_s = wall;
    Ok((sim, summary))
}

/// The values of `c` and the particle positions of its set.
fn component_field(sim: &Simulation, c: Component) -> (Vec<[f64; 3]>, Vec<f64>) {
    let ops = sim.stepper.operators();
    let blk = ops.block(c).expect("component in the scene");
    let set = &sim.arrangement.sets[blk.set];
    let f = if c.is_electric() {
        sim.stepper.e()
    } else {
        sim.stepper.h()
    };
    let pos = (0..set.len()).map(|i| set.position(i)).collect();
    (pos, f[blk.offset..blk.offset + blk.len].to_vec())
}

/// Phase and group velocity (relative to c) of the 1-D leapfrog scheme with the
/// assembled operators, from the rows of C_EH and C_HE at the particles nearest the
/// centre: with symbols i·a(k), i·b(k) of the two rows, cos(ω dt) = 1 − a b / 2.
fn dispersion_1d(sim: &Simulation) -> Vec<(f64, f64, f64)> {
    let ops = sim.stepper.operators();
    let dx = sim.arrangement.dx;
    let dt = ops.dt;
    let e_blk = ops.block(Component::Ex).expect("Ex");
    let h_blk = ops.block(Component::Hy).expect("Hy");
    let e_set = &sim.arrangement.sets[e_blk.set];
    let h_set = &sim.arrangement.sets[h_blk.set];
    let (lo, hi) = e_set.bounds().expect("particles");
    let mid = [(lo[0] + hi[0]) / 2.0, 0.0, 0.0];
    let ie = e_set.nearest(mid).expect("particles");
    let ih = h_set.nearest(mid).expect("particles");
    // Symbol Σ_j v_j sin(k (z_j − z_i)) of one row (the cosine part vanishes by symmetry).
    let symbol = |m: &sph_op::operator::SparseMatrix,
                  row: usize,
                  zi: f64,
                  src: &sph_op::particles::ParticleSet,
                  src_offset: usize,
                  k: f64| {
        let view = m.outer_view(row).expect("row");
        view.iter()
            .map(|(j, v)| v * (k * (src.position(j - src_offset)[0] - zi)).sin())
            .sum::<f64>()
    };
    let ze = e_set.position(ie)[0];
    let zh = h_set.position(ih)[0];
    let n = 400;
    let omega = |k: f64| {
        let a = symbol(&ops.c_eh, e_blk.offset + ie, ze, h_set, h_blk.offset, k);
        let b = symbol(&ops.c_he, h_blk.offset + ih, zh, e_set, e_blk.offset, k);
        let c = (1.0 - a * b / 2.0).clamp(-1.0, 1.0);
        c.acos() / dt
    };
    (1..=n)
        .map(|s| {
            let th = std::f64::consts::PI * s as f64 / n as f64;
            let k = th / dx;
            let h = 1e-4 / dx;
            let vp = omega(k) / (C0 * k);
            let vg = (omega(k + h) - omega(k - h)) / (2.0 * h * C0);
            (th, vp, vg)
        })
        .collect()
}

fn run_1d(file: &str) -> Result<Run> {
    let mut snaps = Vec::new();
    let (sim, summary) = run_scene(
        file,
        |sim| {
            let dt = sim.stepper.dt();
            SNAP_PERIODS
                .iter()
                .map(|p| (p / F0_1D / dt + 0.5).round() as usize)
                .filter(|&n| n < sim.steps)
                .collect()
        },
        |sim| {
            let (pos, e) = component_field(sim, Component::Ex);
            snaps.push((sim.stepper.time_e(), pos.iter().map(|p| p[0]).collect(), e));
        },
    )?;
    let exact =
        ExactSolution::from_scene(&sim.scene, &sim.arrangement, &sim.stepper.operator_rows())?
            .map(|(e, _)| e);
    Ok(Run {
        file: file.into(),
        courant: summary.courant,
        dispersion: Some(dispersion_1d(&sim)),
        summary,
        snaps,
        exact,
        field2d: None,
    })
}

fn run_2d(file: &str) -> Result<Run> {
    let (sim, summary) = run_scene(file, |_| Vec::new(), |_| {})?;
    let exact =
        ExactSolution::from_scene(&sim.scene, &sim.arrangement, &sim.stepper.operator_rows())?
            .map(|(e, _)| e);
    let (pos, ez) = component_field(&sim, Component::Ez);
    Ok(Run {
        file: file.into(),
        courant: summary.courant,
        field2d: Some((
            pos.iter().map(|p| p[0]).collect(),
            pos.iter().map(|p| p[1]).collect(),
            ez,
        )),
        snaps: vec![(sim.stepper.time_e(), Vec::new(), Vec::new())],
        summary,
        exact,
        dispersion: None,
    })
}

fn run_plain(file: &str) -> Result<Run> {
    let (_, summary) = run_scene(file, |_| Vec::new(), |_| {})?;
    Ok(Run {
        file: file.into(),
        courant: summary.courant,
        summary,
        snaps: Vec::new(),
        exact: None,
        dispersion: None,
        field2d: None,
    })
}

fn kernel_label(k: &str) -> &'static str {
    if k == "cubic" {
        "cubic B-spline"
    } else {
        "Gaussian σ = 4"
    }
}

/// A 1-D profile figure for one b: both kernels at the snapshot times, right half
/// (z ≥ z0) of the symmetric field, x in wavelengths from the source.
fn profile_figure(runs: &[&Run], title: &str, path: &Path) -> Result<()> {
    let lambda = C0 / F0_1D;
    let mut plot = LinePlot::new(
        title,
        "(z − z0) / λ   (right half; the field is symmetric about z0)",
        "Ex (V/m)",
    )
    .x_range(0.0, 10.0);
    let mut exact_named = false;
    let mut exact_series = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        let exact = run.exact.as_ref().expect("1-D runs have a reference");
        let z0 = exact.center()[0];
        let color = palette(if run.summary.kernel == "cubic" { 1 } else { 0 });
        for (s, (t, z, e)) in run.snaps.iter().enumerate() {
            let (xs, ys): (Vec<f64>, Vec<f64>) = z
                .iter()
                .zip(e)
                .filter(|(z, _)| **z >= z0 - 1e-9)
                .map(|(z, e)| ((z - z0) / lambda, *e))
                .unzip();
            let name = if s == 0 {
                format!(
                    "{}, b = {:.4} Δx (dt = {:.2} dt_max)",
                    kernel_label(&run.summary.kernel),
                    run.summary.b_over_dx,
                    run.courant
                )
            } else {
                String::new()
            };
            let series = if k == 0 {
                Series::line(name, xs, ys)
            } else {
                Series::dashed(name, xs, ys)
            };
            plot = plot.series(series.color(color));
            // Exact at this run's own snapshot time, on a fine grid.
            let n = 2001;
            let (ex, ey): (Vec<f64>, Vec<f64>) = (0..n)
                .map(|i| {
                    let x = 10.0 * i as f64 / (n - 1) as f64;
                    (x, exact.value(Component::Ex, &[z0 + x * lambda], *t))
                })
                .unzip();
            let name = if !exact_named {
                exact_named = true;
                "exact s(t − |z − z0|/c) at each run's time".to_string()
            } else {
                String::new()
            };
            exact_series.push(Series::line(name, ex, ey).color(EXACT_COLOR));
        }
    }
    for s in exact_series {
        plot = plot.series(s);
    }
    plot.render_png(path, SIZE.0, SIZE.1)
}

fn dispersion_figures(runs: &[&Run], dir: &Path) -> Result<()> {
    let ppw20 = std::f64::consts::PI / 10.0;
    for (what, idx, file, ylab) in [
        (
            "phase",
            1usize,
            "fig04_dispersion_phase.png",
            "phase velocity / c",
        ),
        (
            "group",
            2usize,
            "fig04_dispersion_group.png",
            "group velocity / c",
        ),
    ] {
        let mut plot = LinePlot::new(
            format!(
                "1-D {what} velocity: assembled operators + leapfrog at each run's dt \
                 (solid cubic, dashed Gaussian)"
            ),
            "k Δx   (π: 2 particles per wavelength; marker: 20 per wavelength = λ(f0)/Δx)",
            ylab,
        )
        .x_range(0.0, std::f64::consts::PI);
        if what == "phase" {
            plot = plot.y_range(0.0, 2.0);
        } else {
            plot = plot.y_range(-1.5, 2.0);
        }
        let mut order: Vec<&&Run> = runs.iter().collect();
        order.sort_by(|a, b| {
            (
                a.summary.kernel.clone(),
                a.file.contains("auto"),
                a.summary.b_over_dx.to_bits(),
            )
                .cmp(&(
                    b.summary.kernel.clone(),
                    b.file.contains("auto"),
                    b.summary.b_over_dx.to_bits(),
                ))
        });
        for run in order {
            let d = run.dispersion.as_ref().expect("1-D");
            let (x, y): (Vec<f64>, Vec<f64>) = d
                .iter()
                .map(|r| (r.0, if idx == 1 { r.1 } else { r.2 }))
                .unzip();
            let tag = if run.file.contains("auto") {
                " (auto)"
            } else {
                ""
            };
            let b = run.summary.b_over_dx;
            let color = match (b * 100.0).round() as i64 {
                60 => palette(1),
                92 => palette(0),
                120 => palette(2),
                _ => palette(4),
            };
            let name = format!(
                "{}, b = {:.4} Δx{tag}, dt = {:.2} dt_max",
                kernel_label(&run.summary.kernel),
                b,
                run.courant
            );
            let s = if run.summary.kernel == "cubic" {
                Series::line(name, x, y)
            } else {
                Series::dashed(name, x, y)
            };
            plot = plot.series(s.color(color));
        }
        plot = plot
            .markers("20 particles per wavelength", &[ppw20], [120, 120, 120])
            .hline("c", 1.0, [120, 120, 120]);
        plot.render_png(&dir.join(file), SIZE.0, SIZE.1)?;
    }
    Ok(())
}

fn short_name(run: &Run) -> String {
    format!(
        "{}, b = {:.4} Δx{}",
        kernel_label(&run.summary.kernel),
        run.summary.b_over_dx,
        if run.file.contains("auto") {
            " (auto)"
        } else {
            ""
        }
    )
}

/// Fig. 9: section y = 20 m through the source.
fn section_figures(runs: &[&Run], dir: &Path) -> Result<()> {
    let y0 = CENTRE_2D[1];
    let (x_lo, x_hi) = (CENTRE_2D[0] - WINDOW, CENTRE_2D[0] + WINDOW);
    let mut full = LinePlot::new(
        "Fig. 9 (ours): Ez on y = 20 m at step 20, SPH (solid) vs formula at each run's t (dashed)",
        "x (m)",
        "Ez (V/m)",
    )
    .x_range(x_lo, x_hi);
    let mut sph = LinePlot::new(
        "Fig. 9 (ours), SPH only: Ez on y = 20 m at step 20 (solid cubic, dashed Gaussian)",
        "x (m)",
        "Ez (V/m)",
    )
    .x_range(x_lo, x_hi);
    for (k, run) in runs.iter().enumerate() {
        let (x, y, ez) = run.field2d.as_ref().expect("2-D");
        let t = run.snaps[0].0;
        let color = palette(k);
        let (sx, sy): (Vec<f64>, Vec<f64>) = x
            .iter()
            .zip(y)
            .zip(ez)
            .filter(|((x, y), _)| (**y - y0).abs() < 1e-6 && **x >= x_lo && **x <= x_hi)
            .map(|((x, _), e)| (*x, *e))
            .unzip();
        let name = format!("SPH {}, t = {:.2} ns", short_name(run), t * 1e9);
        full = full.series(Series::line(name.clone(), sx.clone(), sy.clone()).color(color));
        sph = sph.series(if run.summary.kernel == "cubic" {
            Series::line(name, sx, sy).color(color)
        } else {
            Series::dashed(name, sx, sy).color(color)
        });
        let exact = run.exact.as_ref().expect("reference");
        let n = 1201;
        let (fx, fy): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|i| {
                let x = x_lo + (x_hi - x_lo) * i as f64 / (n - 1) as f64;
                (x, exact.value(Component::Ez, &[x, y0], t))
            })
            .unzip();
        full = full.series(
            Series::dashed(format!("formula at t = {:.2} ns", t * 1e9), fx, fy).color(color),
        );
    }
    full.render_png(&dir.join("fig09_section.png"), SIZE.0, SIZE.1)?;
    sph.render_png(&dir.join("fig09_section_sph.png"), SIZE.0, SIZE.1)
}

/// Ez particles inside the map window.
fn window_points(x: &[f64], y: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..x.len() {
        if (x[i] - CENTRE_2D[0]).abs() <= WINDOW + 1e-9
            && (y[i] - CENTRE_2D[1]).abs() <= WINDOW + 1e-9
        {
            out.0.push(x[i]);
            out.1.push(y[i]);
            out.2.push(v[i]);
        }
    }
    out
}

fn map_figure(title: String, x: &[f64], y: &[f64], v: &[f64], dx: f64, path: &Path) -> Result<()> {
    let (wx, wy, wv) = window_points(x, y, v);
    let n = (2.0 * WINDOW / dx).round() as usize + 1;
    FieldMap::from_points(title, &wx, &wy, &wv, n, n)?
        .labels("x (m)", "y (m)")
        .value_label("Ez (V/m)")
        .render_png(path, MAP_SIZE.0, MAP_SIZE.1)
}

fn map_figures(runs: &[&Run], dir: &Path) -> Result<()> {
    let dx = 0.1;
    for run in runs {
        let (x, y, ez) = run.field2d.as_ref().expect("2-D");
        let stem = run.file.trim_end_matches(".toml").replace("paper_2d_", "");
        let fig = if run.summary.kernel == "cubic" {
            11
        } else {
            12
        };
        map_figure(
            format!(
                "Fig. {fig} (ours): SPH Ez, {}, b = {:.4} Δx{}, t = {:.2} ns",
                if run.summary.kernel == "cubic" {
                    "cubic"
                } else {
                    "Gaussian"
                },
                run.summary.b_over_dx,
                if run.file.contains("auto") {
                    " (auto)"
                } else {
                    ""
                },
                run.snaps[0].0 * 1e9,
            ),
            x,
            y,
            ez,
            dx,
            &dir.join(format!("fig{fig}_{stem}.png")),
        )?;
    }
    // Fig. 10: the formula at the time of the Gaussian b = 0.385 run and of the cubic
    // b = 0.534 run (dt differs, so step 20 is a different time).
    for (pick, file) in [
        ("paper_2d_gaussian_b0385.toml", "fig10_formula.png"),
        ("paper_2d_cubic_b0534.toml", "fig10_formula_t_cubic.png"),
    ] {
        let run = runs
            .iter()
            .find(|r| r.file == pick)
            .ok_or_else(|| Error::arg("scene", format!("{pick} missing")))?;
        let (x, y, _) = run.field2d.as_ref().expect("2-D");
        let t = run.snaps[0].0;
        let exact = run.exact.as_ref().expect("reference");
        let f: Vec<f64> = x
            .iter()
            .zip(y)
            .map(|(x, y)| exact.value(Component::Ez, &[*x, *y], t))
            .collect();
        map_figure(
            format!(
                "Fig. 10 (ours): formula 10/r sin(2π f0 (t − r/c)), t = {:.2} ns",
                t * 1e9
            ),
            x,
            y,
            &f,
            dx,
            &dir.join(file),
        )?;
    }
    Ok(())
}

fn csv(runs: &[Run]) -> String {
    let header = [
        "scene",
        "kernel",
        "b_over_dx",
        "layout",
        "steps",
        "dt_over_dt_max",
        "rel_l2",
        "max_abs",
        "consistency_grad1",
        "wall_s",
    ];
    sph_op::io::csv_text(
        &header,
        runs.iter().map(|r| {
            let m = &r.summary;
            let (l2, ma) = m
                .error
                .as_ref()
                .map(|e| (format!("{:.6e}", e.rel_l2), format!("{:.6e}", e.max_abs)))
                .unwrap_or_default();
            let cons = m
                .consistency_grad1
                .map(|c| format!("{c:.6e}"))
                .unwrap_or_default();
            [
                m.scene.to_string(),
                m.kernel.to_string(),
                format!("{:.6}", m.b_over_dx),
                m.layout.to_string(),
                m.steps.to_string(),
                format!("{:.4}", m.courant),
                l2,
                ma,
                cons,
                format!("{:.3}", m.wall_s),
            ]
        }),
    )
}

fn main() -> Result<()> {
    let t0 = Instant::now();
    let dir = root().join("data/figures");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let mut runs = Vec::new();
    for k in ["cubic", "gaussian"] {
        for b in ["b060", "b092", "b120", "bauto"] {
            runs.push(run_1d(&format!("paper_1d_{k}_{b}.toml"))?);
        }
    }
    for f in [
        "paper_2d_cubic_b0534.toml",
        "paper_2d_gaussian_b0385.toml",
        "paper_2d_cubic_bauto.toml",
        "paper_2d_gaussian_bauto.toml",
    ] {
        runs.push(run_2d(f)?);
    }
    for f in [
        "validation_1d_pulse.toml",
        "validation_2d_line_current_tmz.toml",
        "validation_2d_line_current_tez.toml",
    ] {
        runs.push(run_plain(f)?);
    }

    let pick = |k: &str, b: &str| -> &Run {
        runs.iter()
            .find(|r| r.file == format!("paper_1d_{k}_{b}.toml"))
            .expect("1-D run")
    };
    for (b, fig, title) in [
        (
            "b092",
            "fig04_b092.png",
            "Fig. 4 (ours): 1-D Ex, b = 0.92 Δx",
        ),
        (
            "b060",
            "fig05_b060.png",
            "Fig. 5 (ours): 1-D Ex, b = 0.6 Δx",
        ),
        (
            "b120",
            "fig06_b120.png",
            "Fig. 6 (ours): 1-D Ex, b = 1.2 Δx",
        ),
        (
            "bauto",
            "fig04_bauto.png",
            "1-D Ex, b = auto (first root of (9))",
        ),
    ] {
        let pair = [pick("cubic", b), pick("gaussian", b)];
        profile_figure(
            &pair,
            &format!("{title}, t ≈ 2, 3.5, 5 / f0 (solid cubic, dashed Gaussian)"),
            &dir.join(fig),
        )?;
    }
    let one_d: Vec<&Run> = runs.iter().filter(|r| r.dispersion.is_some()).collect();
    dispersion_figures(&one_d, &dir)?;
    let two_d: Vec<&Run> = runs.iter().filter(|r| r.field2d.is_some()).collect();
    section_figures(&two_d, &dir)?;
    map_figures(&two_d, &dir)?;

    let table = csv(&runs);
    let path = dir.join("paper_runs.csv");
    std::fs::write(&path, &table).map_err(|e| Error::io(&path, e))?;
    print!("{table}");
    eprintln!(
        "wrote figures and {} in {:.1} s",
        path.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
