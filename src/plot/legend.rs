//! The legend panel drawn beside a plot, so that it never hides a curve.

use super::canvas::draw_error;
use super::color::{rgb, Rgb};
use super::font::FONT_FAMILY;
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// What the sample beside a legend label looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Swatch {
    /// A short solid line.
    Line(Rgb),
    /// A short dashed line.
    Dashed(Rgb),
    /// A dot.
    Point(Rgb),
    /// A translucent box.
    Fill(Rgb),
    /// A short vertical line.
    Vertical(Rgb),
}

/// One legend row.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegendEntry {
    /// Label text.
    pub label: String,
    /// Sample.
    pub swatch: Swatch,
}

/// Legend font size in pixels.
pub(crate) const LEGEND_FONT: u32 = 17;
/// Height of one legend row in pixels.
const ROW: i32 = 26;
/// Width of the sample in pixels.
const SWATCH: i32 = 36;
/// Opacity of shaded intervals (also used by the plot).
pub(crate) const FILL_ALPHA: f64 = 0.22;

/// Width in pixels the legend needs for `entries` (0 for none).
pub(crate) fn legend_width(
    area: &DrawingArea<BitMapBackend, Shift>,
    entries: &[LegendEntry],
) -> Result<u32> {
    let font = (FONT_FAMILY, LEGEND_FONT).into_text_style(area);
    let mut w = 0;
    for e in entries {
        let (tw, _) = area
            .estimate_text_size(&e.label, &font)
            .map_err(draw_error)?;
        w = w.max(tw);
    }
    Ok(if entries.is_empty() {
        0
    } else {
        w + SWATCH as u32 + 34
    })
}

/// Draws `entries` top-down in `area`, starting `top` pixels below its top edge.
pub(crate) fn draw_legend(
    area: &DrawingArea<BitMapBackend, Shift>,
    entries: &[LegendEntry],
    top: i32,
) -> Result<()> {
    let text = (FONT_FAMILY, LEGEND_FONT)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let x0 = 6;
    for (k, e) in entries.iter().enumerate() {
        let y = top + ROW / 2 + k as i32 * ROW;
        let (x1, x2) = (x0, x0 + SWATCH);
        match e.swatch {
            Swatch::Line(c) => area
                .draw(&PathElement::new(
                    vec![(x1, y), (x2, y)],
                    rgb(c).stroke_width(3),
                ))
                .map_err(draw_error)?,
            Swatch::Dashed(c) => {
                for (a, b) in [(x1, x1 + 10), (x1 + 14, x1 + 24), (x1 + 28, x2)] {
                    area.draw(&PathElement::new(
                        vec![(a, y), (b, y)],
                        rgb(c).stroke_width(2),
                    ))
                    .map_err(draw_error)?;
                }
            }
            Swatch::Point(c) => area
                .draw(&Circle::new(((x1 + x2) / 2, y), 4, rgb(c).filled()))
                .map_err(draw_error)?,
            Swatch::Fill(c) => {
                area.draw(&Rectangle::new(
                    [(x1, y - 8), (x2, y + 8)],
                    rgb(c).mix(FILL_ALPHA).filled(),
                ))
                .map_err(draw_error)?;
                area.draw(&Rectangle::new(
                    [(x1, y - 8), (x2, y + 8)],
                    rgb(c).mix(0.6).stroke_width(1),
                ))
                .map_err(draw_error)?;
            }
            Swatch::Vertical(c) => area
                .draw(&PathElement::new(
                    vec![((x1 + x2) / 2, y - 10), ((x1 + x2) / 2, y + 10)],
                    rgb(c).stroke_width(2),
                ))
                .map_err(draw_error)?,
        }
        area.draw(&Text::new(e.label.clone(), (x2 + 10, y), text.clone()))
            .map_err(draw_error)?;
    }
    Ok(())
}
