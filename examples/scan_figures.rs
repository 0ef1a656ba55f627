//! Our versions of the paper's consistency figures (Figs. 1, 2, 3, 7, 8), written to
//! `data/figures/` with a summary of the admissible intervals and roots in
//! `data/figures/scan_summary.csv`.
//!
//! ```text
//! cargo run --release --example scan_figures
//! ```
//!
//! Every figure is a sweep of b/Δx from 0.2 to 1.5 in steps of 0.005 on a lattice patch
//! (`sph_op::scan::scan`), residuals as max |·| over interior rows (solid) and boundary
//! rows (dashed), tolerance 1e-2. 1-D uses the staggered layout; the 2-D figures come
//! once per layout (collocated, yee, same).
//!
//! | file | paper | content |
//! |---|---|---|
//! | `fig1_cubic_1d.png` | Fig. 1 | (7), cubic B-spline, 1-D |
//! | `fig2_gaussian_1d.png` | Fig. 2 | (7), Gaussian (σ = 4), 1-D |
//! | `fig3_derivatives_1d.png` | Fig. 3 | (9), both kernels, 1-D |
//! | `fig7_cubic_<layout>.png` | Fig. 7 | (8) = (16) and (9) = (17)+(18), cubic, 2-D |
//! | `fig8_gaussian_<layout>.png` | Fig. 8 | the same for the Gaussian |

use sph_op::kernel::KernelKind;
use sph_op::particles::Layout;
use sph_op::plot::{condition_color, palette, Condition, Rgb, ScanPlot};
use sph_op::scan::{scan, ScanConfig, ScanResult};
use sph_op::{Error, Result};
use std::path::{Path, PathBuf};

const FROM: f64 = 0.2;
const TO: f64 = 1.5;
const STEP: f64 = 0.005;
const TOL: f64 = 1e-2;
const ROOT_COLOR: Rgb = [60, 60, 60];

/// One row of `scan_summary.csv`.
struct Row {
    figure: String,
    result_index: usize,
    condition: Condition,
}

fn sweep(dim: usize, kernel: KernelKind, layout: Layout) -> Result<ScanResult> {
    scan(&ScanConfig {
        dim,
        kernel,
        layout,
        from: FROM,
        to: TO,
        step: STEP,
        tol: TOL,
    })
}

fn kernel_title(k: KernelKind) -> &'static str {
    match k {
        KernelKind::Cubic => "cubic B-spline",
        KernelKind::Gaussian { .. } => "Gaussian σ = 4",
        KernelKind::WendlandC2 => "Wendland C2",
        KernelKind::WendlandC4 => "Wendland C4",
        KernelKind::Quintic => "quintic B-spline",
    }
}

/// Figs. 1 and 2: condition (7) in 1-D.
fn order0_figure(r: &ScanResult, fig: u32, path: &Path) -> Result<()> {
    let c = Condition::Order0;
    let color = condition_color(c);
    ScanPlot::new(format!(
        "Fig. {fig} (ours): condition (7), {}, 1-D {}, tol {TOL:e}",
        kernel_title(r.config.kernel),
        r.config.layout.name()
    ))
    .admissible(r, c, "admissible (7)", color)
    .residual(r, c, format!("{} interior", c.label()), color)
    .boundary_residual(r, c, "(7) boundary", color)
    .tolerance(TOL)
    .render_png(path)
}

/// Fig. 3: condition (9) for both kernels in 1-D.
fn grad1_both_figure(cubic: &ScanResult, gauss: &ScanResult, path: &Path) -> Result<()> {
    let c = Condition::Grad1;
    let (cc, cg) = (palette(1), palette(0));
    ScanPlot::new(format!(
        "Fig. 3 (ours): condition (9), both kernels, 1-D staggered, tol {TOL:e}"
    ))
    .admissible_band(
        cubic,
        c,
        "admissible (9), cubic (upper half)",
        cc,
        [0.5, 1.0],
    )
    .admissible_band(
        gauss,
        c,
        "admissible (9), Gaussian (lower half)",
        cg,
        [0.0, 0.5],
    )
    .residual(cubic, c, "(9) interior, cubic (dBk)", cc)
    .residual(gauss, c, "(9) interior, Gaussian (dGk)", cg)
    .roots(cubic, "roots of signed (9), cubic", cc)
    .roots(gauss, "roots of signed (9), Gaussian", cg)
    .tolerance(TOL)
    .render_png(path)
}

