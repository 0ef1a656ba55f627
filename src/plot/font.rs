//! The embedded font: DejaVu Sans (data/fonts/DejaVuSans.ttf, licence beside it),
//! registered with plotters once per process under the family name [`FONT_FAMILY`].

use crate::error::{Error, Result};
use plotters::style::{register_font, FontStyle};
use std::sync::OnceLock;

/// Family name under which the embedded DejaVu Sans is registered.
pub const FONT_FAMILY: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../../data/fonts/DejaVuSans.ttf");

static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();

/// Registers the embedded font (all styles fall back to it); cheap after the first call.
pub(crate) fn ensure_font() -> Result<()> {
    REGISTERED
        .get_or_init(|| {
            register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES)
                .map_err(|_| "the embedded DejaVu Sans font could not be parsed".to_string())
        })
        .clone()
        .map_err(|reason| Error::arg("font", reason))
}
