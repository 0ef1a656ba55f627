//! Run time against error: the sweep over kernel × b × particles per wavelength on a
//! validation scene, and its Pareto front.

use super::{BSpec, LatticeSymbol, OperatorVariant, SceneSettings, ValidationScene};
use crate::error::{Error, Result};
use crate::io::{csv_reader_builder, deserialize_record, CsvLines};
use crate::kernel::KernelKind;
use crate::perf::median;
use crate::plot::{palette, LinePlot, Series, SeriesStyle};
use crate::simulation::{RunOptions, Simulation};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What the sweep spans.
#[derive(Debug, Clone)]
pub struct SweepConfig {
    /// The scene.
    pub scene: ValidationScene,
    /// Kernels.
    pub kernels: Vec<KernelKind>,
    /// Smoothing lengths.
    pub b: Vec<BSpec>,
    /// Particles per wavelength.
    pub ppw: Vec<f64>,
    /// dt as fractions of dt_max.
    pub courant: Vec<f64>,
    /// Timed runs per point (the median is reported).
    pub repeats: usize,
    /// Points whose predicted work ([`predicted_work`]) exceeds this are skipped.
    pub max_work: f64,
    /// Skip rows whose inputs are still zero (the scenes' default); off steps every
    /// row, as MEEP does.
    pub active_set: bool,
}

/// One point: a solver at one setting.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepPoint {
    /// `1d` or `2d`.
    pub scene: String,
    /// `sph-op` or `meep`.
    pub solver: String,
    /// Kernel (`yee` for MEEP).
    pub kernel: String,
    /// `auto`, `root2`, `0.92` (`-` for MEEP).
    pub b: String,
    /// Resolved b/Δx (NaN for MEEP).
    pub b_over_dx: f64,
    /// Particles per wavelength.
    pub ppw: f64,
    /// Δx (m).
    pub dx: f64,
    /// dt / dt_max (sph-op), or MEEP's c·dt/Δx over its 2-D limit 1/√2 (1 in 1-D).
    pub courant: f64,
    /// Field unknowns (for MEEP: grid points × components).
    pub unknowns: usize,
    /// Nonzeros of both operators (0 for MEEP).
    pub nnz: usize,
    /// Steps.
    pub steps: usize,
    /// Relative L2 error against the exact reference.
    pub rel_l2: f64,
    /// Median wall time of the time stepping (s).
    pub step_s: f64,
    /// Median wall time of assembly and dt_max (s); NaN for MEEP.
    pub build_s: f64,
    /// Timed runs.
    pub repeats: usize,
    /// sph-op's active set was on (always false for MEEP, which updates every cell).
    pub active_set: bool,
    /// Why a point is missing or what is special about it.
    pub note: String,
}

/// Step-equivalents of the build (assembly and the Lanczos dt_max, up to 300
/// iterations of both products), measured on the 2-D sweep: build time / time per
/// step ≈ 430–760 over kernels, b and ppw (median about 550).
pub const BUILD_STEP_EQUIVALENTS: f64 = 550.0;

/// Predicted work `nnz × (steps + BUILD_STEP_EQUIVALENTS)` of one run of a sph-op
/// point, from the lattice symbol: nonzeros per particle of the central rows times the
/// particle counts, steps from the lattice dt_max.
pub fn predicted_work(
    scene: ValidationScene,
    kernel: KernelKind,
    b_over_dx: f64,
    ppw: f64,
    courant: f64,
) -> f64 {
    let s = scene.base();
    let geometry = scene.default_geometry();
    let sym = LatticeSymbol::new(geometry, kernel, b_over_dx);
    let dx = scene.wavelength() / ppw;
    let cells: f64 = s.domain.size.iter().map(|l| (l / dx).round()).product();
    let per_cell = sym.nnz_per_cell() as f64;
    let duration = s.time.duration.unwrap_or(0.0);
    let steps = duration / (courant * sym.dt_max(33) * dx);
    cells * per_cell * (steps + BUILD_STEP_EQUIVALENTS)
}

