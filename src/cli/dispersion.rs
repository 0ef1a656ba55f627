//! `sph-op dispersion`: numerical phase velocity of the lattice operators against
//! particles per wavelength.

use clap::Args;
use sph_op::analysis::{BSpec, Geometry, LatticeSymbol};
use sph_op::kernel::KernelKind;
use sph_op::plot::{palette, LinePlot, Series, SeriesStyle};
use sph_op::{Error, Result};
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct DispersionArgs {
    /// Geometry: 1d-staggered, 1d-same, tmz-yee, tmz-collocated, tmz-same.
    #[arg(long, default_value = "1d-staggered")]
    geometry: String,
    /// Kernels, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "cubic,gaussian")]
    kernels: Vec<String>,
    /// Truncation radius of the Gaussian in units of b.
    #[arg(long, default_value_t = 4.0)]
    sigma: f64,
    /// Smoothing lengths b/Δx: numbers, `auto`, `rootN`.
    #[arg(long, value_delimiter = ',', default_value = "auto,root2,0.6,0.92,1.2")]
    b: Vec<String>,
    /// dt as a fraction of the lattice dt_max (leapfrog curves).
    #[arg(long, default_value_t = 0.9)]
    courant: f64,
    /// Propagation direction in degrees from the x axis (2-D only).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    direction: f64,
    /// Smallest particles per wavelength plotted.
    #[arg(long, default_value_t = 2.5)]
    ppw_min: f64,
    /// Largest particles per wavelength plotted.
    #[arg(long, default_value_t = 100.0)]
    ppw_max: f64,
    /// Also mark the semi-discrete (exact-in-time) errors with dots.
    #[arg(long)]
    semi: bool,
    /// Draw |v_p/c − 1| against ppw (log–log) to this PNG file.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Draw the semi-discrete dispersion relation ω(k)·Δx/c against |k|·Δx along the
    /// direction, to the edge of the Brillouin zone, to this PNG file (a branch that
    /// turns down at large k has slow, spurious grid-scale waves).
    #[arg(long, value_name = "FILE.png")]
    branch: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

const TABLE_PPW: [f64; 5] = [5.0, 10.0, 20.0, 40.0, 80.0];

pub fn run(a: DispersionArgs) -> Result<()> {
    let geometry = Geometry::parse(&a.geometry, "--geometry")?;
    if geometry.polarization == sph_op::particles::Polarization::TEz {
        return Err(Error::arg("--geometry", "1-D and TMz only"));
    }
    if !(a.courant > 0.0 && a.courant <= 1.0) {
        return Err(Error::arg("--courant", "must be in (0, 1]"));
    }
    if !(a.ppw_min >= 2.0 && a.ppw_max > a.ppw_min) {
        return Err(Error::arg("--ppw-min", "need 2 ≤ ppw-min < ppw-max"));
    }
    if !a.direction.is_finite() {
        return Err(Error::arg(
            "--direction",
            format!("must be a finite angle in degrees, got {}", a.direction),
        ));
    }
    if !(a.ppw_min.is_finite() && a.ppw_max.is_finite() && a.ppw_max <= 1e6) {
        return Err(Error::arg("--ppw-max", "must be a finite number ≤ 1e6"));
    }
    for (p, flag) in [(&a.plot, "--plot"), (&a.branch, "--branch")] {
        if let Some(p) = p {
            sph_op::plot::check_png_path(p, flag)?;
        }
    }
    if let (Some(p), Some(q)) = (&a.plot, &a.branch) {
        if p == q {
            return Err(Error::arg("--branch", "is the same file as --plot"));
        }
    }
    let theta = a.direction.to_radians();
    let mut kernels = Vec::new();
    for k in a.kernels.iter().map(|s| s.trim()) {
        KernelKind::parse(k, sph_op::kernel::MAX_SIGMA, "--kernels")?;
        kernels.push(KernelKind::parse(k, a.sigma, "--sigma")?);
    }
    let mut bs = Vec::new();
    for b in a.b.iter().map(|s| s.trim()) {
        bs.push(BSpec::parse(b, "--b")?);
    }
    let n = 200;
    let ppw: Vec<f64> = (0..n)
        .map(|i| a.ppw_min * (a.ppw_max / a.ppw_min).powf(i as f64 / (n - 1) as f64))
        .collect();
    let title = format!(
        "Phase velocity error, {}{}, leapfrog at {} dt_max",
        geometry.name(),
        if geometry.dim() == 2 {
            format!(", {}° from x", a.direction)
        } else {
            String::new()
        },
        a.courant
    );
    let mut plot = LinePlot::new(title, "particles per wavelength", "|v_phase / c − 1|")
        .log_x(true)
        .log_y(true)
        .log_floor(1e-9);
    let kedge = if geometry.dim() == 2 {
        // Edge of the zone [−π, π]² along the direction.
        std::f64::consts::PI / theta.cos().abs().max(theta.sin().abs())
    } else {
        std::f64::consts::PI
    };
    let kk: Vec<f64> = (0..=200).map(|i| kedge * i as f64 / 200.0).collect();
    let mut branch = LinePlot::new(
        format!(
            "Dispersion relation, {}{} (semi-discrete)",
            geometry.name(),
            if geometry.dim() == 2 {
                format!(", {}° from x", a.direction)
            } else {
                String::new()
            }
        ),
        "|k| Δx",
        "ω Δx / c",
    )
    .series(Series::line("exact ω = c|k|", kk.clone(), kk.clone()).color([0, 0, 0]));
    let mut report = Vec::new();
    let mut out = std::io::stdout().lock();
    if !a.json {
        let _ = writeln!(
            out,
            "{} (direction {}°), leapfrog at {} × lattice dt_max; v_p/c − 1 at ppw:",
            geometry.name(),
            a.direction,
            a.courant
        );
        let _ = writeln!(
            out,
            "{:<9} {:<6} {:>9} {:>11} {}",
            "kernel",
            "b",
            "b/dx",
            "c dt_max/dx",
            TABLE_PPW
                .iter()
                .map(|p| format!("{:>12}", format!("ppw={p}")))
                .collect::<String>()
        );
    }
    // Colour by b, line style by kernel (solid for the first, dashed for the others).
    for (ki, &k) in kernels.iter().enumerate() {
        for (bi, &b) in bs.iter().enumerate() {
            let r = match b.resolve(k, geometry.layout, geometry.dim()) {
                Ok(r) => r,
                Err(e) => {
                    if !a.json {
                        let _ = writeln!(out, "{:<9} {:<6} skipped: {e}", k.name(), b.label());
                    }
                    continue;
                }
            };
            let sym = LatticeSymbol::new(geometry, k, r);
            let dt_max = sym.dt_max(65);
            let dt = a.courant * dt_max;
            let pts: Vec<_> = ppw.iter().map(|&p| sym.point(p, theta, dt)).collect();
            let table: Vec<_> = TABLE_PPW.iter().map(|&p| sym.point(p, theta, dt)).collect();
            let c = palette(bi);
            let style = if ki == 0 {
                SeriesStyle::Line
            } else {
                SeriesStyle::Dashed
            };
            let name = format!("{} b={} ({r:.3})", k.name(), b.label());
            plot = plot.series(
                Series::new(
                    name.clone(),
                    ppw.clone(),
                    pts.iter().map(|p| (p.leapfrog - 1.0).abs()).collect(),
                    style,
                )
                .color(c),
            );
            if a.semi {
                plot = plot.series(
                    Series::points(
                        "",
                        ppw.iter().step_by(10).copied().collect(),
                        pts.iter()
                            .step_by(10)
                            .map(|p| (p.semi_discrete - 1.0).abs())
                            .collect(),
                    )
                    .color(c),
                );
            }
            let omega: Vec<f64> = kk
                .iter()
                .map(|&k| {
                    let v = [k * theta.cos(), k * theta.sin()];
                    let v = if geometry.dim() == 1 { [k, 0.0] } else { v };
                    sym.s(v).re.max(0.0).sqrt() * sym.dx / sym.c
                })
                .collect();
            branch = branch.series(Series::new(name.clone(), kk.clone(), omega, style).color(c));
            let cdt = sph_op::units::C0 * dt_max / sym.dx;
            if !a.json {
                let _ = writeln!(
                    out,
                    "{:<9} {:<6} {:>9.6} {:>11.6} {}",
                    k.name(),
                    b.label(),
                    r,
                    cdt,
                    table
                        .iter()
                        .map(|p| format!("{:>12.3e}", p.leapfrog - 1.0))
                        .collect::<String>()
                );
            }
            report.push(serde_json::json!({
                "kernel": k.name(), "b": b.label(), "b_over_dx": r,
                "courant_number_max": cdt, "nnz_per_cell": sym.nnz_per_cell(),
                "table": table,
            }));
        }
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "geometry": geometry.name(), "direction_deg": a.direction,
                "courant": a.courant, "curves": report,
            }))
            .expect("json")
        );
    }
    if let Some(path) = &a.plot {
        plot.render_png(path, 1100, 700)?;
    }
    if let Some(path) = &a.branch {
        branch.render_png(path, 1100, 700)?;
    }
    Ok(())
}
