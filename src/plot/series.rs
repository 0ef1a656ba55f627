//! One named data series of a [`super::LinePlot`].

use super::color::Rgb;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A solid line through the points.
    Line,
    /// A dashed line through the points.
    Dashed,
    /// A filled dot at each point, no line.
    Points,
}

/// A named sequence of (x, y) points.
///
/// # Invariants
/// `x` and `y` have the same length (checked when the plot is rendered). Points with a
/// non-finite coordinate are skipped and break the line there.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label; an empty name leaves the series out of the legend.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Line, dashed line or points.
    pub style: SeriesStyle,
    /// Colour; `None` takes the next palette colour in order of the series.
    pub color: Option<Rgb>,
}

impl Series {
    /// A series drawn in `style` with the next palette colour.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>, style: SeriesStyle) -> Self {
        Series {
            name: name.into(),
            x,
            y,
            style,
            color: None,
        }
    }

    /// A solid line.
    pub fn line(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series::new(name, x, y, SeriesStyle::Line)
    }

    /// A dashed line.
    pub fn dashed(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series::new(name, x, y, SeriesStyle::Dashed)
    }

    /// Points only.
    pub fn points(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series::new(name, x, y, SeriesStyle::Points)
    }

    /// Sets the colour.
    pub fn color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}
