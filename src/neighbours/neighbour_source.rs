//! The particle sets an assembly reads: positions, volumes and the candidate
//! neighbours of a point, from stored sets (searched with a [`CellList`]) or from
//! lattices whose positions are computed ([`LatticeSet`]).

use super::CellList;
use crate::particles::{LatticeSet, ParticleSet, Periodicity};

/// A source (and target) set of the gradient sums.
pub trait NeighbourSource: Sync {
    /// Spatial dimension.
    fn dim(&self) -> usize;
    /// Number of particles.
    fn len(&self) -> usize;
    /// True when the set holds no particle.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Position of particle `i`, padded with zeros to three entries.
    fn position(&self, i: usize) -> [f64; 3];
    /// Volume V_j of particle `j`.
    fn volume(&self, j: usize) -> f64;
    /// Axis-aligned bounding box `(min, max)`, padded with zeros (zeros if empty).
    fn bounds(&self) -> ([f64; 3], [f64; 3]);
    /// Calls `f(j, x_j)` for every particle `j` that can lie within the search radius
    /// of `p` (a superset of the neighbours), each at most once, with its position.
    fn for_each_candidate(&self, p: [f64; 3], f: impl FnMut(u32, [f64; 3]));
    /// The lattice whose sites the particles are (particle `i` at site `i`, the
    /// candidates of `p` the sites of [`LatticeSet::box_ranges`] for `radius`), when
    /// they are one.
    fn lattice(&self) -> Option<(&LatticeSet, f64)> {
        None
    }
}

/// A stored set with its cell list for one search radius.
#[derive(Debug)]
pub struct SearchedSet<'a> {
    /// The particles.
    pub set: &'a ParticleSet,
    /// Their cell list.
    pub cells: CellList,
}

impl<'a> SearchedSet<'a> {
    /// `set` with a cell list for `radius` along the axes of `periodicity`.
    pub fn new(set: &'a ParticleSet, radius: f64, periodicity: Periodicity) -> Self {
        SearchedSet {
            set,
            cells: CellList::periodic(set, radius, periodicity),
        }
    }
}

impl NeighbourSource for SearchedSet<'_> {
    fn dim(&self) -> usize {
        self.set.dim()
    }
    fn len(&self) -> usize {
        self.set.len()
    }
    #[inline]
    fn position(&self, i: usize) -> [f64; 3] {
        self.set.position(i)
    }
    #[inline]
    fn volume(&self, j: usize) -> f64 {
        self.set.volumes()[j]
    }
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        self.set.bounds().unwrap_or(([0.0; 3], [0.0; 3]))
    }
    #[inline]
    fn for_each_candidate(&self, p: [f64; 3], mut f: impl FnMut(u32, [f64; 3])) {
        self.cells
            .for_each_candidate(p, |j| f(j, self.set.position(j as usize)));
    }
}

/// A lattice searched by index arithmetic within `radius` (no periodic axes).
#[derive(Debug, Clone, Copy)]
pub struct LatticeNeighbours {
    /// The sites.
    pub set: LatticeSet,
    /// Search radius.
    pub radius: f64,
}

impl NeighbourSource for LatticeNeighbours {
    fn dim(&self) -> usize {
        self.set.dim()
    }
    fn len(&self) -> usize {
        self.set.len()
    }
    #[inline]
    fn position(&self, i: usize) -> [f64; 3] {
        self.set.position(i)
    }
    #[inline]
    fn volume(&self, _j: usize) -> f64 {
        self.set.volume()
    }
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        self.set.bounds()
    }
    #[inline]
    fn for_each_candidate(&self, p: [f64; 3], f: impl FnMut(u32, [f64; 3])) {
        self.set.for_each_in_box(p, self.radius, f);
    }
    fn lattice(&self) -> Option<(&LatticeSet, f64)> {
        Some((&self.set, self.radius))
    }
}
