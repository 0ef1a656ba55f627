//! `sph-op plot`: a PNG of one snapshot of a run folder (a 2-D run, or a 3-D run with
//! `output.slice`).

use clap::Args;
use sph_op::io::read_npy_f64;
use sph_op::plot::FieldMap;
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

/// Number of distinct values of `v` (to within a millionth of its span): the grid
/// size that puts one lattice particle in each cell.
fn distinct(v: &[f64]) -> usize {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    let tol = 1e-6 * (hi - lo).max(f64::MIN_POSITIVE);
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s.dedup_by(|a, b| (*a - *b).abs() <= tol);
    s.len()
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
        [n, d] => (n, d),
        _ => {
            return Err(Error::bad_file(
                &coords_path,
                "expected an N × dim coordinate array",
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
    let names = ["x", "y", "z"];
    // The two axes of the picture: in 3-D the one the particles spread least along
    // (the slice normal) is dropped.
    let (u, v) = match dim {
        2 => (0, 1),
        3 => {
            let counts: Vec<usize> = axis.iter().map(|c| distinct(c)).collect();
            if counts.iter().all(|&k| k > 1) {
                return Err(Error::arg(
                    "run",
                    "a 3-D snapshot of every particle has no plane to draw: run the scene \
                     with output.slice = { axis = \"z\", position = ... }",
                ));
            }
            let normal = (0..3).min_by_key(|&d| counts[d]).expect("three axes");
            let rest: Vec<usize> = (0..3).filter(|&d| d != normal).collect();
            (rest[0], rest[1])
        }
        _ => {
            return Err(Error::arg(
                "run",
                "a 1-D run is a line: plot probes.csv or the snapshot values instead",
            ))
        }
    };
    let (nx, ny) = (distinct(&axis[u]).min(4000), distinct(&axis[v]).min(4000));
    let title = format!("{} at step {step}", c.name());
    let map = FieldMap::from_points(title, &axis[u], &axis[v], &values, nx, ny)?
        .labels(format!("{} (m)", names[u]), format!("{} (m)", names[v]))
        .value_label(c.name());
    let out = a
        .out
        .unwrap_or_else(|| a.run.join(format!("{}_{step:06}.png", c.name())));
    sph_op::io::check_output_file(&out).map_err(|e| Error::arg("--out", e.to_string()))?;
    map.render_png(&out, a.size, a.size)?;
    println!("wrote {}", out.display());
    Ok(())
}
