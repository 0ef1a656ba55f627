//! PNG figures (plotters, bitmap backend, embedded DejaVu Sans font).
//!
//! - [`LinePlot`]: series on linear or log axes, shaded x-intervals, vertical markers,
//!   horizontal reference lines; the legend sits in a panel beside the axes.
//! - [`FieldMap`]: a 2-D scalar field (grid or binned particles) with a diverging
//!   colour map symmetric about zero and a colour bar.
//! - [`snapshot_figure`]: one snapshot component as a map or a line plot;
//!   [`write_run_figures`]: the pictures `sph-op step` leaves in `<run>/plots/`.
//! - [`scan_figure`] / [`ScanPlot`]: residuals of the consistency conditions (7)–(9)
//!   against b/Δx from a [`crate::scan::ScanResult`].
//!
//! Everything renders into an in-memory RGB buffer (`render_rgb`), and `render_png`
//! writes it atomically (temporary file in the same folder, then rename).

mod annotation;
mod axis;
mod canvas;
mod color;
mod condition;
mod field_map;
mod font;
mod legend;
mod line_plot;
mod png_path;
mod run_figures;
mod scan_figure;
mod series;
mod snapshot_figure;

pub use annotation::{HLine, Markers, Shade};
pub use axis::LOG_FLOOR;
pub use color::{diverging, palette, Rgb, PALETTE};
pub use condition::Condition;
pub use field_map::FieldMap;
pub use font::FONT_FAMILY;
pub use line_plot::LinePlot;
pub use png_path::{check_png_path, is_png_path};
pub use run_figures::write_run_figures;
pub use scan_figure::{condition_color, scan_figure, ScanPlot, SCAN_FIGURE_SIZE};
pub use series::{Series, SeriesStyle};
pub use snapshot_figure::{distinct_values, snapshot_figure, SnapshotFigure};
