//! Decorations of a [`super::LinePlot`] that are not data series: shaded x-intervals,
//! vertical marker lines and horizontal reference lines.

use super::color::Rgb;

/// A set of shaded x-intervals sharing one legend label (e.g. "admissible (9)").
#[derive(Debug, Clone, PartialEq)]
pub struct Shade {
    /// Legend label; empty leaves it out of the legend.
    pub label: String,
    /// `[start, end]` in data units; reversed ends are accepted. Intervals narrower than
    /// 0.3 % of the x range are drawn widened to that width so that they stay visible.
    pub intervals: Vec<[f64; 2]>,
    /// Fill colour, drawn translucent.
    pub color: Rgb,
    /// Vertical extent as fractions of the plot height from the bottom, `[0, 1]` for
    /// the full height. Overlapping translucent fills of two colours mix into a third;
    /// shading two sets in separate bands (e.g. upper and lower half) keeps them apart.
    pub band: [f64; 2],
}

/// A set of vertical lines at given abscissae sharing one legend label (e.g. roots).
#[derive(Debug, Clone, PartialEq)]
pub struct Markers {
    /// Legend label; empty leaves it out of the legend.
    pub label: String,
    /// Abscissae in data units.
    pub x: Vec<f64>,
    /// Line colour.
    pub color: Rgb,
}

/// A horizontal reference line (e.g. a tolerance), drawn dashed.
#[derive(Debug, Clone, PartialEq)]
pub struct HLine {
    /// Legend label; empty leaves it out of the legend.
    pub label: String,
    /// Ordinate in data units.
    pub y: f64,
    /// Line colour.
    pub color: Rgb,
}
