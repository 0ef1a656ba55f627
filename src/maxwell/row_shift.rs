//! Rows of a lattice operator that are the row before them moved one site along x,
//! recognised from the candidate boxes alone, so that the pair loop runs only on the
//! rows where the box changes shape.
//!
//! Let every set be a generated lattice of one frame (the same origin and Δx, shifts
//! of 0 or ½ along each axis, no periodic axis), particle `i` at site `i`, x fastest.
//! Row i and row i − 1 of one row block, with i not the first of its x-line, have
//! targets `p_i = p_{i−1} + Δx e_x`: the same y and z, so the candidate boxes
//! ([`crate::particles::LatticeSet::box_ranges`]) of every term have the same ranges
//! along y and z, computed from the same numbers. If along x each is that of
//! `p_{i−1}` moved one index, the candidates of row i are those of row i − 1 with the index
//! `j + 1` for `j`, visited in the same order, and each offset `x_{j+1} − p_i` is the
//! same multiple of Δx/2 as `x_j − p_{i−1}` exactly. Computed, the two differ by
//! rounding only: with every coordinate at most M in magnitude, the computed offset
//! is within `2⁻⁴⁹ M` of its multiple (the coordinate `o + (k + s) Δx` carries at
//! most `3 M 2⁻⁵²`, the difference another `M 2⁻⁵²`), so when
//! `2⁻⁴⁸ M ≤ 1e-9 Δx/2` both snap to that multiple ([`super::lattice_offsets`]).
//! Every value of the row (inclusion `r < radius`, the kernel gradient at the snapped
//! offset, the uniform volume, the term's factor) is then the same number, bitwise;
//! so are the drop threshold, the entries kept and their sorted order. Row i is row
//! i − 1 with every column one more.
//!
//! (Within one row block the ranges along x only grow with the target's x, so ranges
//! moved by one index already rule out a row that starts a new x-line; the assembly
//! checks the x-line as well, the condition as stated.)

use super::lattice_offsets::LATTICE_OFFSET_TOLERANCE;
use crate::neighbours::NeighbourSource;
use crate::particles::Periodicity;

/// Candidate index range `(first, last)` along x of one term, `None` when the box
/// holds no site along x.
pub(super) type XRange = Option<(usize, usize)>;

/// The frame check of the module docs, passed once for an assembly's sets.
#[derive(Debug, Clone, Copy)]
pub(super) struct RowShift;

impl RowShift {
    /// `Some` when the sets are generated lattices of one frame without periodic axes
    /// and every coordinate is small enough for offsets to snap (module docs).
    pub(super) fn of<S: NeighbourSource>(
        sets: &[S],
        periodicity: Periodicity,
        half: f64,
    ) -> Option<RowShift> {
        let first = sets.first()?.lattice()?.0;
        let dim = first.dim();
        if (0..dim).any(|a| periodicity.is_periodic(a)) {
            return None;
        }
        let mut largest = 0.0f64;
        for s in sets {
            let (lat, _) = s.lattice()?;
            let same_frame = lat.dim() == dim
                && lat.dx().to_bits() == first.dx().to_bits()
                && (0..3).all(|a| lat.origin()[a].to_bits() == first.origin()[a].to_bits());
            if !same_frame {
                return None;
            }
            let (lo, hi) = lat.bounds();
            for a in 0..dim {
                largest = largest
                    .max(lo[a].abs())
                    .max(hi[a].abs())
                    .max(lat.origin()[a].abs());
            }
        }
        let rounding = largest * (-48f64).exp2();
        (largest.is_finite() && rounding <= LATTICE_OFFSET_TOLERANCE * half).then_some(RowShift)
    }

    /// The candidate ranges along x around a target at coordinate `x` in the sets
    /// `sources` of a row's terms, into `out` (cleared first).
    #[inline]
    pub(super) fn x_ranges<S: NeighbourSource>(
        &self,
        sets: &[S],
        sources: impl Iterator<Item = usize>,
        x: f64,
        out: &mut Vec<XRange>,
    ) {
        out.clear();
        out.extend(sources.map(|s| {
            let (lat, radius) = sets[s].lattice().expect("checked in RowShift::of");
            lat.axis_range(0, x, radius)
        }));
    }

    /// True when the ranges `now` are `before` moved one index along x, term by term
    /// (a term without candidates along x in both rows has none in either).
    #[inline]
    pub(super) fn moved_one_site(before: &[XRange], now: &[XRange]) -> bool {
        before.len() == now.len()
            && before.iter().zip(now).all(|(b, n)| match (b, n) {
                (None, None) => true,
                (Some(b), Some(n)) => *n == (b.0 + 1, b.1 + 1),
                _ => false,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbours::LatticeNeighbours;
    use crate::particles::{LatticeArrangement, Layout, Polarization};

    fn sets(origin: &[f64], periodic: &[bool]) -> (Vec<LatticeNeighbours>, Periodicity) {
        let lat = LatticeArrangement::new(
            Layout::Yee,
            Polarization::TMz,
            &[6, 4],
            0.1,
            origin,
            periodic,
        )
        .expect("lattice");
        let sets = lat
            .sets
            .iter()
            .map(|&set| LatticeNeighbours { set, radius: 0.08 })
            .collect();
        (sets, lat.periodicity)
    }

    #[test]
    fn the_frame_check_refuses_periodic_axes_and_far_lattices() {
        let (near, none) = sets(&[0.0, 0.0], &[false, false]);
        assert!(RowShift::of(&near, none, 0.05).is_some());
        let (ring, periodic) = sets(&[0.0, 0.0], &[true, false]);
        assert!(periodic.any());
        assert!(RowShift::of(&ring, periodic, 0.05).is_none(), "periodic x");
        let (far, none) = sets(&[1.0e6, 0.0], &[false, false]);
        assert!(
            RowShift::of(&far, none, 0.05).is_none(),
            "1e6 m off the origin"
        );
    }

    #[test]
    fn boxes_moved_one_index_along_x_and_nothing_else() {
        let before = [Some((2, 4)), None];
        assert!(RowShift::moved_one_site(&before, &[Some((3, 5)), None]));
        assert!(
            !RowShift::moved_one_site(&before, &[Some((3, 4)), None]),
            "clipped"
        );
        assert!(
            !RowShift::moved_one_site(&before, &[Some((2, 4)), None]),
            "not moved"
        );
        assert!(!RowShift::moved_one_site(
            &before,
            &[Some((3, 5)), Some((0, 0))]
        ));
        assert!(
            !RowShift::moved_one_site(&before, &[Some((3, 5))]),
            "fewer terms"
        );
    }
}
