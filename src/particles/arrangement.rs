//! The particle sets of a scene and which field component lives on which set.

use super::scanline_order::{is_identity, scanline_order};
use super::{
    inverse_permutation, Component, LatticeArrangement, LatticeSet, Layout, ParticleSet,
    Periodicity, Polarization,
};
use crate::error::Result;

/// The particle sets of a scene with the component → set map.
///
/// # Invariants
/// - every component of `polarization` maps to exactly one set;
/// - all sets have the dimension of the polarization.
#[derive(Debug, Clone)]
pub struct Arrangement {
    /// Components carried.
    pub polarization: Polarization,
    /// The layout it was generated from (`None` for particles read from a file).
    pub layout: Option<Layout>,
    /// Nominal spacing Δx (used to express b as b/Δx).
    pub dx: f64,
    /// Distinct particle sets.
    pub sets: Vec<ParticleSet>,
    /// Component → index into `sets`.
    pub component_set: Vec<(Component, usize)>,
    /// Periodic axes; every gradient sum uses minimum-image displacements along them.
    pub periodicity: Periodicity,
    /// The order the particles were given in, for sets that are stepped in another
    /// ([`Self::into_scanline_order`]): `file_order[s] = Some(u)` where `u[i]` is the
    /// index in `sets[s]` of the `i`-th particle as given; `None` (or no entry) when
    /// set `s` is in the order given.
    pub file_order: Vec<Option<Vec<usize>>>,
    /// The lattice sites each set was generated as (one per set, empty for sets read
    /// from a file or a store). A set changed afterwards (jitter, reordering) keeps its
    /// entry: [`Self::lattice_sources`] checks the stored positions against it.
    pub lattice_sites: Vec<LatticeSet>,
}

impl Arrangement {
    /// A lattice arrangement with `cells[a]` cells of size `dx` along each axis, starting
    /// at `origin`. The domain is `[origin, origin + cells·dx]`; node sites include both
    /// ends, half-offset sites lie strictly inside.
    pub fn lattice(
        layout: Layout,
        polarization: Polarization,
        cells: &[usize],
        dx: f64,
        origin: &[f64],
    ) -> Result<Self> {
        let none = vec![false; cells.len()];
        Self::periodic_lattice(layout, polarization, cells, dx, origin, &none)
    }

    /// [`Self::lattice`] with the axes `a` where `periodic[a]` is true periodic of
    /// period `L = cells[a]·dx`: along them the end node `origin + L` is the image of
    /// the node at `origin` and is not repeated, so node sites are
    /// `origin + i·dx, i = 0..cells−1` and half-offset sites `origin + (i + ½)·dx`, all
    /// in `[origin, origin + L)`, and every site has the same neighbourhood.
    pub fn periodic_lattice(
        layout: Layout,
        polarization: Polarization,
        cells: &[usize],
        dx: f64,
        origin: &[f64],
        periodic: &[bool],
    ) -> Result<Self> {
        Ok(
            LatticeArrangement::new(layout, polarization, cells, dx, origin, periodic)?
                .into_arrangement(),
        )
    }

    /// Every component of `polarization` on the one set `set` (particles read from a
    /// file); `dx` is the nominal spacing used to express b as b/Δx.
    pub fn single_set(polarization: Polarization, set: ParticleSet, dx: f64) -> Self {
        let component_set = polarization
            .e_components()
            .iter()
            .chain(polarization.h_components())
            .map(|&c| (c, 0))
            .collect();
        Arrangement {
            polarization,
            layout: None,
            dx,
            sets: vec![set],
            component_set,
            periodicity: Periodicity::none(),
            file_order: Vec::new(),
            lattice_sites: Vec::new(),
        }
    }

    /// Components on sets read from files: `component_set` maps every component of
    /// `polarization` to an index into `sets`; `dx` is the nominal spacing used to
    /// express b as b/Δx.
    ///
    /// # Panics
    /// If a component of the polarization is missing or repeated, an index is out of
    /// range, or a set does not have the polarization's dimension (callers build the
    /// map from checked scene keys).
    pub fn from_sets(
        polarization: Polarization,
        sets: Vec<ParticleSet>,
        component_set: Vec<(Component, usize)>,
        dx: f64,
    ) -> Self {
        let carried: Vec<Component> = polarization
            .e_components()
            .iter()
            .chain(polarization.h_components())
            .copied()
            .collect();
        assert_eq!(component_set.len(), carried.len(), "one set per component");
        for c in &carried {
            assert_eq!(
                component_set.iter().filter(|(k, _)| k == c).count(),
                1,
                "component {} must map to exactly one set",
                c.name()
            );
        }
        assert!(
            component_set.iter().all(|&(_, s)| s < sets.len()),
            "set index out of range"
        );
        assert!(
            sets.iter().all(|s| s.dim() == polarization.dim()),
            "sets must have the polarization's dimension"
        );
        Arrangement {
            polarization,
            layout: None,
            dx,
            sets,
            component_set,
            periodicity: Periodicity::none(),
            file_order: Vec::new(),
            lattice_sites: Vec::new(),
        }
    }

