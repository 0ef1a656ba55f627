//! Colour maps of a 2-D scalar field, on a regular grid or binned from particles.

use super::canvas::{blank_canvas, draw_error, write_png};
use super::color::{diverging, rgb};
use super::font::{ensure_font, FONT_FAMILY};
use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

/// Colour of cells without a value (NaN, or no particle in the cell).
const EMPTY_CELL: [u8; 3] = [200, 200, 200];
/// Width of the colour bar panel in pixels.
const BAR_PANEL: u32 = 150;

/// A scalar field on a regular `nx × ny` grid, drawn with a diverging colour map
/// symmetric about zero (blue negative, white zero, red positive) and a colour bar.
///
/// # Invariants
/// - `values.len() == nx · ny`, row-major with x fastest: `values[j · nx + i]` is the
///   cell i along x, j along y (j = 0 at the bottom).
/// - The cells tile the extents evenly: cell (i, j) spans
///   `[x0 + i·Δ, x0 + (i+1)·Δ] × …` with `Δ = (x1 − x0)/nx`.
/// - NaN values are drawn light grey ("no value"); ±∞ saturate the colour map.
/// - The colour range is `[−L, L]`, L the largest |finite value| unless fixed with
///   [`FieldMap::limit`]; values beyond it saturate.
/// - Outlines ([`FieldMap::outlines`]) are polylines in data coordinates drawn in
///   black over the cells, clipped to the map.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldMap {
    title: String,
    x_label: String,
    y_label: String,
    value_label: String,
    nx: usize,
    ny: usize,
    x_extent: (f64, f64),
    y_extent: (f64, f64),
    values: Vec<f64>,
    limit: Option<f64>,
    outlines: Vec<Vec<(f64, f64)>>,
}

