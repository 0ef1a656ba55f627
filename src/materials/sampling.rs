//! Sampling the scene's objects on the particles of every field component.

use super::at_point::ON_INTERFACE_FRACTION;
use super::cell_average::CellAverage;
use super::material_map::MaterialMap;
use super::pec_surface::{outside_fraction, SurfaceEntries};
use super::region::{Material, Region};
use crate::maxwell::ComponentBlock;
use crate::particles::{Arrangement, Component, Polarization};
use crate::scene::ObjectSpec;

/// The axis of a component that an interface normal can have a part along, or `None`
/// for a component parallel to every interface (Ez, Hz in 2-D; Ex, Hy in 1-D,
/// transverse to the slab normal z). In 3-D every component has its own axis.
fn in_plane_axis(pol: Polarization, c: Component) -> Option<usize> {
    match pol {
        Polarization::OneD => None,
        Polarization::ThreeD => Some(c.axis()),
        _ => Some(c.axis()).filter(|&a| a < 2),
    }
}

/// Per particle of a set: the cell statistics and the owner of the position.
type SetStats = Vec<(CellAverage, Option<usize>)>;

impl MaterialMap {
    /// Samples `objects` (validated `[[object]]` tables; later ones override earlier
    /// ones) on the particles of every E and H block of `arr`, with the background
    /// `[medium]` (`background_eps_r`, `background_mu_r`, relative to ε0, μ0) where no
    /// object is.
    ///
    /// - `subpixel = false`: the material of the last object containing the particle
    ///   position.
    /// - `subpixel = true`: the averages of [`CellAverage::over_cell`] over the
    ///   particle's cell, a square (a cube in 3-D) of side Δx on lattices and
    ///   `V^{1/d}` for particles read from a file, on a
    ///   [`super::SUBPIXEL_SAMPLES`]-per-axis sub-grid: a component along axis a gets
    ///   `1/ε_aa = n_a² ⟨1/ε⟩ + (1 − n_a²)/⟨ε⟩` (Farjadpour et al., Opt. Lett. 31
    ///   (2006) 2972; in 3-D for all three axes); the 2-D out-of-plane components (Ez,
    ///   Hz) and the 1-D Ex, Hy are parallel to every interface and get `⟨ε⟩`, `⟨μ⟩`.
    ///   σ and σ_m are arithmetic means.
    /// - PEC (both modes, staircase): an E entry is PEC when the last object containing
    ///   its particle position is a PEC object; except, in 2-D, an in-plane E particle
    ///   sampled at its position (`at_position`) that lies on the PEC object's
    ///   boundary: its Ex and Ey entries go to [`MaterialMap::pec_surface`] with the
    ///   boundary's normal, so that only the tangential component is held at zero,
    ///   and their ε is multiplied by the part of the cell outside the conductor;
    ///   H particles sampled at their position inside a PEC object are marked in
    ///   [`MaterialMap::h_in_pec`] (`super::pec_surface`).
    ///
    /// # Panics
    /// If an object is invalid (validated scenes have none).
    pub fn sample(
        objects: &[ObjectSpec],
        background_eps_r: f64,
        background_mu_r: f64,
        arr: &Arrangement,
        e_blocks: &[ComponentBlock],
        h_blocks: &[ComponentBlock],
        subpixel: bool,
    ) -> MaterialMap {
        Self::sample_with_points(
            objects,
            background_eps_r,
            background_mu_r,
            arr,
            e_blocks,
            h_blocks,
            subpixel,
            &|_| false,
        )
    }