    /// The arrangement with every H component moved onto the new set `h` (a generated
    /// dual, see [`super::DualRule`]); sets no component uses any more are dropped.
    ///
    /// # Panics
    /// If `h` does not have the arrangement's dimension.
    pub fn with_h_set(mut self, h: ParticleSet) -> Self {
        assert_eq!(h.dim(), self.polarization.dim(), "dual set dimension");
        assert!(
            self.file_order.is_empty(),
            "a dual set is generated before the sets are reordered"
        );
        self.sets.push(h);
        let new = self.sets.len() - 1;
        for (c, s) in self.component_set.iter_mut() {
            if !c.is_electric() {
                *s = new;
            }
        }
        // Drop unused sets, renumbering the map.
        let used: Vec<bool> = (0..self.sets.len())
            .map(|k| self.component_set.iter().any(|&(_, s)| s == k))
            .collect();
        let mut renumber = vec![0; self.sets.len()];
        let mut next = 0;
        for (k, &u) in used.iter().enumerate() {
            renumber[k] = next;
            next += usize::from(u);
        }
        let mut k = 0;
        self.sets.retain(|_| {
            k += 1;
            used[k - 1]
        });
        for (_, s) in self.component_set.iter_mut() {
            *s = renumber[*s];
        }
        self
    }

    /// The arrangement with periodic axes `periodicity` (e.g. for particles read from
    /// a file, which must lie in the period cells).
    pub fn with_periodicity(mut self, periodicity: Periodicity) -> Self {
        self.periodicity = periodicity;
        self
    }

    /// Every set in scanline order ([`super::scanline_order`], rows `dx` thick), the
    /// order the stepper reads fastest, with the order given kept in
    /// the field `file_order` for the outputs. A set already in that order (every
    /// generated lattice) is left alone and gets no entry.
    pub fn into_scanline_order(mut self) -> Self {
        let mut file_order = Vec::with_capacity(self.sets.len());
        for set in self.sets.iter_mut() {
            let order = scanline_order(set, self.dx);
            if is_identity(&order) {
                file_order.push(None);
            } else {
                *set = set.permuted(&order);
                file_order.push(Some(inverse_permutation(&order)));
            }
        }
        self.file_order = if file_order.iter().all(Option::is_none) {
            Vec::new()
        } else {
            file_order
        };
        self
    }

    /// The order set `set` was given in (the field `file_order`): `u[i]` is the index
    /// in the set of the `i`-th particle as given; `None` when the set is in that order.
    pub fn given_order(&self, set: usize) -> Option<&[usize]> {
        self.file_order.get(set)?.as_deref()
    }

    /// The lattice sites of every set, when every set still holds exactly the sites
    /// it was generated as (positions bitwise, volumes equal) and no axis is periodic:
    /// then a neighbour search can be index arithmetic on the sites instead of a cell
    /// list, with the same candidates. `None` otherwise.
    pub fn lattice_sources(&self) -> Option<&[LatticeSet]> {
        let untouched = !self.periodicity.any()
            && self.lattice_sites.len() == self.sets.len()
            && self
                .lattice_sites
                .iter()
                .zip(&self.sets)
                .all(|(sites, set)| sites.holds(set));
        untouched.then_some(self.lattice_sites.as_slice())
    }

    /// The set index of component `c`.
    ///
    /// # Panics
    /// If the polarization does not carry `c`.
    pub fn set_of(&self, c: Component) -> usize {
        set_index(&self.component_set, c)
    }

    /// The particle set of component `c`.
    pub fn set(&self, c: Component) -> &ParticleSet {
        &self.sets[self.set_of(c)]
    }

    /// Total number of particles over the distinct sets.
    pub fn particle_count(&self) -> usize {
        self.sets.iter().map(|s| s.len()).sum()
    }

    /// Total number of field unknowns (one per component per particle).
    pub fn unknowns(&self) -> usize {
        self.component_set
            .iter()
            .map(|(_, s)| self.sets[*s].len())
            .sum()
    }
}

/// The set of component `c` in the component → set map `map`.
///
/// # Panics
/// If `map` does not hold `c`.
pub(super) fn set_index(map: &[(Component, usize)], c: Component) -> usize {
    map.iter()
        .find(|(k, _)| *k == c)
        .map(|(_, s)| *s)
        .unwrap_or_else(|| panic!("component {} not in this arrangement", c.name()))
}
