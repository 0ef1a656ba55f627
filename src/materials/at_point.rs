//! The material at a particle's own position, for particles placed on an interface on
//! purpose (body-fitted rings, [`crate::particles::BodyFitted`]) rather than cut by it.

use super::cell_average::CellAverage;
use super::region::{Material, Region};
use crate::geometry::Point;

/// A particle within this fraction of h of a region's boundary sits on it.
pub const ON_INTERFACE_FRACTION: f64 = 1e-9;

/// The two sides of an interface are sampled this fraction of h along its normal.
const SIDE_OFFSET_FRACTION: f64 = 1e-6;

impl CellAverage {
    /// The material at `p` (the last region containing it, else `background`; PEC
    /// taken as `background` here, its effect is the staircase of
    /// [`super::MaterialMap`]), except for a particle on an interface: within
    /// [`ON_INTERFACE_FRACTION`]·`h` of the boundary of a region (the last such), it
    /// gets the statistics of the two points `p ± 10⁻⁶ h n̂` on either side,
    ///
    /// ```text
    /// ⟨ε⟩ = (ε₋ + ε₊)/2,   ⟨1/ε⟩ = (1/ε₋ + 1/ε₊)/2,   n̂ the region's normal at p,
    /// ```
    /// so that [`CellAverage::effective`] gives a component parallel to the interface
    /// (Ez, Hz in 2-D) the arithmetic mean, the tangential-field rule of subpixel
    /// averaging for a cell cut in half (Farjadpour et al., Opt. Lett. 31 (2006)
    /// 2972), and a normal component the harmonic mean. A PEC side is left out, as in
    /// [`CellAverage::over_cell`].
    pub fn at_point(regions: &[Region], background: Material, p: Point, h: f64) -> CellAverage {
        let owner = |q: Point| regions.iter().rposition(|r| r.shape.contains(q));
        let material = |o: Option<usize>| {
            let m = o.map_or(background, |k| regions[k].material);
            if m.pec {
                background
            } else {
                m
            }
        };
        let at_p = owner(p);
        let on = regions
            .iter()
            .rposition(|r| r.shape.signed_distance(p).abs() <= ON_INTERFACE_FRACTION * h);
        let Some(k) = on else {
            return CellAverage::uniform(material(at_p), at_p.is_some());
        };
        let n = regions[k].shape.normal(p);
        let d = SIDE_OFFSET_FRACTION * h;
        let sides: Vec<Option<usize>> = [-d, d]
            .iter()
            .map(|&s| owner(std::array::from_fn(|a| p[a] + s * n[a])))
            .collect();
        let kept: Vec<Material> = sides
            .iter()
            .filter(|o| !o.is_some_and(|k| regions[k].material.pec))
            .map(|&o| material(o))
            .collect();
        if kept.is_empty() {
            return CellAverage::uniform(background, true);
        }
        CellAverage::mean_of(&kept, (kept.len() == 2).then_some(n), true)
    }
}