impl FieldMap {
    /// A field of `nx × ny` cells tiling `x_extent × y_extent`.
    pub fn new(
        title: impl Into<String>,
        nx: usize,
        ny: usize,
        x_extent: (f64, f64),
        y_extent: (f64, f64),
        values: Vec<f64>,
    ) -> Result<Self> {
        if nx == 0 || ny == 0 {
            return Err(Error::arg("grid", format!("grid {nx}×{ny} has no cells")));
        }
        if nx.checked_mul(ny) != Some(values.len()) {
            return Err(Error::arg(
                "values",
                format!("{} values for a {nx}×{ny} grid", values.len()),
            ));
        }
        for (name, (lo, hi)) in [("x_extent", x_extent), ("y_extent", y_extent)] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::arg(
                    name,
                    format!("[{lo}, {hi}] is not an increasing finite range"),
                ));
            }
        }
        Ok(FieldMap {
            title: title.into(),
            x_label: "x".into(),
            y_label: "y".into(),
            value_label: String::new(),
            nx,
            ny,
            x_extent,
            y_extent,
            values,
            limit: None,
            outlines: Vec::new(),
        })
    }

    /// Bins scattered values (particles) onto an `nx × ny` grid by nearest cell centre.
    ///
    /// The cell centres are evenly spaced from the smallest to the largest coordinate
    /// along each axis, so particles on a lattice of `nx × ny` nodes land one per cell.
    /// A cell with several particles shows their mean; a cell with none (or only NaN
    /// values) is NaN, drawn grey. Non-finite coordinates are an error.
    pub fn from_points(
        title: impl Into<String>,
        x: &[f64],
        y: &[f64],
        values: &[f64],
        nx: usize,
        ny: usize,
    ) -> Result<Self> {
        if x.len() != y.len() || x.len() != values.len() {
            return Err(Error::arg(
                "points",
                format!(
                    "{} x, {} y and {} values: the lengths must agree",
                    x.len(),
                    y.len(),
                    values.len()
                ),
            ));
        }
        if x.is_empty() {
            return Err(Error::arg("points", "no points to plot"));
        }
        if nx == 0 || ny == 0 {
            return Err(Error::arg("grid", format!("grid {nx}×{ny} has no cells")));
        }
        if let Some(k) = (0..x.len()).find(|&k| !(x[k].is_finite() && y[k].is_finite())) {
            return Err(Error::arg(
                "points",
                format!("point {k} has a non-finite coordinate ({}, {})", x[k], y[k]),
            ));
        }
        let bx = Bins::new(x, nx);
        let by = Bins::new(y, ny);
        let mut sum = vec![0.0; nx * ny];
        let mut count = vec![0usize; nx * ny];
        for k in 0..x.len() {
            if values[k].is_nan() {
                continue;
            }
            let c = by.index(y[k]) * nx + bx.index(x[k]);
            sum[c] += values[k];
            count[c] += 1;
        }
        let grid = sum
            .iter()
            .zip(&count)
            .map(|(&s, &n)| if n == 0 { f64::NAN } else { s / n as f64 })
            .collect();
        FieldMap::new(title, nx, ny, bx.extent(), by.extent(), grid)
    }

    /// Axis labels (default "x" and "y").
    pub fn labels(mut self, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        self.x_label = x_label.into();
        self.y_label = y_label.into();
        self
    }

    /// Label of the colour bar (e.g. "Ez (V/m)").
    pub fn value_label(mut self, label: impl Into<String>) -> Self {
        self.value_label = label.into();
        self
    }

    /// Fixes the colour range to `[−limit, limit]` (must be positive; checked when
    /// rendering), e.g. to compare frames on one scale.
    pub fn limit(mut self, limit: f64) -> Self {
        self.limit = Some(limit);
        self
    }

    /// Polylines (data coordinates) drawn in black over the map, e.g. the outlines of
    /// the scene's objects ([`crate::geometry::outline`]).
    pub fn outlines(mut self, outlines: Vec<Vec<(f64, f64)>>) -> Self {
        self.outlines = outlines;
        self
    }

    /// Grid size (nx, ny).
    pub fn shape(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Cell values, row-major with x fastest.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// x and y extents.
    pub fn extents(&self) -> ((f64, f64), (f64, f64)) {
        (self.x_extent, self.y_extent)
    }

    /// The colour range half-width L.
    fn color_limit(&self) -> Result<f64> {
        match self.limit {
            Some(l) if l.is_finite() && l > 0.0 => Ok(l),
            Some(l) => Err(Error::arg(
                "limit",
                format!("colour limit must be a positive number, got {l}"),
            )),
            None => {
                let m = self
                    .values
                    .iter()
                    .filter(|v| v.is_finite())
                    .fold(0.0f64, |m, v| m.max(v.abs()));
                Ok(if m > 0.0 { m } else { 1.0 })
            }
        }
    }

    /// Renders into a `width × height` RGB buffer (row-major, 3 bytes per pixel).
    pub fn render_rgb(&self, width: u32, height: u32) -> Result<Vec<u8>> {
        let limit = self.color_limit()?;
        let mut buf = blank_canvas(width, height)?;
        if width <= BAR_PANEL + 120 {
            return Err(Error::arg(
                "size",
                format!("width {width} px leaves no room for the map beside its colour bar"),
            ));
        }
        ensure_font()?;
        {
            let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
            let body = if self.title.is_empty() {
                root.clone()
            } else {
                root.titled(&self.title, (FONT_FAMILY, 26))
                    .map_err(draw_error)?
            };
            let (bw, bh) = body.dim_in_pixel();
            let (map_area, bar_area) = body.split_horizontally(bw - BAR_PANEL);
            // Square cells in physical units: pad the map so its plotting area has the
            // aspect ratio of the extents (when that ratio is reasonable).
            let (label_x, label_y, m) = (56u32, 86u32, 12u32);
            let pw = (bw - BAR_PANEL).saturating_sub(label_y + 2 * m) as f64;
            let ph = bh.saturating_sub(label_x + 2 * m) as f64;
            let aspect = (self.x_extent.1 - self.x_extent.0) / (self.y_extent.1 - self.y_extent.0);
            let (mut pad_x, mut pad_y) = (0u32, 0u32);
            if (0.05..=20.0).contains(&aspect) && pw > 0.0 && ph > 0.0 {
                if pw / ph > aspect {
                    pad_x = ((pw - ph * aspect) / 2.0) as u32;
                } else {
                    pad_y = ((ph - pw / aspect) / 2.0) as u32;
                }
            }
            let (x0, x1) = self.x_extent;
            let (y0, y1) = self.y_extent;
            let mut chart = ChartBuilder::on(&map_area)
                .margin_top(m + pad_y)
                .margin_bottom(m + pad_y)
                .margin_left(m + pad_x)
                .margin_right(m + pad_x)
                .x_label_area_size(label_x)
                .y_label_area_size(label_y)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(draw_error)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(self.x_label.as_str())
                .y_desc(self.y_label.as_str())
                .x_labels(8)
                .y_labels(8)
                .label_style((FONT_FAMILY, 16))
                .axis_desc_style((FONT_FAMILY, 20))
                .draw()
                .map_err(draw_error)?;
            // The cells pixel by pixel over the plotting area (x0 at its left edge, y1
            // at its top): each pixel takes the colour of the cell under its centre,
            // which costs one lookup per pixel rather than one element per cell.
            let (xs, ys) = chart.plotting_area().get_pixel_range();
            let (w, h) = ((xs.end - xs.start) as f64, (ys.end - ys.start) as f64);
            for py in ys.clone() {
                let fy = 1.0 - ((py - ys.start) as f64 + 0.5) / h;
                let j = ((fy * self.ny as f64) as usize).min(self.ny - 1);
                for px in xs.clone() {
                    let fx = ((px - xs.start) as f64 + 0.5) / w;
                    let i = ((fx * self.nx as f64) as usize).min(self.nx - 1);
                    let v = self.values[j * self.nx + i];
                    let c = if v.is_nan() {
                        EMPTY_CELL
                    } else {
                        diverging(v / limit)
                    };
                    root.draw_pixel((px, py), &rgb(c)).map_err(draw_error)?;
                }
            }
            chart
                .draw_series(
                    self.outlines
                        .iter()
                        .map(|p| PathElement::new(p.clone(), BLACK.stroke_width(2))),
                )
                .map_err(draw_error)?;
            // The frame again, over the cells.
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x1, y1)],
                    BLACK.stroke_width(1),
                )))
                .map_err(draw_error)?;

            let mut bar = ChartBuilder::on(&bar_area)
                .margin_top(m + pad_y)
                .margin_bottom(m + pad_y + label_x)
                .margin_left(10)
                .margin_right(4)
                .set_label_area_size(LabelAreaPosition::Right, 84)
                .build_cartesian_2d(0.0..1.0, -limit..limit)
                .map_err(draw_error)?;
            let span = 2.0 * limit;
            let fmt = move |v: &f64| bar_label(*v, span);
            bar.configure_mesh()
                .disable_mesh()
                .disable_x_axis()
                .y_desc(self.value_label.as_str())
                .y_labels(9)
                .y_label_formatter(&fmt)
                .label_style((FONT_FAMILY, 15))
                .axis_desc_style((FONT_FAMILY, 18))
                .draw()
                .map_err(draw_error)?;
            let steps = 256;
            let strips = (0..steps).map(|k| {
                let lo = -limit + span * k as f64 / steps as f64;
                let hi = -limit + span * (k + 1) as f64 / steps as f64;
                let c = diverging((lo + hi) / (2.0 * limit));
                Rectangle::new([(0.0, lo), (1.0, hi)], rgb(c).filled())
            });
            bar.draw_series(strips).map_err(draw_error)?;
            bar.draw_series(std::iter::once(Rectangle::new(
                [(0.0, -limit), (1.0, limit)],
                BLACK.stroke_width(1),
            )))
            .map_err(draw_error)?;
            root.present().map_err(draw_error)?;
        }
        Ok(buf)
    }

    /// Renders to a PNG file of `width × height` pixels, written atomically.
    pub fn render_png(&self, path: &Path, width: u32, height: u32) -> Result<()> {
        let buf = self.render_rgb(width, height)?;
        write_png(path, &buf, width, height)
    }
}

