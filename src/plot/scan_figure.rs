//! Figures of b/Δx scans: residuals of (7)–(9) on a log axis, admissible intervals,
//! roots and the tolerance.

use super::color::{palette, Rgb};
use super::condition::Condition;
use super::line_plot::LinePlot;
use super::series::Series;
use crate::error::Result;
use crate::scan::ScanResult;
use std::path::Path;

/// Size in pixels of [`scan_figure`] and [`ScanPlot::render_png`].
pub const SCAN_FIGURE_SIZE: (u32, u32) = (1280, 760);

/// Colour of the roots of the signed (9) residual in [`scan_figure`].
const ROOT_COLOR: Rgb = [60, 60, 60];
/// Colour of the tolerance line.
const TOL_COLOR: Rgb = [120, 120, 120];

/// The colour [`scan_figure`] gives each condition.
pub fn condition_color(c: Condition) -> Rgb {
    match c {
        Condition::Order0 => palette(0),
        Condition::Grad0 => palette(2),
        Condition::Grad1 => palette(1),
    }
}

/// A scan figure assembled piece by piece, for figures that show some conditions or
/// several scans (e.g. two kernels) on one set of axes.
///
/// x is b/Δx; y is the max |residual| over the rows on a log axis, where residuals at
/// or below 1e-17 (exact zeros included, e.g. (8) on a symmetric lattice) are drawn at
/// 1e-17 (see [`LinePlot`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ScanPlot {
    plot: LinePlot,
}

impl ScanPlot {
    /// Empty axes with the given title.
    pub fn new(title: impl Into<String>) -> Self {
        ScanPlot {
            plot: LinePlot::new(title, "b/Δx", "max |residual| over rows").log_y(true),
        }
    }

    fn b(r: &ScanResult) -> Vec<f64> {
        r.samples.iter().map(|s| s.b_over_dx).collect()
    }

    /// The interior-row residual of `condition`, solid.
    pub fn residual(
        mut self,
        r: &ScanResult,
        condition: Condition,
        label: impl Into<String>,
        color: Rgb,
    ) -> Self {
        let y = r.samples.iter().map(|s| condition.interior(s)).collect();
        self.plot = self
            .plot
            .series(Series::line(label, Self::b(r), y).color(color));
        self
    }

    /// The boundary-row residual of `condition`, dashed.
    pub fn boundary_residual(
        mut self,
        r: &ScanResult,
        condition: Condition,
        label: impl Into<String>,
        color: Rgb,
    ) -> Self {
        let y = r.samples.iter().map(|s| condition.boundary(s)).collect();
        self.plot = self
            .plot
            .series(Series::dashed(label, Self::b(r), y).color(color));
        self
    }

    /// Shades the admissible intervals of `condition`.
    pub fn admissible(
        mut self,
        r: &ScanResult,
        condition: Condition,
        label: impl Into<String>,
        color: Rgb,
    ) -> Self {
        self.plot = self.plot.shade(label, condition.intervals(r), color);
        self
    }

    /// Shades the admissible intervals of `condition` over the fraction `band` of the
    /// plot height (see [`LinePlot::shade_band`]), to show two scans apart.
    pub fn admissible_band(
        mut self,
        r: &ScanResult,
        condition: Condition,
        label: impl Into<String>,
        color: Rgb,
        band: [f64; 2],
    ) -> Self {
        self.plot = self
            .plot
            .shade_band(label, condition.intervals(r), color, band);
        self
    }

    /// Vertical lines at the roots of the signed (9) residual; with no root the legend
    /// label gets ": none".
    pub fn roots(mut self, r: &ScanResult, label: impl Into<String>, color: Rgb) -> Self {
        let mut label = label.into();
        if r.roots.grad1.is_empty() && !label.is_empty() {
            label.push_str(": none");
        }
        self.plot = self.plot.markers(label, &r.roots.grad1, color);
        self
    }

    /// The tolerance as a dashed horizontal line.
    pub fn tolerance(mut self, tol: f64) -> Self {
        self.plot = self
            .plot
            .hline(format!("tolerance {tol:e}"), tol, TOL_COLOR);
        self
    }

    /// The underlying plot, for further settings.
    pub fn into_plot(self) -> LinePlot {
        self.plot
    }

    /// Renders at [`SCAN_FIGURE_SIZE`].
    pub fn render_png(&self, path: &Path) -> Result<()> {
        let (w, h) = SCAN_FIGURE_SIZE;
        self.plot.render_png(path, w, h)
    }
}

/// The standard figure of one scan, written as PNG to `path`: interior residuals of
/// (7), (8), (9) (solid), boundary residuals of (7) and (9) (dashed), admissible (9)
/// intervals shaded, roots of the signed (9) residual as vertical lines, the tolerance
/// as a horizontal line; log y axis with zeros drawn at 1e-17.
pub fn scan_figure(result: &ScanResult, title: &str, path: &Path) -> Result<()> {
    let mut p = ScanPlot::new(title).admissible(
        result,
        Condition::Grad1,
        "admissible (9)",
        condition_color(Condition::Grad1),
    );
    for c in Condition::ALL {
        p = p.residual(
            result,
            c,
            format!("{} interior", c.label()),
            condition_color(c),
        );
    }
    for c in [Condition::Order0, Condition::Grad1] {
        p = p.boundary_residual(
            result,
            c,
            format!("{} boundary", c.number()),
            condition_color(c),
        );
    }
    p.roots(result, "roots of signed (9)", ROOT_COLOR)
        .tolerance(result.config.tol)
        .render_png(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::particles::Layout;
    use crate::scan::{scan, ScanConfig};

    #[test]
    fn writes_a_scan_figure() {
        let r = scan(&ScanConfig {
            dim: 1,
            kernel: KernelKind::Cubic,
            layout: Layout::Staggered,
            from: 0.3,
            to: 1.5,
            step: 0.05,
            tol: 1e-2,
        })
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scan.png");
        scan_figure(&r, "1-D cubic", &path).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 1000);
    }
}