/// Runs one sph-op point `repeats` times (the error from the first run, the medians of
/// the stepping and build times over all of them).
pub fn run_point(
    config: &SweepConfig,
    kernel: KernelKind,
    b: BSpec,
    ppw: f64,
    courant: f64,
) -> Result<SweepPoint> {
    let geometry = config.scene.default_geometry();
    let b_over_dx = b.resolve(kernel, geometry.layout, geometry.dim())?;
    let settings = SceneSettings {
        geometry,
        kernel,
        b: b.smoothing_length(kernel, geometry.layout, geometry.dim())?,
        jitter: 0.0,
        variant: OperatorVariant::default(),
        courant,
        ppw: Some(ppw),
    };
    let base = SweepPoint {
        scene: config.scene.name().into(),
        solver: "sph-op".into(),
        kernel: kernel.name().into(),
        b: b.label(),
        b_over_dx,
        ppw,
        dx: config.scene.wavelength() / ppw,
        courant,
        unknowns: 0,
        nnz: 0,
        steps: 0,
        rel_l2: f64::NAN,
        step_s: f64::NAN,
        build_s: f64::NAN,
        repeats: 0,
        active_set: config.active_set,
        note: String::new(),
    };
    let work = predicted_work(config.scene, kernel, b_over_dx, ppw, courant);
    if work > config.max_work {
        return Ok(SweepPoint {
            note: format!(
                "skipped: predicted work {work:.2e} nonzero-products > budget {:.2e}",
                config.max_work
            ),
            ..base
        });
    }
    let mut step_times = Vec::new();
    let mut build_times = Vec::new();
    let mut point = base;
    for r in 0..config.repeats.max(1) {
        let mut scene = config.scene.scene(&settings)?;
        scene.time.active_set = config.active_set;
        if r > 0 {
            // The error is the same every time; evaluating it again only costs time.
            scene.reference = None;
        }
        let mut sim = Simulation::new(scene)?;
        let summary = match sim.run(&RunOptions::default()) {
            Ok(s) => s,
            Err(Error::NonFinite(m)) => {
                point.rel_l2 = f64::INFINITY;
                point.note = format!("non-finite: {m}");
                return Ok(point);
            }
            Err(e) => return Err(e),
        };
        if r == 0 {
            point.rel_l2 = summary.error.map_or(f64::NAN, |e| e.rel_l2);
            point.unknowns = summary.unknowns;
            point.nnz = summary.nnz;
            point.steps = summary.steps;
            point.dx = sim.arrangement.dx;
        }
        step_times.push(summary.step_s);
        build_times.push(summary.build_s);
    }
    point.repeats = step_times.len();
    point.step_s = median(&mut step_times);
    point.build_s = median(&mut build_times);
    Ok(point)
}

/// Which points lie on the Pareto front of (time, error): no other point is at least
/// as fast and at least as accurate and strictly better in one. Points with a
/// non-finite coordinate are never on it.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    points
        .iter()
        .map(|p| {
            ok(p)
                && !points
                    .iter()
                    .any(|q| ok(q) && q.0 <= p.0 && q.1 <= p.1 && (q.0 < p.0 || q.1 < p.1))
        })
        .collect()
}

/// The CSV header of [`sweep_csv`].
pub const SWEEP_CSV_HEADER: &str = "scene,solver,kernel,b,b_over_dx,ppw,dx,courant,unknowns,\
nnz,steps,rel_l2,step_s,build_s,repeats,active_set,note";

/// The points as CSV; a note holding a comma, a quote or a line break is quoted.
pub fn sweep_csv(points: &[SweepPoint]) -> String {
    let header: Vec<&str> = SWEEP_CSV_HEADER.split(',').collect();
    crate::io::csv_text(
        &header,
        points.iter().map(|p| {
            [
                p.scene.clone(),
                p.solver.clone(),
                p.kernel.clone(),
                p.b.clone(),
                format!("{:.6}", p.b_over_dx),
                p.ppw.to_string(),
                format!("{:.6e}", p.dx),
                p.courant.to_string(),
                p.unknowns.to_string(),
                p.nnz.to_string(),
                p.steps.to_string(),
                format!("{:.6e}", p.rel_l2),
                format!("{:.6e}", p.step_s),
                format!("{:.6e}", p.build_s),
                p.repeats.to_string(),
                p.active_set.to_string(),
                p.note.clone(),
            ]
        }),
    )
}

/// Reads CSV written by [`sweep_csv`] (for merging runs of different scenes). `path`
/// names the file in errors, which give the line and the reason.
pub fn parse_sweep_csv(path: &Path, text: &str) -> Result<Vec<SweepPoint>> {
    let mut lines = CsvLines::new(path, text.as_bytes(), &csv_reader_builder(), usize::MAX);
    let header = match lines.next_record()? {
        Some((_, h)) if h.iter().eq(SWEEP_CSV_HEADER.split(',')) => h.clone(),
        _ => {
            return Err(Error::bad_file(
                path,
                format!("line 1: not a sweep CSV (the header is not `{SWEEP_CSV_HEADER}`)"),
            ))
        }
    };
    let mut points = Vec::new();
    while let Some((line, row)) = lines.next_record()? {
        points.push(deserialize_record(path, line, row, &header)?);
    }
    Ok(points)
}

