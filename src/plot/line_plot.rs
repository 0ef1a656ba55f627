//! Line plots: series against x on linear or log axes, with shaded x-intervals,
//! vertical markers and horizontal reference lines.

use super::annotation::{HLine, Markers, Shade};
use super::axis::{Scale, LOG_FLOOR};
use super::canvas::{blank_canvas, draw_error, write_png};
use super::color::{palette, rgb, Rgb};
use super::font::{ensure_font, FONT_FAMILY};
use super::legend::{draw_legend, legend_width, LegendEntry, Swatch, FILL_ALPHA};
use super::series::{Series, SeriesStyle};
use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

/// A 2-D line plot rendered to PNG.
///
/// Built with chained setters, then [`LinePlot::render_png`]. The legend is drawn in a
/// panel right of the axes, so it never hides a curve; it lists shaded intervals,
/// series, markers and reference lines in that order, skipping empty labels.
///
/// # Log axes
/// On a log axis every value at or below the floor (default [`LOG_FLOOR`] = 1e-17, set
/// with [`LinePlot::log_floor`]) — zeros and negative values included — is drawn at the
/// floor, so exact zeros show as a flat line along the bottom rather than vanishing.
/// NaN and +∞ are skipped and break a line. The automatic range of a log axis spans
/// whole decades.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    title: String,
    x_label: String,
    y_label: String,
    log_x: bool,
    log_y: bool,
    log_floor: f64,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    series: Vec<Series>,
    shades: Vec<Shade>,
    markers: Vec<Markers>,
    hlines: Vec<HLine>,
}

