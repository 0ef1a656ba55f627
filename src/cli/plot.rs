//! `sph-op plot`: a PNG of one snapshot of a run folder (a map of a 2-D run or of the
//! `output.slice` of a 3-D run, a line plot of a 1-D run or of a 2-D slice).

use clap::Args;
use sph_op::io::read_npy_f64;
use sph_op::plot::snapshot_figure;
use sph_op::{Error, Result};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Run folder written by `sph-op step` (holds `coords_<C>.npy` and `snapshots/`).
    run: PathBuf,
    /// Component to draw.
    #[arg(long, default_value = "Ez")]
    component: String,
    /// Step of the snapshot (default: the last one written).
    #[arg(long)]
    step: Option<usize>,
    /// PNG to write (default: `<run>/<component>_<step>.png`).
    #[arg(short, long)]
    out: Option<PathBuf>,
    /// Image width and height in pixels (200 to 8000).
    #[arg(long, default_value_t = 900, value_parser = clap::value_parser!(u32).range(200..=8000))]
    size: u32,
}

/// The steps of the snapshots of component `c` in `dir`, sorted.
fn snapshot_steps(dir: &Path, c: &str) -> Result<Vec<usize>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let prefix = format!("{c}_");
    let mut steps: Vec<usize> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            name.strip_prefix(&prefix)?
                .strip_suffix(".npy")?
                .parse()
                .ok()
        })
        .collect();
    steps.sort_unstable();
    Ok(steps)
}

pub fn run(a: PlotArgs) -> Result<()> {
    let c = sph_op::particles::Component::parse(&a.component).ok_or_else(|| {
        Error::arg(
            "--component",
            format!(
                "unknown component `{}` (expected Ex, Ey, Ez, Hx, Hy or Hz)",
                a.component.escape_debug()
            ),
        )
    })?;
    let coords_path = a.run.join(format!("coords_{}.npy", c.name()));
    if !coords_path.is_file() {
        return Err(Error::arg(
            "--component",
            format!(
                "{} has no {} snapshots ({} is missing)",
                a.run.display(),
                c.name(),
                coords_path.display()
            ),
        ));
    }
    let (shape, xyz) = read_npy_f64(&coords_path)?;
    let (n, dim) = match shape[..] {
        [n, d] if (1..=3).contains(&d) => (n, d),
        _ => {
            return Err(Error::bad_file(
                &coords_path,
                "expected an N × dim coordinate array, dim 1, 2 or 3",
            ))
        }
    };
    let snaps = a.run.join("snapshots");
    let steps = snapshot_steps(&snaps, c.name())?;
    let step = match a.step {
        Some(s) if steps.contains(&s) => s,
        Some(s) => {
            return Err(Error::arg(
                "--step",
                format!(
                    "no {} snapshot at step {s} in {}",
                    c.name(),
                    snaps.display()
                ),
            ))
        }
        None => *steps.last().ok_or_else(|| {
            Error::arg(
                "run",
                format!("no {} snapshot in {}", c.name(), snaps.display()),
            )
        })?,
    };
    let field_path = snaps.join(format!("{}_{step:06}.npy", c.name()));
    let (_, values) = read_npy_f64(&field_path)?;
    if values.len() != n {
        return Err(Error::bad_file(
            &field_path,
            format!(
                "{} values for {n} particles in {}",
                values.len(),
                coords_path.display()
            ),
        ));
    }
    let axis: Vec<Vec<f64>> = (0..dim)
        .map(|d| (0..n).map(|i| xyz[i * dim + d]).collect())
        .collect();
    let names: Vec<&str> = (0..dim)
        .map(|d| sph_op::maxwell::axis_name(dim, d))
        .collect();
    let title = format!("{} at step {step}", c.name());
    let figure = snapshot_figure(&title, c.name(), &names, &axis, &values)?;
    let out = a
        .out
        .unwrap_or_else(|| a.run.join(format!("{}_{step:06}.png", c.name())));
    sph_op::io::check_output_file(&out).map_err(|e| Error::arg("--out", e.to_string()))?;
    figure.render_png(&out, a.size, a.size)?;
    println!("wrote {}", out.display());
    Ok(())
}
