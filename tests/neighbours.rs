//! The cell-list neighbour search agrees exactly with the O(N·M) reference.
//!
//! `neighbour_pairs` and `brute_force_pairs` must return the same rows with the same
//! ascending sources for every target/source pair of point sets: random and clustered
//! sets in 1-D, 2-D and 3-D, targets outside the bounding box of the sources, radii
//! tiny compared with the extent (where the cell list enlarges its cells), lattices
//! whose spacing equals the radius (ties at the strict `<`), and empty sets.

use proptest::prelude::*;
use sph_op::neighbours::{brute_force_pairs, neighbour_pairs, CellList, NeighbourPairs};
use sph_op::particles::ParticleSet;

fn set_from_points(dim: usize, pts: &[[f64; 3]]) -> ParticleSet {
    let coords = (0..dim)
        .map(|a| pts.iter().map(|p| p[a]).collect())
        .collect();
    ParticleSet::new(coords, vec![1.0; pts.len()])
}

/// Checks the documented invariants and that both searches agree.
fn check(target: &ParticleSet, source: &ParticleSet, radius: f64) -> NeighbourPairs {
    let fast = neighbour_pairs(target, source, radius);
    let slow = brute_force_pairs(target, source, radius);
    assert_eq!(fast.rows(), target.len());
    assert_eq!(fast.offsets[0], 0);
    for i in 0..fast.rows() {
        assert!(fast.offsets[i] <= fast.offsets[i + 1]);
        let row = fast.row(i);
        assert!(
            row.windows(2).all(|w| w[0] < w[1]),
            "row {i} not strictly ascending: {row:?}"
        );
        assert!(row.iter().all(|&j| (j as usize) < source.len()));
    }
    for i in 0..slow.rows() {
        assert_eq!(
            fast.row(i),
            slow.row(i),
            "row {i} differs (radius {radius})"
        );
    }
    assert_eq!(fast, slow);
    fast
}

fn point(dim: usize) -> impl Strategy<Value = [f64; 3]> {
    prop::collection::vec(-1.0f64..1.0, dim).prop_map(|v| {
        let mut p = [0.0; 3];
        p[..v.len()].copy_from_slice(&v);
        p
    })
}

/// Points uniformly in [−extent, extent]^dim.
fn uniform(dim: usize, max: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
    (prop::collection::vec(point(dim), 0..=max), 0.01f64..100.0).prop_map(|(pts, ext)| {
        pts.into_iter()
            .map(|p| [p[0] * ext, p[1] * ext, p[2] * ext])
            .collect()
    })
}

/// A few tight clusters far apart (many points per cell, most cells empty).
fn clustered(dim: usize, max: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
    (
        prop::collection::vec(point(dim), 1..5),
        prop::collection::vec((0usize..5, point(dim)), 0..=max),
        1e-3f64..0.1,
    )
        .prop_map(|(centres, offsets, spread)| {
            offsets
                .into_iter()
                .map(|(c, o)| {
                    let c = centres[c % centres.len()];
                    [
                        10.0 * c[0] + spread * o[0],
                        10.0 * c[1] + spread * o[1],
                        10.0 * c[2] + spread * o[2],
                    ]
                })
                .collect()
        })
}

fn dims() -> impl Strategy<Value = usize> {
    1usize..=3
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn random_sets_match_brute_force(
        (dim, tgt, src) in dims().prop_flat_map(|d| (Just(d), uniform(d, 300), uniform(d, 300))),
        radius_frac in 1e-3f64..1.5,
    ) {
        let target = set_from_points(dim, &tgt);
        let source = set_from_points(dim, &src);
        // Radius relative to the larger extent of the two sets.
        let ext = tgt.iter().chain(&src).flat_map(|p| p.iter().map(|v| v.abs()))
            .fold(1e-3f64, f64::max);
        check(&target, &source, radius_frac * ext);
    }

    #[test]
    fn target_equal_to_source_matches_brute_force(
        (dim, pts) in dims().prop_flat_map(|d| (Just(d), uniform(d, 300))),
        radius in 1e-3f64..50.0,
    ) {
        let set = set_from_points(dim, &pts);
        let pairs = check(&set, &set, radius);
        // Every point is its own neighbour.
        for i in 0..set.len() {
            prop_assert!(pairs.row(i).contains(&(i as u32)));
        }
    }

    #[test]
    fn clustered_sets_match_brute_force(
        (dim, tgt, src) in dims().prop_flat_map(|d| (Just(d), clustered(d, 300), clustered(d, 300))),
        radius in 1e-4f64..3.0,
    ) {
        let target = set_from_points(dim, &tgt);
        let source = set_from_points(dim, &src);
        check(&target, &source, radius);
    }

    #[test]
    fn targets_outside_the_source_box_match_brute_force(
        (dim, tgt, src) in dims().prop_flat_map(|d| (Just(d), uniform(d, 200), uniform(d, 200))),
        shift in prop::collection::vec(-3.0f64..3.0, 3),
        radius_frac in 0.01f64..1.0,
    ) {
        // Sources in a box; targets spread over a box three times larger and shifted,
        // so many lie beyond every face of the source box (some within a radius of it).
        let ext = src.iter().flat_map(|p| p.iter().map(|v| v.abs())).fold(1e-3f64, f64::max);
        let tgt: Vec<[f64; 3]> = tgt.iter().map(|p| {
            let mut q = [0.0; 3];
            for a in 0..dim {
                q[a] = 3.0 * p[a] + shift[a] * ext;
            }
            q
        }).collect();
        let target = set_from_points(dim, &tgt);
        let source = set_from_points(dim, &src);
        check(&target, &source, radius_frac * ext);
    }

    #[test]
    fn tiny_radius_matches_brute_force(
        (dim, tgt, src) in dims().prop_flat_map(|d| (Just(d), uniform(d, 300), uniform(d, 300))),
        log_frac in -9.0f64..-3.0,
    ) {
        // radius / extent between 1e-9 and 1e-3: the cell list must enlarge its cells to
        // keep their number bounded, and still find every pair.
        let ext = src.iter().flat_map(|p| p.iter().map(|v| v.abs())).fold(1e-3f64, f64::max);
        let radius = 10f64.powf(log_frac) * ext;
        // Put some targets within the radius of a source so the result is not empty.
        let mut tgt = tgt;
        for (k, p) in src.iter().enumerate().take(20) {
            let mut q = *p;
            q[0] += radius * (k as f64 / 20.0 - 0.5);
            tgt.push(q);
        }
        let target = set_from_points(dim, &tgt);
        let source = set_from_points(dim, &src);
        let pairs = check(&target, &source, radius);
        if !src.is_empty() {
            prop_assert!(!pairs.is_empty());
        }
    }
}