impl LinePlot {
    /// An empty plot with linear axes.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        LinePlot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            log_y: false,
            log_floor: LOG_FLOOR,
            x_range: None,
            y_range: None,
            series: Vec::new(),
            shades: Vec::new(),
            markers: Vec::new(),
            hlines: Vec::new(),
        }
    }

    /// Log10 x axis (values ≤ the floor drawn at the floor).
    pub fn log_x(mut self, on: bool) -> Self {
        self.log_x = on;
        self
    }

    /// Log10 y axis (values ≤ the floor drawn at the floor).
    pub fn log_y(mut self, on: bool) -> Self {
        self.log_y = on;
        self
    }

    /// Floor of the log axes (must be positive; checked when rendering).
    pub fn log_floor(mut self, floor: f64) -> Self {
        self.log_floor = floor;
        self
    }

    /// Fixed x range in data units instead of the data's extent.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixed y range in data units instead of the data's extent.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Adds a series.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Shades the x-intervals `[a, b]` over the full height, with one legend label.
    pub fn shade(self, label: impl Into<String>, intervals: &[[f64; 2]], color: Rgb) -> Self {
        self.shade_band(label, intervals, color, [0.0, 1.0])
    }

    /// Shades the x-intervals `[a, b]` over the fraction `band` of the plot height
    /// (from the bottom; clamped to `[0, 1]`), with one legend label.
    pub fn shade_band(
        mut self,
        label: impl Into<String>,
        intervals: &[[f64; 2]],
        color: Rgb,
        band: [f64; 2],
    ) -> Self {
        self.shades.push(Shade {
            label: label.into(),
            intervals: intervals.to_vec(),
            color,
            band,
        });
        self
    }

    /// Vertical lines at each of `x`, with one legend label.
    pub fn markers(mut self, label: impl Into<String>, x: &[f64], color: Rgb) -> Self {
        self.markers.push(Markers {
            label: label.into(),
            x: x.to_vec(),
            color,
        });
        self
    }

    /// A dashed horizontal line at `y`.
    pub fn hline(mut self, label: impl Into<String>, y: f64, color: Rgb) -> Self {
        self.hlines.push(HLine {
            label: label.into(),
            y,
            color,
        });
        self
    }

    /// The series added so far.
    pub fn series_list(&self) -> &[Series] {
        &self.series
    }

    fn x_scale(&self) -> Scale {
        scale(self.log_x, self.log_floor)
    }

    fn y_scale(&self) -> Scale {
        scale(self.log_y, self.log_floor)
    }

    /// Colour of each series (explicit, or the next palette colour).
    fn series_colors(&self) -> Vec<Rgb> {
        let mut next = 0;
        self.series
            .iter()
            .map(|s| {
                s.color.unwrap_or_else(|| {
                    next += 1;
                    palette(next - 1)
                })
            })
            .collect()
    }

    fn check(&self) -> Result<()> {
        if !(self.log_floor.is_finite() && self.log_floor > 0.0) {
            return Err(Error::arg(
                "log_floor",
                format!("must be a positive number, got {}", self.log_floor),
            ));
        }
        for s in &self.series {
            if s.x.len() != s.y.len() {
                return Err(Error::arg(
                    "series",
                    format!(
                        "series `{}`: {} x values but {} y values",
                        s.name,
                        s.x.len(),
                        s.y.len()
                    ),
                ));
            }
        }
        for (name, r, log) in [
            ("x_range", self.x_range, self.log_x),
            ("y_range", self.y_range, self.log_y),
        ] {
            if let Some((lo, hi)) = r {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) || (log && lo <= 0.0) {
                    return Err(Error::arg(
                        name,
                        format!(
                            "[{lo}, {hi}] is not an increasing finite range{}",
                            if log { " of positive values" } else { "" }
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Axis ranges in drawing coordinates.
    fn ranges(&self) -> Result<((f64, f64), (f64, f64))> {
        let (xs, ys) = (self.x_scale(), self.y_scale());
        let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if let (Some(x), Some(y)) = (xs.to_axis(x), ys.to_axis(y)) {
                    x_lo = x_lo.min(x);
                    x_hi = x_hi.max(x);
                    y_lo = y_lo.min(y);
                    y_hi = y_hi.max(y);
                }
            }
        }
        if x_lo > x_hi && (self.x_range.is_none() || self.y_range.is_none()) {
            return Err(Error::arg(
                "series",
                format!("plot `{}`: no finite data point to plot", self.title),
            ));
        }
        for h in &self.hlines {
            if let Some(y) = ys.to_axis(h.y) {
                y_lo = y_lo.min(y);
                y_hi = y_hi.max(y);
            }
        }
        let x = match self.x_range {
            Some((lo, hi)) => (xs.to_axis(lo).unwrap_or(lo), xs.to_axis(hi).unwrap_or(hi)),
            None => xs.nice_range(x_lo, x_hi, true),
        };
        let y = match self.y_range {
            Some((lo, hi)) => (ys.to_axis(lo).unwrap_or(lo), ys.to_axis(hi).unwrap_or(hi)),
            None => ys.nice_range(y_lo, y_hi, false),
        };
        Ok((x, y))
    }

    fn legend_entries(&self, colors: &[Rgb]) -> Vec<LegendEntry> {
        let mut out = Vec::new();
        for s in &self.shades {
            if !s.label.is_empty() {
                out.push(LegendEntry {
                    label: s.label.clone(),
                    swatch: Swatch::Fill(s.color),
                });
            }
        }
        for (s, &c) in self.series.iter().zip(colors) {
            if !s.name.is_empty() {
                let swatch = match s.style {
                    SeriesStyle::Line => Swatch::Line(c),
                    SeriesStyle::Dashed => Swatch::Dashed(c),
                    SeriesStyle::Points => Swatch::Point(c),
                };
                out.push(LegendEntry {
                    label: s.name.clone(),
                    swatch,
                });
            }
        }
        for m in &self.markers {
            if !m.label.is_empty() {
                out.push(LegendEntry {
                    label: m.label.clone(),
                    swatch: Swatch::Vertical(m.color),
                });
            }
        }
        for h in &self.hlines {
            if !h.label.is_empty() {
                out.push(LegendEntry {
                    label: h.label.clone(),
                    swatch: Swatch::Dashed(h.color),
                });
            }
        }
        out
    }

    /// Renders into a `width × height` RGB buffer (row-major, 3 bytes per pixel).
    pub fn render_rgb(&self, width: u32, height: u32) -> Result<Vec<u8>> {
        self.check()?;
        let (xr, yr) = self.ranges()?;
        let mut buf = blank_canvas(width, height)?;
        ensure_font()?;
        let colors = self.series_colors();
        let entries = self.legend_entries(&colors);
        let (xs, ys) = (self.x_scale(), self.y_scale());
        {
            let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
            let body = if self.title.is_empty() {
                root.clone()
            } else {
                root.titled(&self.title, (FONT_FAMILY, 26))
                    .map_err(draw_error)?
            };
            let lw = legend_width(&body, &entries)?.min(width / 3);
            let (plot_area, legend_area) = if lw > 0 {
                let (body_w, _) = body.dim_in_pixel();
                let (p, l) = body.split_horizontally(body_w.saturating_sub(lw));
                (p, Some(l))
            } else {
                (body, None)
            };
            let mut chart = ChartBuilder::on(&plot_area)
                .margin(12)
                .margin_right(if legend_area.is_some() { 8 } else { 24 })
                .x_label_area_size(62)
                .y_label_area_size(92)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(draw_error)?;
            let (span_x, span_y) = (xr.1 - xr.0, yr.1 - yr.0);
            let x_fmt = move |v: &f64| xs.label(*v, span_x);
            let y_fmt = move |v: &f64| ys.label(*v, span_y);
            chart
                .configure_mesh()
                .x_desc(self.x_label.as_str())
                .y_desc(self.y_label.as_str())
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .x_labels(12)
                .y_labels(12)
                .label_style((FONT_FAMILY, 17))
                .axis_desc_style((FONT_FAMILY, 20))
                .light_line_style(RGBColor(240, 240, 240))
                .bold_line_style(RGBColor(215, 215, 215))
                .draw()
                .map_err(draw_error)?;

            for s in &self.shades {
                let fill = rgb(s.color).mix(FILL_ALPHA).filled();
                let f0 = s.band[0].min(s.band[1]).clamp(0.0, 1.0);
                let f1 = s.band[0].max(s.band[1]).clamp(0.0, 1.0);
                let (y0, y1) = (yr.0 + f0 * span_y, yr.0 + f1 * span_y);
                let rects = s.intervals.iter().filter_map(|&[a, b]| {
                    let (a, b) = (xs.to_axis(a.min(b))?, xs.to_axis(a.max(b))?);
                    let (a, b) = (a.max(xr.0), b.min(xr.1));
                    // A very narrow interval is widened to about 3 px so that it shows.
                    (a <= b).then(|| {
                        let min_w = 3e-3 * span_x;
                        let pad = (0.5 * (min_w - (b - a))).max(0.0);
                        Rectangle::new([(a - pad, y0), (b + pad, y1)], fill)
                    })
                });
                chart.draw_series(rects).map_err(draw_error)?;
            }

            for (s, &c) in self.series.iter().zip(&colors) {
                let color = rgb(c);
                for run in finite_runs(s, xs, ys) {
                    match s.style {
                        SeriesStyle::Line => chart
                            .draw_series(LineSeries::new(run, color.stroke_width(2)))
                            .map(|_| ()),
                        SeriesStyle::Dashed => chart
                            .draw_series(DashedLineSeries::new(run, 9, 6, color.stroke_width(2)))
                            .map(|_| ()),
                        SeriesStyle::Points => chart
                            .draw_series(run.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                            .map(|_| ()),
                    }
                    .map_err(draw_error)?;
                }
            }

            for m in &self.markers {
                let style = rgb(m.color).stroke_width(2);
                for &x in &m.x {
                    if let Some(x) = xs.to_axis(x).filter(|x| (xr.0..=xr.1).contains(x)) {
                        chart
                            .draw_series(LineSeries::new(vec![(x, yr.0), (x, yr.1)], style))
                            .map_err(draw_error)?;
                    }
                }
            }

            for h in &self.hlines {
                if let Some(y) = ys.to_axis(h.y).filter(|y| (yr.0..=yr.1).contains(y)) {
                    chart
                        .draw_series(DashedLineSeries::new(
                            vec![(xr.0, y), (xr.1, y)],
                            9,
                            6,
                            rgb(h.color).stroke_width(2),
                        ))
                        .map_err(draw_error)?;
                }
            }

            if let Some(legend) = &legend_area {
                draw_legend(legend, &entries, 12)?;
            }
            root.present().map_err(draw_error)?;
        }
        Ok(buf)
    }

    /// Renders to a PNG file of `width × height` pixels (64…16384 per side), written
    /// atomically.
    pub fn render_png(&self, path: &Path, width: u32, height: u32) -> Result<()> {
        let buf = self.render_rgb(width, height)?;
        write_png(path, &buf, width, height)
    }
}

fn scale(log: bool, floor: f64) -> Scale {
    if log {
        Scale::Log { floor }
    } else {
        Scale::Linear
    }
}

/// The series' points in drawing coordinates, split at non-drawable points.
fn finite_runs(s: &Series, xs: Scale, ys: Scale) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&x, &y) in s.x.iter().zip(&s.y) {
        match (xs.to_axis(x), ys.to_axis(y)) {
            (Some(x), Some(y)) => run.push((x, y)),
            _ => {
                if !run.is_empty() {
                    runs.push(std::mem::take(&mut run));
                }
            }
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> LinePlot {
        let x: Vec<f64> = (0..50).map(|k| 0.2 + 0.02 * k as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| (v - 0.7f64).abs().powi(3)).collect();
        LinePlot::new("t", "x", "y")
            .log_y(true)
            .series(Series::line("a", x.clone(), y.clone()))
            .series(Series::dashed("b", x.clone(), vec![0.0; 50]))
            .series(Series::points("c", x, y))
            .shade("ok", &[[0.5, 0.8]], palette(2))
            .markers("root", &[0.7], [0, 0, 0])
            .hline("tol", 1e-2, [80, 80, 80])
    }

    #[test]
    fn renders_with_zeros_on_a_log_axis() {
        let buf = sample().render_rgb(640, 400).unwrap();
        assert_eq!(buf.len(), 640 * 400 * 3);
        assert!(buf.iter().any(|&b| b != 255), "something is drawn");
    }

    #[test]
    fn mismatched_series_is_an_error() {
        let p = LinePlot::new("t", "x", "y").series(Series::line("a", vec![1.0, 2.0], vec![1.0]));
        assert!(p.render_rgb(640, 400).is_err());
    }

    #[test]
    fn empty_plot_and_bad_size_are_errors() {
        assert!(LinePlot::new("t", "x", "y").render_rgb(640, 400).is_err());
        assert!(sample().render_rgb(0, 400).is_err());
        assert!(sample().log_floor(0.0).render_rgb(640, 400).is_err());
    }

    #[test]
    fn png_is_written_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.png");
        sample().render_png(&path, 640, 400).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "no temporary file left behind");
        let missing = dir.path().join("no/such/dir/p.png");
        assert!(matches!(
            sample().render_png(&missing, 640, 400),
            Err(Error::Io { .. })
        ));
    }
}
