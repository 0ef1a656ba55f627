//! Named particle arrangements on a uniform lattice.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Where the E and H particles sit relative to a lattice of spacing Δx.
///
/// Positions are given for TMz (Ez, Hx, Hy); TEz uses the same positions for its dual
/// components (Hz where Ez is, Ex where Hx is, Ey where Hy is) and 1-D uses Ex for E
/// and Hy for H.
///
/// | layout | 1-D | 2-D | 3-D |
/// |---|---|---|---|
/// | `staggered` | E at iΔx, H at (i+½)Δx | — | — |
/// | `collocated` | — | Ez at nodes (i, j); Hx and Hy together at centres (i+½, j+½) | — |
/// | `yee` | — | Ez at (i, j); Hx at (i, j+½); Hy at (i+½, j) | E on cell edges (Ex at (i+½, j, k), Ey at (i, j+½, k), Ez at (i, j, k+½)), H on face centres (Hx at (i, j+½, k+½), Hy at (i+½, j, k+½), Hz at (i+½, j+½, k)) |
/// | `same` | E and H at iΔx | all components at the nodes | all components at the nodes |
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Layout {
    /// 1-D staggered.
    Staggered,
    /// 2-D: H at cell centres.
    Collocated,
    /// 2-D Yee staggering.
    Yee,
    /// E and H on one set.
    Same,
}

impl Layout {
    /// All layouts.
    pub const ALL: [Layout; 4] = [
        Layout::Staggered,
        Layout::Collocated,
        Layout::Yee,
        Layout::Same,
    ];

    /// Parses a layout name; `flag` names the source of the text in the error.
    pub fn parse(name: &str, flag: &str) -> Result<Self> {
        Layout::ALL
            .into_iter()
            .find(|l| l.name() == name)
            .ok_or_else(|| {
                Error::arg(
                    flag,
                    format!(
                        "unknown layout `{name}` (expected staggered, collocated, yee or same)"
                    ),
                )
            })
    }

    /// Name as used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Staggered => "staggered",
            Layout::Collocated => "collocated",
            Layout::Yee => "yee",
            Layout::Same => "same",
        }
    }

    /// Checks that the layout exists in dimension `dim`.
    pub fn check_dim(self, dim: usize, flag: &str) -> Result<()> {
        let ok = match dim {
            1 => matches!(self, Layout::Staggered | Layout::Same),
            2 => matches!(self, Layout::Collocated | Layout::Yee | Layout::Same),
            3 => matches!(self, Layout::Yee | Layout::Same),
            _ => {
                return Err(Error::arg(
                    "--dim",
                    format!("dimension {dim} is not supported (expected 1, 2 or 3)"),
                ))
            }
        };
        if ok {
            Ok(())
        } else {
            let valid = match dim {
                1 => "staggered or same",
                2 => "collocated, yee or same",
                _ => "yee or same",
            };
            Err(Error::arg(
                flag,
                format!(
                    "layout `{}` is not available in {dim}-D (use {valid})",
                    self.name()
                ),
            ))
        }
    }
}
