//! The pictures a run leaves in `<run>/plots/`: the last fields of each snapshot
//! component (`<C>.png`) and the probe traces (`probes.png`).
//!
//! A component is drawn as `sph-op plot` draws its last snapshot
//! ([`super::snapshot_figure`]): a map with a colour bar for a 2-D run (with the
//! outlines of the scene's `[[object]]`s) or for the `output.slice` of a 3-D run (with
//! the outlines of the objects' sections by the slice plane), a
//! line plot for a 1-D run (the objects' faces as vertical markers) or for a 2-D slice.
//! A 3-D run without a slice is drawn on the mid plane of its domain (z = centre, the
//! particles within Δx/2 of it, as MEEP's `plot2D` draws the cell's centre plane). The
//! fields drawn are the run's final ones, which are also its last snapshot (the last
//! step always writes one).

use super::color::palette;
use super::series::Series;
use super::snapshot_figure::{snapshot_figure, SnapshotFigure};
use super::LinePlot;
use crate::error::{Error, Result};
use crate::geometry::{outline, section, Shape};
use crate::simulation::{read_probe_traces, Simulation, PLOTS_FOLDER};
use rayon::prelude::*;
use std::path::Path;

/// Width and height of a field map (px).
const MAP_SIZE: u32 = 900;
/// Width and height of a line plot (px).
const LINE_SIZE: (u32, u32) = (1000, 600);
/// Points per probe trace drawn (beyond them the trace keeps its envelope).
const TRACE_POINTS: usize = 4000;

/// Writes the pictures of the finished run `sim` into `run_dir/plots/`; returns their
/// paths relative to `run_dir`.
///
/// # Errors
/// An object whose shape cannot be built, an unreadable `probes.csv`, or a PNG that
/// cannot be written.
pub fn write_run_figures(sim: &Simulation, run_dir: &Path) -> Result<Vec<String>> {
    let plots = run_dir.join(PLOTS_FOLDER);
    std::fs::create_dir_all(&plots).map_err(|e| Error::io(&plots, e))?;
    let scene = &sim.scene;
    let dim = scene.dim();
    let names: Vec<&str> = (0..dim)
        .map(|a| crate::maxwell::axis_name(dim, a))
        .collect();
    let shapes = crate::scene::object_shapes(scene)?;
    let (lo, hi) = scene.bounds();
    // The plane a 3-D run is drawn on: its output.slice, else z = centre.
    let plane = match &scene.output.slice {
        Some(s) => Some((crate::scene::slice_axis(scene, s)?, s.position)),
        None if dim == 3 => Some((2, 0.5 * (lo[2] + hi[2]))),
        None => None,
    };
    let step = sim.stepper.steps();
    // One picture per component, drawn in parallel (each is independent).
    let drawn: Vec<Option<String>> = sim
        .snapshot_components()
        .par_iter()
        .map(|&c| -> Result<Option<String>> {
            // The particles on the plane (a 3-D run without `output.slice` is drawn on
            // its mid plane z = centre), else every particle.
            let slice = match plane {
                Some((axis, position)) => sim.layer_indices(c, axis, position),
                None => sim.slice_indices(c),
            };
            let blk = sim.stepper.block(c).expect("component");
            let set = &sim.arrangement.sets[blk.set];
            let (field, t) = if c.is_electric() {
                (sim.stepper.e(), sim.stepper.time_e())
            } else {
                (sim.stepper.h(), sim.stepper.time_h())
            };
            let all = &field[blk.offset..blk.offset + blk.len];
            let (axes, values): (Vec<Vec<f64>>, Vec<f64>) = match &slice {
                Some(idx) => (
                    (0..dim)
                        .map(|a| idx.iter().map(|&i| set.axis(a)[i]).collect())
                        .collect(),
                    idx.iter().map(|&i| all[i]).collect(),
                ),
                None => (
                    (0..dim).map(|a| set.axis(a).to_vec()).collect(),
                    all.to_vec(),
                ),
            };
            if values.is_empty() {
                return Ok(None);
            }
            let title = format!("{} at step {step}, t = {t:.4e} s", c.name());
            let figure = match snapshot_figure(&title, c.name(), &names, &axes, &values)? {
                SnapshotFigure::Map(m) if dim == 2 && !shapes.is_empty() => {
                    let paths = shapes
                        .iter()
                        .flat_map(|s| outline(s, [lo[0], lo[1]], [hi[0], hi[1]]))
                        .map(|p| p.into_iter().map(|q| (q[0], q[1])).collect())
                        .collect();
                    SnapshotFigure::Map(m.outlines(paths))
                }
                SnapshotFigure::Map(m) if dim == 3 && !shapes.is_empty() => {
                    let (axis, position) = plane.expect("3-D runs are drawn on a plane");
                    // The map's axes: the other two, ascending (as `section` gives them).
                    let (u, v) = match axis {
                        0 => (1, 2),
                        1 => (0, 2),
                        _ => (0, 1),
                    };
                    let paths = shapes
                        .iter()
                        .filter_map(|s| section(s, axis, position))
                        .flat_map(|s| outline(&s, [lo[u], lo[v]], [hi[u], hi[v]]))
                        .map(|p| p.into_iter().map(|q| (q[0], q[1])).collect())
                        .collect();
                    SnapshotFigure::Map(m.outlines(paths))
                }
                SnapshotFigure::Line(l) if dim == 1 && !shapes.is_empty() => {
                    let faces = object_faces(&shapes, lo[0], hi[0]);
                    SnapshotFigure::Line(l.markers("object faces", &faces, palette(7)))
                }
                other => other,
            };
            let file = format!("{PLOTS_FOLDER}/{}.png", c.name());
            let (w, h) = match figure {
                SnapshotFigure::Map(_) => (MAP_SIZE, MAP_SIZE),
                SnapshotFigure::Line(_) => LINE_SIZE,
            };
            figure.render_png(&run_dir.join(&file), w, h)?;
            Ok(Some(file))
        })
        .collect::<Result<_>>()?;
    let mut files: Vec<String> = drawn.into_iter().flatten().collect();
    if !sim.probes.is_empty() {
        let traces =
            read_probe_traces(&run_dir.join("probes.csv"), sim.probes.len(), TRACE_POINTS)?;
        if traces.iter().any(|t| !t.t.is_empty()) {
            let plot = sim.probes.iter().zip(traces).fold(
                LinePlot::new("probe traces", "t (s)", "field"),
                |plot, (p, tr)| plot.series(Series::line(p.name.clone(), tr.t, tr.v)),
            );
            let file = format!("{PLOTS_FOLDER}/probes.png");
            plot.render_png(&run_dir.join(&file), LINE_SIZE.0, LINE_SIZE.1)?;
            files.push(file);
        }
    }
    Ok(files)
}

/// The coordinates in `[lo, hi]` of the faces of 1-D objects (slab ends, half-line
/// ends).
fn object_faces(shapes: &[Shape], lo: f64, hi: f64) -> Vec<f64> {
    shapes
        .iter()
        .flat_map(|s| match s {
            Shape::Rectangle { lo: a, hi: b } => vec![a[0], b[0]],
            Shape::HalfSpace { point, .. } => vec![point[0]],
            _ => Vec::new(),
        })
        .filter(|z| z.is_finite() && *z >= lo && *z <= hi)
        .collect()
}