    /// [`MaterialMap::sample`] with the particles at the positions where
    /// `at_position` is true sampled at their position whatever `subpixel` says
    /// ([`CellAverage::at_point`]: a particle on an interface gets the mean of the two
    /// sides). Body-fitted rings are sampled so: their particles sit on or between
    /// interfaces on purpose, and a lattice cell around them would not be theirs.
    ///
    /// # Panics
    /// If an object is invalid (validated scenes have none).
    #[allow(clippy::too_many_arguments)]
    pub fn sample_with_points(
        objects: &[ObjectSpec],
        background_eps_r: f64,
        background_mu_r: f64,
        arr: &Arrangement,
        e_blocks: &[ComponentBlock],
        h_blocks: &[ComponentBlock],
        subpixel: bool,
        at_position: &dyn Fn([f64; 3]) -> bool,
    ) -> MaterialMap {
        let pol = arr.polarization;
        let dim = pol.dim();
        let regions: Vec<Region> = objects
            .iter()
            .enumerate()
            .map(|(i, o)| Region::of(o, dim, i))
            .collect();
        let background = Material {
            eps_r: background_eps_r,
            mu_r: background_mu_r,
            sigma: 0.0,
            sigma_m: 0.0,
            pec: false,
        };
        // Per set, per particle: (cell statistics, owner of the position).
        let mut cache: Vec<Option<SetStats>> = vec![None; arr.sets.len()];
        let mut stats = |set: usize| -> SetStats {
            if let Some(v) = &cache[set] {
                return v.clone();
            }
            let s = &arr.sets[set];
            let v: SetStats = (0..s.len())
                .map(|i| {
                    // Padded with zeros: [x, 0, 0] in 1-D, [x, y, 0] in 2-D.
                    let p = s.position(i);
                    // A particle placed on an interface belongs to the object whose
                    // boundary it is on (as `contains` counts the boundary in), not to
                    // the side the rounding of its coordinates puts it on.
                    let on_surface = ON_INTERFACE_FRACTION * arr.dx;
                    let owner = if at_position(p) {
                        regions
                            .iter()
                            .rposition(|r| r.shape.signed_distance(p) <= on_surface)
                    } else {
                        regions.iter().rposition(|r| r.shape.contains(p))
                    };
                    let cell = if at_position(p) {
                        CellAverage::at_point(&regions, background, p, arr.dx)
                    } else if subpixel {
                        let h = if arr.layout.is_some() {
                            arr.dx
                        } else {
                            s.volumes()[i].powf(1.0 / dim as f64)
                        };
                        CellAverage::over_cell(&regions, background, p, h, dim)
                    } else {
                        let m = owner.map_or(background, |k| regions[k].material);
                        let m = if m.pec { background } else { m };
                        CellAverage::uniform(m, owner.is_some())
                    };
                    let touched = cell.touched || owner.is_some();
                    (CellAverage { touched, ..cell }, owner)
                })
                .collect();
            cache[set] = Some(v.clone());
            v
        };
        let mut map = MaterialMap {
            eps_r: Vec::new(),
            mu_r: Vec::new(),
            sigma: Vec::new(),
            sigma_m: Vec::new(),
            pec: Vec::new(),
            pec_surface: Vec::new(),
            h_in_pec: Vec::new(),
            touched: 0,
        };
        // In-plane E particles placed on a PEC boundary (body-fitted rings in TEz).
        let mut on_pec_surface = SurfaceEntries::default();
        for b in e_blocks {
            let axis = in_plane_axis(pol, b.component);
            let set = &arr.sets[b.set];
            for (i, (cell, owner)) in stats(b.set).iter().take(b.len).enumerate() {
                let entry = map.eps_r.len();
                map.eps_r.push(cell.effective(true, axis));
                map.sigma.push(cell.sigma);
                let in_pec = owner.is_some_and(|k| regions[k].material.pec);
                let p = set.position(i);
                let surface = match (axis, *owner) {
                    (Some(a), Some(k))
                        if dim == 2
                            && in_pec
                            && at_position(p)
                            && regions[k].shape.signed_distance(p).abs()
                                <= ON_INTERFACE_FRACTION * arr.dx =>
                    {
                        Some((
                            a,
                            regions[k].shape.normal(p),
                            outside_fraction(&regions[k], arr.dx),
                        ))
                    }
                    _ => None,
                };
                map.pec.push(in_pec && surface.is_none());
                if let Some((a, n, fraction)) = surface {
                    on_pec_surface.add(p, a, entry, n, fraction);
                }
                map.touched += usize::from(cell.touched);
            }
        }
        map.pec_surface = on_pec_surface.into_pairs(&mut map.eps_r, &mut map.pec);
        for b in h_blocks {
            let axis = in_plane_axis(pol, b.component);
            let set = &arr.sets[b.set];
            for (i, (cell, owner)) in stats(b.set).iter().take(b.len).enumerate() {
                map.mu_r.push(cell.effective(false, axis));
                map.sigma_m.push(cell.sigma_m);
                let p = set.position(i);
                map.h_in_pec.push(owner.is_some_and(|k| {
                    regions[k].material.pec
                        && at_position(p)
                        && regions[k].shape.signed_distance(p) < -ON_INTERFACE_FRACTION * arr.dx
                }));
                map.touched += usize::from(cell.touched);
            }
        }
        map
    }
}