/// A lattice of `n` points per axis with spacing `h` in `dim` dimensions.
fn lattice(dim: usize, n: usize, h: f64, origin: f64) -> Vec<[f64; 3]> {
    let total = n.pow(dim as u32);
    (0..total)
        .map(|mut k| {
            let mut p = [0.0; 3];
            for pa in p.iter_mut().take(dim) {
                *pa = origin + (k % n) as f64 * h;
                k /= n;
            }
            p
        })
        .collect()
}

#[test]
fn lattices_with_radius_equal_to_spacing_match_brute_force() {
    // Pairs at exactly the radius sit on the strict `<`; both searches must decide them
    // the same way, whatever rounding does to the squared distance.
    for dim in 1..=3 {
        let n = [60, 12, 6][dim - 1];
        for h in [0.1, 0.3, 1.0 / 3.0, 0.7, 1.0, 2.5] {
            for origin in [0.0, -1.7, 1e3] {
                let pts = lattice(dim, n, h, origin);
                let set = set_from_points(dim, &pts);
                for radius in [h, 2.0 * h, 0.5 * h, h * (1.0 + 1e-15)] {
                    check(&set, &set, radius);
                }
                // Staggered targets (half-offset lattice) against the nodes.
                let half = lattice(dim, n - 1, h, origin + 0.5 * h);
                let half = set_from_points(dim, &half);
                check(&half, &set, 0.5 * h);
                check(&half, &set, 1.5 * h);
                check(&set, &half, h);
            }
        }
    }
}

#[test]
fn unit_lattice_has_the_expected_neighbour_counts() {
    // Independent of the reference: on a 1-D unit lattice with radius 1.5, an interior
    // point sees itself and its two neighbours, an end point two.
    let set = set_from_points(1, &lattice(1, 10, 1.0, 0.0));
    let pairs = check(&set, &set, 1.5);
    assert_eq!(pairs.row(0), &[0, 1]);
    assert_eq!(pairs.row(5), &[4, 5, 6]);
    assert_eq!(pairs.row(9), &[8, 9]);
    // Radius exactly 1: only the point itself (strict inequality).
    let pairs = check(&set, &set, 1.0);
    for i in 0..10 {
        assert_eq!(pairs.row(i), &[i as u32]);
    }
}

#[test]
fn empty_and_degenerate_sets() {
    for dim in 1..=3 {
        let empty = set_from_points(dim, &[]);
        let one = set_from_points(dim, &[[0.5, -0.25, 2.0]]);
        let p = check(&empty, &one, 1.0);
        assert_eq!(p.rows(), 0);
        assert!(p.is_empty());
        let p = check(&one, &empty, 1.0);
        assert_eq!(p.rows(), 1);
        assert!(p.row(0).is_empty());
        check(&empty, &empty, 1.0);
        // All sources at one point (zero extent), targets around it.
        let same = set_from_points(dim, &[[1.0, 1.0, 1.0]; 7]);
        let tgt = set_from_points(dim, &lattice(dim, 5, 0.3, 0.4));
        let p = check(&tgt, &same, 0.5);
        assert!(!p.is_empty());
    }
}

#[test]
fn extreme_extent_to_radius_ratio_does_not_break_the_cell_list() {
    // extent / radius ≈ 1e25 overflows a naive cell count; the search must still agree
    // with the reference.
    for dim in 1..=3 {
        let pts = [
            [0.0, 0.0, 0.0],
            [1e-15, 0.0, 0.0],
            [1e10, -1e10, 1e10],
            [-1e10, 1e10, -1e10],
        ];
        let set = set_from_points(dim, &pts);
        let p = check(&set, &set, 1e-14);
        assert_eq!(p.row(0), &[0, 1]);
    }
}

#[test]
fn cell_list_candidates_are_a_superset_of_the_neighbours() {
    let pts: Vec<[f64; 3]> = (0..400)
        .map(|k| {
            let t = k as f64;
            [
                (t * 0.618).sin() * 3.0,
                (t * 1.3).cos() * 2.0,
                (t * 0.77).sin(),
            ]
        })
        .collect();
    for dim in 1..=3 {
        let set = set_from_points(dim, &pts);
        let radius = 0.37;
        let cells = CellList::new(&set, radius);
        let truth = brute_force_pairs(&set, &set, radius);
        for i in 0..set.len() {
            let mut cand = Vec::new();
            cells.for_each_candidate(set.position(i), |j| cand.push(j));
            cand.sort_unstable();
            let before = cand.len();
            cand.dedup();
            assert_eq!(before, cand.len(), "candidate visited twice");
            for j in truth.row(i) {
                assert!(
                    cand.binary_search(j).is_ok(),
                    "row {i}: neighbour {j} missed"
                );
            }
        }
    }
}