/// Which points a Pareto figure draws, and how it styles them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParetoFigure {
    /// Every sph-op setting and MEEP at one Courant fraction: colour by b, solid
    /// lines for the first kernel and dashed for the others, MEEP in black.
    Settings {
        /// The Courant fraction drawn.
        courant: f64,
    },
    /// One sph-op setting (kernel, b) and MEEP at every Courant fraction present:
    /// colour by Courant fraction, sph-op solid, MEEP dashed.
    Courant {
        /// Kernel name of the sph-op setting.
        kernel: &'static str,
        /// b label of the sph-op setting.
        b: &'static str,
    },
}

/// Error against stepping time, log–log: one line per solver setting through its ppw
/// values, and the Pareto front of the drawn sph-op points circled in black.
pub fn pareto_plot(points: &[SweepPoint], title: &str, figure: ParetoFigure) -> LinePlot {
    let mut plot = LinePlot::new(
        title,
        "median wall time of the time stepping (s)",
        "relative L2 error",
    )
    .log_x(true)
    .log_y(true);
    let drawn: Vec<&SweepPoint> = points
        .iter()
        .filter(|p| p.step_s.is_finite() && p.rel_l2.is_finite())
        .filter(|p| match figure {
            ParetoFigure::Settings { courant } => p.courant == courant,
            ParetoFigure::Courant { kernel, b } => {
                p.solver == "meep" || (p.kernel == kernel && p.b == b)
            }
        })
        .collect();
    // Series keys in order of first appearance.
    let key = |p: &SweepPoint| {
        (
            p.solver.clone(),
            p.kernel.clone(),
            p.b.clone(),
            p.courant,
            p.active_set,
        )
    };
    let mut keys = Vec::new();
    for p in &drawn {
        let k = key(p);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut kernels: Vec<String> = Vec::new();
    let mut bs: Vec<String> = Vec::new();
    let mut qs: Vec<f64> = Vec::new();
    for k in &keys {
        if k.0 != "meep" {
            if !kernels.contains(&k.1) {
                kernels.push(k.1.clone());
            }
            // Colour per b, and a colour of its own for a run without the active set.
            let bk = format!("{}{}", k.2, if k.4 { "" } else { " (every row)" });
            if !bs.contains(&bk) {
                bs.push(bk);
            }
        }
        if !qs.contains(&k.3) {
            qs.push(k.3);
        }
    }
    qs.sort_by(f64::total_cmp);
    for k in &keys {
        let mut sel: Vec<&&SweepPoint> = drawn.iter().filter(|p| key(p) == *k).collect();
        sel.sort_by(|a, b| a.ppw.total_cmp(&b.ppw));
        let meep = k.0 == "meep";
        let full = if !meep && !k.4 { " (every row)" } else { "" };
        let qi = qs.iter().position(|&q| q == k.3).unwrap_or(0);
        let (name, color, style) = match figure {
            ParetoFigure::Settings { .. } => {
                if meep {
                    ("MEEP (Yee FDTD)".to_string(), [0, 0, 0], SeriesStyle::Line)
                } else {
                    let bk = format!("{}{full}", k.2);
                    let bi = bs.iter().position(|b| *b == bk).unwrap_or(0);
                    let ki = kernels.iter().position(|x| *x == k.1).unwrap_or(0);
                    (
                        format!("{} b={}{full}", k.1, k.2),
                        palette(bi % 7),
                        if ki == 0 {
                            SeriesStyle::Line
                        } else {
                            SeriesStyle::Dashed
                        },
                    )
                }
            }
            ParetoFigure::Courant { .. } => {
                if meep {
                    (
                        format!("MEEP (Yee FDTD), dt as q = {}", k.3),
                        palette(qi % 7),
                        SeriesStyle::Dashed,
                    )
                } else {
                    (
                        format!("{} b={} q={}{full}", k.1, k.2, k.3),
                        palette(qi % 7),
                        SeriesStyle::Line,
                    )
                }
            }
        };
        let (x, y): (Vec<f64>, Vec<f64>) = sel.iter().map(|p| (p.step_s, p.rel_l2)).unzip();
        plot = plot.series(Series::new(name, x.clone(), y.clone(), style).color(color));
        plot = plot.series(Series::points("", x, y).color(color));
    }
    let sph: Vec<&&SweepPoint> = drawn.iter().filter(|p| p.solver == "sph-op").collect();
    let front = pareto_front(&sph.iter().map(|p| (p.step_s, p.rel_l2)).collect::<Vec<_>>());
    let (fx, fy): (Vec<f64>, Vec<f64>) = sph
        .iter()
        .zip(&front)
        .filter(|(_, &f)| f)
        .map(|(p, _)| (p.step_s, p.rel_l2))
        .unzip();
    plot.series(Series::points("sph-op Pareto front (drawn points)", fx, fy).color([0, 0, 0]))
}
