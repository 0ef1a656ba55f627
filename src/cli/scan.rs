//! `sph-op scan`.

use clap::Args;
use sph_op::kernel::KernelKind;
use sph_op::particles::Layout;
use sph_op::scan::{scan, ScanConfig, ScanResult};
use sph_op::Result;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct ScanArgs {
    /// Spatial dimension: 1, 2 or 3.
    #[arg(long, default_value_t = 1)]
    dim: usize,
    /// Kernel: cubic, gaussian, wendland-c2, wendland-c4 or quintic.
    #[arg(long, default_value = "cubic")]
    kernel: String,
    /// Truncation radius of the Gaussian in units of b.
    #[arg(long, default_value_t = 4.0, allow_hyphen_values = true)]
    sigma: f64,
    /// Arrangement: staggered (1-D), collocated, yee (2-D), same.
    #[arg(long)]
    layout: Option<String>,
    /// First b/Δx.
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    from: f64,
    /// Last b/Δx.
    #[arg(long, default_value_t = 1.5, allow_hyphen_values = true)]
    to: f64,
    /// Sample spacing of b/Δx.
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    step: f64,
    /// A condition holds where its max interior residual is at most this.
    #[arg(long, default_value_t = 1e-2, allow_hyphen_values = true)]
    tol: f64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write every sample (interior and boundary residuals) to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Also draw the residuals against b/Δx (log scale), the admissible (9) intervals
    /// and the roots to this PNG file.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

pub fn run(a: ScanArgs) -> Result<()> {
    KernelKind::parse(&a.kernel, sph_op::kernel::MAX_SIGMA, "--kernel")?;
    let kernel = KernelKind::parse(&a.kernel, a.sigma, "--sigma")?;
    if let Some(p) = &a.plot {
        sph_op::plot::check_png_path(p, "--plot")?;
    }
    if let Some(p) = &a.csv {
        sph_op::io::check_output_file(p).map_err(|e| sph_op::Error::arg("--csv", e.to_string()))?;
        if let Some(q) = &a.plot {
            if p == q {
                return Err(sph_op::Error::arg("--csv", "is the same file as --plot"));
            }
        }
    }
    let layout = match &a.layout {
        Some(l) => Layout::parse(l, "--layout")?,
        None if a.dim >= 2 => Layout::Yee,
        None => Layout::Staggered,
    };
    let config = ScanConfig {
        dim: a.dim,
        kernel,
        layout,
        from: a.from,
        to: a.to,
        step: a.step,
        tol: a.tol,
    };
    config.validate()?;
    let result = scan(&config)?;
    if let Some(path) = &a.csv {
        write_csv(&result, path)?;
    }
    if let Some(path) = &a.plot {
        let title = format!(
            "Consistency scan: {}-D, {} kernel, {} layout",
            config.dim,
            config.kernel.name(),
            config.layout.name()
        );
        sph_op::plot::scan_figure(&result, &title, path)?;
    }
    if a.json {
        println!("{}", to_json(&result));
    } else {
        print_table(&result);
    }
    Ok(())
}

/// The JSON object with exactly the documented keys.
pub fn to_json(r: &ScanResult) -> serde_json::Value {
    serde_json::json!({
        "dim": r.config.dim,
        "kernel": r.config.kernel.name(),
        "layout": r.config.layout.name(),
        "tol": r.config.tol,
        "samples": r.samples,
        "intervals": r.intervals,
        "roots": r.roots,
    })
}

fn write_csv(r: &ScanResult, path: &Path) -> Result<()> {
    let header = [
        "b_over_dx",
        "order0_interior",
        "grad0_interior",
        "grad1_interior",
        "order0_boundary",
        "grad0_boundary",
        "grad1_boundary",
        "grad1_diagonal_signed",
    ];
    let rows = r.samples.iter().map(|s| {
        [
            s.b_over_dx.to_string(),
            format!("{:e}", s.order0),
            format!("{:e}", s.grad0),
            format!("{:e}", s.grad1),
            format!("{:e}", s.order0_boundary),
            format!("{:e}", s.grad0_boundary),
            format!("{:e}", s.grad1_boundary),
            format!("{:e}", s.diagonal),
        ]
    });
    sph_op::io::write_csv_atomic(path, &header, rows)
}

fn print_table(r: &ScanResult) {
    let c = &r.config;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "consistency scan: {}-D, kernel {}, layout {}, tolerance {:e}",
        c.dim,
        c.kernel.name(),
        c.layout.name(),
        c.tol
    );
    let _ = writeln!(
        out,
        "{:>8}  {:>10} {:>10} {:>10}   {:>10} {:>10} {:>10}",
        "b/dx", "(7) int", "(8) int", "(9) int", "(7) bnd", "(8) bnd", "(9) bnd"
    );
    for s in &r.samples {
        let _ = writeln!(
            out,
            "{:>8.4}  {:>10.3e} {:>10.3e} {:>10.3e}   {:>10.3e} {:>10.3e} {:>10.3e}",
            s.b_over_dx,
            s.order0,
            s.grad0,
            s.grad1,
            s.order0_boundary,
            s.grad0_boundary,
            s.grad1_boundary
        );
    }
    let fmt = |v: &[[f64; 2]]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.iter()
                .map(|[a, b]| format!("[{a:.4}, {b:.4}]"))
                .collect::<Vec<_>>()
                .join(" ")
        }
    };
    let _ = writeln!(out, "admissible b/dx at tol {:e} (interior rows):", c.tol);
    let _ = writeln!(out, "  (7) order 0    : {}", fmt(&r.intervals.order0));
    let _ = writeln!(out, "  (8) gradient 0 : {}", fmt(&r.intervals.grad0));
    let _ = writeln!(out, "  (9) gradient 1 : {}", fmt(&r.intervals.grad1));
    let roots: Vec<String> = r.roots.grad1.iter().map(|x| format!("{x:.6}")).collect();
    let _ = writeln!(
        out,
        "roots of the (9) residual: {}",
        if roots.is_empty() {
            "none".into()
        } else {
            roots.join(", ")
        }
    );
}
