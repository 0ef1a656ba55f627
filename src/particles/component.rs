//! Field components and the polarizations that group them.

use serde::{Deserialize, Serialize};

/// One Cartesian component of E or H.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[allow(missing_docs)]
pub enum Component {
    Ex,
    Ey,
    Ez,
    Hx,
    Hy,
    Hz,
}

impl Component {
    /// True for an electric-field component.
    pub fn is_electric(self) -> bool {
        matches!(self, Component::Ex | Component::Ey | Component::Ez)
    }

    /// The Cartesian axis the component points along: 0 (x), 1 (y) or 2 (z).
    pub fn axis(self) -> usize {
        match self {
            Component::Ex | Component::Hx => 0,
            Component::Ey | Component::Hy => 1,
            Component::Ez | Component::Hz => 2,
        }
    }

    /// Name as written in files and on the command line (`Ez`).
    pub fn name(self) -> &'static str {
        match self {
            Component::Ex => "Ex",
            Component::Ey => "Ey",
            Component::Ez => "Ez",
            Component::Hx => "Hx",
            Component::Hy => "Hy",
            Component::Hz => "Hz",
        }
    }

    /// Parses a component name (case-sensitive, as `name` prints it).
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "Ex" => Component::Ex,
            "Ey" => Component::Ey,
            "Ez" => Component::Ez,
            "Hx" => Component::Hx,
            "Hy" => Component::Hy,
            "Hz" => Component::Hz,
            _ => return None,
        })
    }
}

/// Which field components a scene carries.
///
/// - `OneD`: Ex and Hy varying along z (paper eq. 11); the 1-D particle axis is z.
/// - `TMz`: Ez, Hx, Hy in the (x, y) plane (paper eq. 12, which the paper calls "TE").
/// - `TEz`: Hz, Ex, Ey, the dual of TMz.
/// - `ThreeD`: all six components in (x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Polarization {
    /// 1-D Ex/Hy.
    #[serde(rename = "1d")]
    OneD,
    /// 2-D Ez, Hx, Hy.
    #[serde(rename = "tmz")]
    TMz,
    /// 2-D Hz, Ex, Ey.
    #[serde(rename = "tez")]
    TEz,
    /// 3-D Ex, Ey, Ez, Hx, Hy, Hz.
    #[serde(rename = "3d")]
    ThreeD,
}

impl Polarization {
    /// Spatial dimension of the polarization.
    pub fn dim(self) -> usize {
        match self {
            Polarization::OneD => 1,
            Polarization::TMz | Polarization::TEz => 2,
            Polarization::ThreeD => 3,
        }
    }

    /// The E components in storage order.
    pub fn e_components(self) -> &'static [Component] {
        match self {
            Polarization::OneD => &[Component::Ex],
            Polarization::TMz => &[Component::Ez],
            Polarization::TEz => &[Component::Ex, Component::Ey],
            Polarization::ThreeD => &[Component::Ex, Component::Ey, Component::Ez],
        }
    }

    /// Every component, the E ones then the H ones, in storage order.
    pub fn components(self) -> Vec<Component> {
        self.e_components()
            .iter()
            .chain(self.h_components())
            .copied()
            .collect()
    }

    /// The H components in storage order.
    pub fn h_components(self) -> &'static [Component] {
        match self {
            Polarization::OneD => &[Component::Hy],
            Polarization::TMz => &[Component::Hx, Component::Hy],
            Polarization::TEz => &[Component::Hz],
            Polarization::ThreeD => &[Component::Hx, Component::Hy, Component::Hz],
        }
    }

    /// Name as written in scenes (`1d`, `tmz`, `tez`, `3d`).
    pub fn name(self) -> &'static str {
        match self {
            Polarization::OneD => "1d",
            Polarization::TMz => "tmz",
            Polarization::TEz => "tez",
            Polarization::ThreeD => "3d",
        }
    }
}
