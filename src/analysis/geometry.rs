//! The (polarization, layout) pairs the analyses run on.

use crate::error::{Error, Result};
use crate::particles::{Layout, Polarization};
use serde::Serialize;

/// A polarization with a particle layout, named `1d-staggered`, `tmz-yee`, ….
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Geometry {
    /// Components carried.
    pub polarization: Polarization,
    /// Where the E and H particles sit.
    pub layout: Layout,
}

impl Geometry {
    /// Every geometry the analyses know: 1-D staggered and same, TMz Yee, collocated
    /// and same.
    pub const ALL: [Geometry; 5] = [
        Geometry::new(Polarization::OneD, Layout::Staggered),
        Geometry::new(Polarization::OneD, Layout::Same),
        Geometry::new(Polarization::TMz, Layout::Yee),
        Geometry::new(Polarization::TMz, Layout::Collocated),
        Geometry::new(Polarization::TMz, Layout::Same),
    ];

    /// A geometry.
    pub const fn new(polarization: Polarization, layout: Layout) -> Self {
        Geometry {
            polarization,
            layout,
        }
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.polarization.dim()
    }

    /// `"1d-staggered"`, `"tmz-yee"`, ….
    pub fn name(&self) -> String {
        format!("{}-{}", self.polarization.name(), self.layout.name())
    }

    /// Parses a name written by [`Geometry::name`].
    pub fn parse(text: &str, flag: &str) -> Result<Self> {
        Geometry::ALL
            .into_iter()
            .find(|g| g.name() == text)
            .ok_or_else(|| {
                let names: Vec<String> = Geometry::ALL.iter().map(|g| g.name()).collect();
                Error::arg(
                    flag,
                    format!(
                        "unknown geometry `{text}` (expected one of {})",
                        names.join(", ")
                    ),
                )
            })
    }
}