/// Colour bar tick label: fixed decimals for moderate values, else scientific.
fn bar_label(v: f64, span: f64) -> String {
    let step = span / 10.0;
    if v.abs() < 1e-9 * span {
        return "0".into();
    }
    if !(1e-3..1e4).contains(&step) {
        return format!("{v:.2e}");
    }
    let decimals = (-(step.log10().floor())).clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// Nearest-centre binning along one axis.
struct Bins {
    first: f64,
    width: f64,
    n: usize,
}

impl Bins {
    fn new(coords: &[f64], n: usize) -> Self {
        let lo = coords.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = coords.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let spread = hi - lo;
        let (first, width) = if n == 1 || spread <= 0.0 {
            let w = if spread > 0.0 { spread } else { 1.0 };
            (0.5 * (lo + hi), w)
        } else {
            (lo, spread / (n - 1) as f64)
        };
        Bins { first, width, n }
    }

    fn index(&self, v: f64) -> usize {
        let k = ((v - self.first) / self.width).round();
        k.clamp(0.0, (self.n - 1) as f64) as usize
    }

    fn extent(&self) -> (f64, f64) {
        let lo = self.first - 0.5 * self.width;
        (lo, lo + self.n as f64 * self.width)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_points_land_one_per_cell() {
        let (nx, ny) = (5, 3);
        let (mut x, mut y, mut v) = (vec![], vec![], vec![]);
        for j in 0..ny {
            for i in 0..nx {
                x.push(0.1 * i as f64);
                y.push(2.0 + 0.1 * j as f64);
                v.push((j * nx + i) as f64);
            }
        }
        let m = FieldMap::from_points("f", &x, &y, &v, nx, ny).unwrap();
        assert_eq!(m.values(), &v[..]);
        let ((x0, x1), (y0, y1)) = m.extents();
        assert!((x0 + 0.05).abs() < 1e-12 && (x1 - 0.45).abs() < 1e-12);
        assert!((y0 - 1.95).abs() < 1e-12 && (y1 - 2.25).abs() < 1e-12);
    }

    #[test]
    fn empty_cells_are_nan_and_shared_cells_average() {
        let m = FieldMap::from_points(
            "f",
            &[0.0, 0.0, 1.0],
            &[0.0, 0.0, 1.0],
            &[1.0, 3.0, 5.0],
            2,
            2,
        )
        .unwrap();
        let v = m.values();
        assert_eq!(v[0], 2.0);
        assert!(v[1].is_nan() && v[2].is_nan());
        assert_eq!(v[3], 5.0);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(FieldMap::new("f", 2, 2, (0.0, 1.0), (0.0, 1.0), vec![0.0; 3]).is_err());
        assert!(FieldMap::new("f", 2, 2, (1.0, 1.0), (0.0, 1.0), vec![0.0; 4]).is_err());
        assert!(FieldMap::from_points("f", &[0.0], &[0.0, 1.0], &[0.0], 2, 2).is_err());
        assert!(FieldMap::from_points("f", &[f64::NAN], &[0.0], &[0.0], 2, 2).is_err());
        assert!(FieldMap::from_points("f", &[], &[], &[], 2, 2).is_err());
        let m = FieldMap::new("f", 2, 2, (0.0, 1.0), (0.0, 1.0), vec![0.0; 4]).unwrap();
        assert!(m.clone().limit(-1.0).render_rgb(640, 480).is_err());
        assert!(m.render_rgb(100, 480).is_err());
    }

    #[test]
    fn renders_a_diverging_map() {
        let n = 40;
        let v: Vec<f64> = (0..n * n)
            .map(|k| ((k % n) as f64 / n as f64 - 0.5) * 2.0)
            .collect();
        let m = FieldMap::new("f", n, n, (0.0, 4.0), (0.0, 2.0), v)
            .unwrap()
            .labels("x (m)", "y (m)")
            .value_label("Ez");
        let buf = m.render_rgb(800, 500).unwrap();
        assert!(buf.chunks(3).any(|p| p[2] > 150 && p[0] < 50), "blue cells");
        assert!(buf.chunks(3).any(|p| p[0] > 150 && p[2] < 100), "red cells");
    }

    #[test]
    fn outlines_are_drawn_in_black_over_the_cells() {
        let m = FieldMap::new("", 4, 4, (0.0, 4.0), (0.0, 4.0), vec![0.0; 16]).unwrap();
        let black = |buf: &[u8]| buf.chunks(3).filter(|p| p == &[0, 0, 0]).count();
        let plain = black(&m.render_rgb(800, 600).unwrap());
        let line = vec![(1.0, 1.0), (3.0, 3.0)];
        let drawn = black(&m.outlines(vec![line]).render_rgb(800, 600).unwrap());
        assert!(
            drawn > plain + 100,
            "{plain} black pixels without, {drawn} with"
        );
    }
}
