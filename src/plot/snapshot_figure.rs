//! The picture of one snapshot component: a field map of a plane of particles (a 2-D
//! run, or the `output.slice` of a 3-D run), or a line plot of a line of particles (a
//! 1-D run, or the slice of a 2-D run). `sph-op plot` and the pictures `sph-op step`
//! leaves both draw through [`snapshot_figure`].

use super::field_map::FieldMap;
use super::line_plot::LinePlot;
use super::series::Series;
use crate::error::{Error, Result};
use std::path::Path;

/// Most cells per axis of a field map (the pictures are a few hundred pixels wide).
const MAX_CELLS: usize = 4000;

/// A snapshot drawn as a map or as a line.
#[derive(Debug, Clone, PartialEq)]
pub enum SnapshotFigure {
    /// A plane of particles.
    Map(FieldMap),
    /// A line of particles, values against the coordinate along it.
    Line(LinePlot),
}

impl SnapshotFigure {
    /// Renders to a PNG of `width × height` pixels, written atomically.
    pub fn render_png(&self, path: &Path, width: u32, height: u32) -> Result<()> {
        match self {
            SnapshotFigure::Map(m) => m.render_png(path, width, height),
            SnapshotFigure::Line(l) => l.render_png(path, width, height),
        }
    }
}

/// Number of distinct values of `v` (to within a millionth of its span): the grid
/// size that puts one lattice particle in each cell.
pub fn distinct_values(v: &[f64]) -> usize {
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

/// The figure of `values` at the particles whose coordinates along the scene's axes
/// are `axes` (one vector per axis, named `axis_names`), titled `title`, the values
/// labelled `value_label`.
///
/// The axes along which the particles do not spread (one distinct value: the normal
/// of a slice) are dropped. Two axes left give a map with one cell per distinct coordinate (at most 4000 per
/// axis), one axis a line plot.
///
/// # Errors
/// A 3-D snapshot of every particle (no plane to draw), no particle, or lengths that
/// disagree.
pub fn snapshot_figure(
    title: &str,
    value_label: &str,
    axis_names: &[&str],
    axes: &[Vec<f64>],
    values: &[f64],
) -> Result<SnapshotFigure> {
    if values.is_empty() || axes.iter().any(|a| a.len() != values.len()) {
        return Err(Error::arg(
            "snapshot",
            format!(
                "{} values for coordinates of {:?} particles",
                values.len(),
                axes.iter().map(Vec::len).collect::<Vec<_>>()
            ),
        ));
    }
    let counts: Vec<usize> = axes.iter().map(|a| distinct_values(a)).collect();
    let kept: Vec<usize> = (0..axes.len()).filter(|&d| counts[d] > 1).collect();
    if kept.len() == 3 {
        return Err(Error::arg(
            "run",
            "a 3-D snapshot of every particle has no plane to draw: run the scene with \
             output.slice = { axis = \"z\", position = ... }",
        ));
    }
    match kept[..] {
        [u, v] => {
            let (nx, ny) = (counts[u].min(MAX_CELLS), counts[v].min(MAX_CELLS));
            let map = FieldMap::from_points(title, &axes[u], &axes[v], values, nx, ny)?
                .labels(
                    format!("{} (m)", axis_names[u]),
                    format!("{} (m)", axis_names[v]),
                )
                .value_label(value_label);
            Ok(SnapshotFigure::Map(map))
        }
        [u] => {
            let mut order: Vec<usize> = (0..values.len()).collect();
            order.sort_by(|&i, &j| axes[u][i].total_cmp(&axes[u][j]));
            let x = order.iter().map(|&i| axes[u][i]).collect();
            let y = order.iter().map(|&i| values[i]).collect();
            let plot = LinePlot::new(title, format!("{} (m)", axis_names[u]), value_label)
                .series(Series::line("", x, y));
            Ok(SnapshotFigure::Line(plot))
        }
        _ => Err(Error::arg(
            "snapshot",
            "every particle of the snapshot is at one point: nothing to draw",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_is_a_map_and_a_line_a_line_plot() {
        let (nx, ny) = (5, 3);
        let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
        for j in 0..ny {
            for i in 0..nx {
                x.push(i as f64);
                y.push(j as f64);
                z.push(0.5);
            }
        }
        let v: Vec<f64> = (0..nx * ny).map(|k| k as f64).collect();
        let names = ["x", "y", "z"];
        match snapshot_figure("t", "Ez", &names, &[x.clone(), y.clone(), z], &v).unwrap() {
            SnapshotFigure::Map(m) => assert_eq!(m.shape(), (nx, ny)),
            other => panic!("expected a map, got {other:?}"),
        }
        let row: Vec<f64> = vec![0.0; nx * ny];
        match snapshot_figure("t", "Ez", &names[..2], &[x, row], &v).unwrap() {
            SnapshotFigure::Line(l) => assert_eq!(l.series_list()[0].x.len(), nx * ny),
            other => panic!("expected a line, got {other:?}"),
        }
    }

    #[test]
    fn a_whole_3d_snapshot_is_refused() {
        let n = 4usize;
        let mut a = [vec![], vec![], vec![]];
        for k in 0..n * n * n {
            a[0].push((k % n) as f64);
            a[1].push((k / n % n) as f64);
            a[2].push((k / (n * n)) as f64);
        }
        let v = vec![0.0; n * n * n];
        let e = snapshot_figure("t", "Ez", &["x", "y", "z"], &a, &v).unwrap_err();
        assert!(e.to_string().contains("output.slice"), "{e}");
    }
}