/// Figs. 7 and 8: conditions (8) and (9) in 2-D for one layout.
fn grad_figure(r: &ScanResult, fig: u32, path: &Path) -> Result<()> {
    let (c8, c9) = (Condition::Grad0, Condition::Grad1);
    ScanPlot::new(format!(
        "Fig. {fig} (ours): (8) and (9), {}, 2-D {}, tol {TOL:e}",
        kernel_title(r.config.kernel),
        r.config.layout.name()
    ))
    .admissible(r, c9, "admissible (9)", condition_color(c9))
    .residual(
        r,
        c8,
        format!("{} interior", c8.label()),
        condition_color(c8),
    )
    .residual(
        r,
        c9,
        format!("{} interior", c9.label()),
        condition_color(c9),
    )
    .boundary_residual(r, c9, "(9) boundary", condition_color(c9))
    .roots(r, "roots of signed (9)", ROOT_COLOR)
    .tolerance(TOL)
    .render_png(path)
}

fn intervals_text(v: &[[f64; 2]]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.iter()
            .map(|[a, b]| format!("[{a:.4}, {b:.4}]"))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

fn roots_text(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.6}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() -> Result<()> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/figures");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let cubic = KernelKind::Cubic;
    let gauss = KernelKind::Gaussian { sigma: 4.0 };

    let mut results: Vec<ScanResult> = Vec::new();
    let mut rows: Vec<Row> = Vec::new();
    let mut run = |dim, kernel, layout| -> Result<usize> {
        eprintln!(
            "scanning {dim}-D {} {} …",
            kernel_title(kernel),
            Layout::name(layout)
        );
        results.push(sweep(dim, kernel, layout)?);
        Ok(results.len() - 1)
    };

    let c1 = run(1, cubic, Layout::Staggered)?;
    let g1 = run(1, gauss, Layout::Staggered)?;
    let mut two_d = Vec::new();
    for layout in [Layout::Collocated, Layout::Yee, Layout::Same] {
        two_d.push((7, run(2, cubic, layout)?));
        two_d.push((8, run(2, gauss, layout)?));
    }

    let write = |name: &str| dir.join(name);
    order0_figure(&results[c1], 1, &write("fig1_cubic_1d.png"))?;
    rows.push(Row {
        figure: "fig1_cubic_1d".into(),
        result_index: c1,
        condition: Condition::Order0,
    });
    order0_figure(&results[g1], 2, &write("fig2_gaussian_1d.png"))?;
    rows.push(Row {
        figure: "fig2_gaussian_1d".into(),
        result_index: g1,
        condition: Condition::Order0,
    });
    grad1_both_figure(
        &results[c1],
        &results[g1],
        &write("fig3_derivatives_1d.png"),
    )?;
    for k in [c1, g1] {
        rows.push(Row {
            figure: "fig3_derivatives_1d".into(),
            result_index: k,
            condition: Condition::Grad1,
        });
    }
    for &(fig, k) in &two_d {
        let r = &results[k];
        let kernel = if fig == 7 { "cubic" } else { "gaussian" };
        let name = format!("fig{fig}_{kernel}_{}", r.config.layout.name());
        grad_figure(r, fig, &write(&format!("{name}.png")))?;
        for condition in [Condition::Grad0, Condition::Grad1] {
            rows.push(Row {
                figure: name.clone(),
                result_index: k,
                condition,
            });
        }
    }

    let header = [
        "figure",
        "dim",
        "kernel",
        "layout",
        "condition",
        "intervals",
        "roots",
    ];
    let csv = sph_op::io::csv_text(
        &header,
        rows.iter().map(|row| {
            let r = &results[row.result_index];
            let roots = if row.condition == Condition::Grad1 {
                roots_text(&r.roots.grad1)
            } else {
                String::new()
            };
            [
                row.figure.to_string(),
                r.config.dim.to_string(),
                r.config.kernel.name().to_string(),
                r.config.layout.name().to_string(),
                row.condition.number().to_string(),
                intervals_text(row.condition.intervals(r)),
                roots,
            ]
        }),
    );
    let summary = dir.join("scan_summary.csv");
    sph_op::io::write_atomic(&summary, csv.as_bytes())?;
    print!("{csv}");
    eprintln!("figures and {} written", summary.display());
    Ok(())
}
