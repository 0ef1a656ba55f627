//! The sparse operator builder against a dense brute-force assembly.
//!
//! The reference is written here from the formulas of the crate docs,
//!
//! ```text
//! G_a[i, j] = V_j ∂W(x_i − x_j, b)/∂x_{i,a} = V_j W'(r) (x_i − x_j)_a / r
//! W[i, j]   = V_j W(r),                          r = |x_i − x_j|
//! ```
//! looping over every target/source pair (no neighbour search). It is compared with
//! [`OperatorBuilder::gradient`] and [`OperatorBuilder::interpolation`] on a jittered
//! 2-D Yee arrangement and on a random set with random volumes, for both kernels; the
//! drop tolerance and the shared pattern of the axes are checked exactly. The curl
//! assembly, which has its own pair loop, is checked against the builder term by term.

use faer::Mat;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_op::kernel::{CubicSpline, Gaussian, SmoothingKernel};
use sph_op::neighbours::brute_force_pairs;
use sph_op::operator::{sparse_to_dense, OperatorBuilder, SparseMatrix};
use sph_op::particles::{jitter, Arrangement, Component, Layout, ParticleSet, Polarization};

fn kernels() -> Vec<Box<dyn SmoothingKernel>> {
    vec![Box::new(CubicSpline), Box::new(Gaussian { sigma: 4.0 })]
}

/// Dense reference gradients (one per axis) and interpolation matrix.
fn dense_reference(
    k: &dyn SmoothingKernel,
    b: f64,
    target: &ParticleSet,
    source: &ParticleSet,
) -> (Vec<Mat<f64>>, Mat<f64>) {
    let dim = target.dim();
    let (n, m) = (target.len(), source.len());
    let mut g = vec![Mat::zeros(n, m); dim];
    let mut w = Mat::zeros(n, m);
    for i in 0..n {
        for j in 0..m {
            let (p, q) = (target.position(i), source.position(j));
            let dx: Vec<f64> = (0..dim).map(|a| p[a] - q[a]).collect();
            let r = dx.iter().map(|v| v * v).sum::<f64>().sqrt();
            let vj = source.volumes()[j];
            w[(i, j)] = vj * k.value(r, b, dim);
            if r > 0.0 {
                let dwdr = k.radial_derivative(r, b, dim);
                for a in 0..dim {
                    g[a][(i, j)] = vj * dwdr * dx[a] / r;
                }
            }
        }
    }
    (g, w)
}

/// max |a − b| ≤ tol · max |b| (the largest entry sets the scale of round-off).
fn assert_close(a: &Mat<f64>, b: &Mat<f64>, tol: f64, what: &str) {
    assert_eq!(
        (a.nrows(), a.ncols()),
        (b.nrows(), b.ncols()),
        "{what}: shapes"
    );
    let scale = b.norm_max();
    assert!(scale > 0.0, "{what}: reference is zero");
    let err = (a - b).norm_max();
    assert!(
        err <= tol * scale,
        "{what}: max error {err:e} vs scale {scale:e}"
    );
}

/// Stored (row, col) positions of a CSR matrix.
fn pattern(m: &SparseMatrix) -> Vec<(usize, usize)> {
    let mut v: Vec<(usize, usize)> = m
        .iter()
        .map(|(_, (i, j))| (i as usize, j as usize))
        .collect();
    v.sort_unstable();
    v
}

/// Jittered TMz Yee arrangement: (Ez set, Hx set, Hy set).
fn jittered_yee(cells: usize, dx: f64, frac: f64) -> (ParticleSet, ParticleSet, ParticleSet) {
    let arr = Arrangement::lattice(
        Layout::Yee,
        Polarization::TMz,
        &[cells, cells],
        dx,
        &[-0.3, 0.8],
    )
    .unwrap();
    let j = |c: Component, seed: u64| jitter(arr.set(c), frac, dx, seed);
    (
        j(Component::Ez, 1),
        j(Component::Hx, 2),
        j(Component::Hy, 3),
    )
}

/// Random points in a box with random volumes.
fn random_set(n: usize, dim: usize, seed: u64) -> ParticleSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let coords = (0..dim)
        .map(|_| (0..n).map(|_| rng.random_range(-1.0..1.0)).collect())
        .collect();
    let volumes = (0..n).map(|_| rng.random_range(0.01..0.05)).collect();
    ParticleSet::new(coords, volumes)
}

/// The cases: (name, target, source, b).
fn cases() -> Vec<(&'static str, ParticleSet, ParticleSet, f64)> {
    let dx = 0.1;
    let (ez, hx, hy) = jittered_yee(10, dx, 0.2);
    vec![
        ("yee Ez <- Hy", ez.clone(), hy.clone(), 0.92 * dx),
        ("yee Hx <- Ez", hx, ez.clone(), 1.3 * dx),
        ("yee Hy <- Ez", hy, ez, 0.55 * dx),
        (
            "random 2-D",
            random_set(150, 2, 7),
            random_set(170, 2, 8),
            0.12,
        ),
        (
            "random 1-D",
            random_set(60, 1, 9),
            random_set(80, 1, 10),
            0.05,
        ),
    ]
}

#[test]
fn gradient_matches_dense_assembly() {
    for k in kernels() {
        for (name, target, source, b) in cases() {
            let dim = target.dim();
            let axes: Vec<usize> = (0..dim).collect();
            let op = OperatorBuilder::new(k.as_ref(), b).gradient(&target, &source, &axes);
            let (g_ref, _) = dense_reference(k.as_ref(), b, &target, &source);
            assert_eq!(op.axes, axes);
            for (a, g_ref_a) in g_ref.iter().enumerate() {
                let g = sparse_to_dense(op.axis(a));
                assert_close(&g, g_ref_a, 1e-13, &format!("{} {name} G_{a}", k.name()));
            }
            // Pattern: exactly the pairs inside the support except the exact zeros
            // (coincident points), and nothing outside the support.
            let pairs = brute_force_pairs(&target, &source, k.support() * b);
            assert_eq!(op.stats.pairs, pairs.len(), "{name}");
            let mut want = Vec::new();
            for i in 0..target.len() {
                for &j in pairs.row(i) {
                    let j = j as usize;
                    if (0..dim).any(|a| g_ref[a][(i, j)] != 0.0) {
                        want.push((i, j));
                    }
                }
            }
            assert!(!want.is_empty());
            for m in &op.matrices {
                assert_eq!(pattern(m), want, "{} {name}: pattern", k.name());
            }
            assert_eq!(op.stats.nnz, want.len());
            assert_eq!(op.stats.dropped, pairs.len() - want.len());
        }
    }
}

#[test]
fn interpolation_matches_dense_assembly() {
    for k in kernels() {
        for (name, target, source, b) in cases() {
            let (w, stats) = OperatorBuilder::new(k.as_ref(), b).interpolation(&target, &source);
            let (_, w_ref) = dense_reference(k.as_ref(), b, &target, &source);
            assert_close(
                &sparse_to_dense(&w),
                &w_ref,
                1e-14,
                &format!("{} {name} W", k.name()),
            );
            let pairs = brute_force_pairs(&target, &source, k.support() * b);
            assert_eq!(stats.pairs, pairs.len());
            // W > 0 strictly inside the support: every pair is stored, none dropped.
            assert_eq!(stats.dropped, 0);
            assert_eq!(stats.nnz, pairs.len());
            assert_eq!(w.nnz(), pairs.len());
            for (v, (i, j)) in w.iter() {
                assert!(*v > 0.0);
                assert!(pairs.row(i as usize).contains(&j));
            }
        }
    }
}

#[test]
fn gradient_of_same_set_drops_only_the_self_pair() {
    // Target = source: the self pair has zero gradient and is the only exact zero.
    let set = random_set(120, 2, 11);
    for k in kernels() {
        let b = 0.1;
        let op = OperatorBuilder::new(k.as_ref(), b).gradient(&set, &set, &[0, 1]);
        let pairs = brute_force_pairs(&set, &set, k.support() * b);
        assert_eq!(op.stats.dropped, set.len());
        assert_eq!(op.stats.nnz, pairs.len() - set.len());
        for (_, (i, j)) in op.matrices[0].iter() {
            assert_ne!(i, j, "self pair stored");
        }
    }
}

#[test]
fn drop_tolerance_drops_exactly_the_small_entries() {
    for k in kernels() {
        for (name, target, source, b) in cases() {
            let dim = target.dim();
            let axes: Vec<usize> = (0..dim).collect();
            let builder = OperatorBuilder::new(k.as_ref(), b);
            // The tol = 0 operator holds the builder's own values of every nonzero pair
            // (checked against the formula above); apply the drop rule to it by hand.
            let full = builder.gradient(&target, &source, &axes);
            let dense: Vec<Mat<f64>> = full.matrices.iter().map(sparse_to_dense).collect();
            let pairs = brute_force_pairs(&target, &source, k.support() * b);
            for tol in [1e-3, 0.05, 0.3] {
                let op = OperatorBuilder::new(k.as_ref(), b)
                    .drop_tolerance(tol)
                    .gradient(&target, &source, &axes);
                let mut kept = Vec::new();
                let mut dropped = 0;
                for i in 0..target.len() {
                    let row_max = pairs
                        .row(i)
                        .iter()
                        .flat_map(|&j| dense.iter().map(move |g| g[(i, j as usize)].abs()))
                        .fold(0.0f64, f64::max);
                    for &j in pairs.row(i) {
                        let j = j as usize;
                        let big = dense.iter().map(|g| g[(i, j)].abs()).fold(0.0, f64::max);
                        if big <= tol * row_max {
                            dropped += 1;
                        } else {
                            kept.push((i, j));
                        }
                    }
                }
                let what = format!("{} {name} tol {tol}", k.name());
                assert!(dropped > 0, "{what}: nothing to drop, test is vacuous");
                assert_eq!(op.stats.dropped, dropped, "{what}: dropped count");
                assert_eq!(op.stats.pairs, pairs.len(), "{what}");
                assert_eq!(op.stats.nnz, kept.len(), "{what}");
                for (a, m) in op.matrices.iter().enumerate() {
                    assert_eq!(pattern(m), kept, "{what}: pattern of axis {a}");
                    // Kept entries carry the unmodified values.
                    for (v, (i, j)) in m.iter() {
                        let (i, j) = (i as usize, j as usize);
                        assert_eq!(*v, dense[a][(i, j)], "{what}: value ({i}, {j})");
                    }
                }
            }
        }
    }
}

#[test]
fn axes_share_one_pattern_and_keep_entries_needed_by_either_axis() {
    // On an unjittered Yee lattice (Ez <- Hy), pairs along the x axis have an exactly
    // zero y-derivative; they must still be stored in G_y (as zeros) because G_x
    // needs them.
    let arr =
        Arrangement::lattice(Layout::Yee, Polarization::TMz, &[8, 8], 1.0, &[0.0, 0.0]).unwrap();
    let (ez, hy) = (arr.set(Component::Ez), arr.set(Component::Hy));
    for k in kernels() {
        let op = OperatorBuilder::new(k.as_ref(), 0.8).gradient(ez, hy, &[0, 1]);
        let (gx, gy) = (&op.matrices[0], &op.matrices[1]);
        assert_eq!(gx.indptr(), gy.indptr());
        assert_eq!(gx.indices(), gy.indices());
        let zeros_in_gy = gy.data().iter().filter(|v| **v == 0.0).count();
        assert!(zeros_in_gy > 0, "{}: no x-aligned pair kept", k.name());
        // The y-only operator drops them; its dense form is the same matrix.
        let only_y = OperatorBuilder::new(k.as_ref(), 0.8).gradient(ez, hy, &[1]);
        assert_eq!(only_y.matrices[0].nnz(), gy.nnz() - zeros_in_gy);
        assert_eq!(sparse_to_dense(&only_y.matrices[0]), sparse_to_dense(gy));
        assert_eq!(sparse_to_dense(only_y.axis(1)), sparse_to_dense(op.axis(1)));
        // Reversed axis order gives the same matrices.
        let rev = OperatorBuilder::new(k.as_ref(), 0.8).gradient(ez, hy, &[1, 0]);
        assert_eq!(sparse_to_dense(rev.axis(0)), sparse_to_dense(gx));
        assert_eq!(sparse_to_dense(rev.axis(1)), sparse_to_dense(gy));
    }
}

#[test]
fn gradient_from_pairs_equals_gradient() {
    let (ez, _, hy) = jittered_yee(8, 0.1, 0.3);
    for k in kernels() {
        let builder = OperatorBuilder::new(k.as_ref(), 0.09);
        let pairs = builder.pairs(&ez, &hy);
        assert_eq!(pairs, brute_force_pairs(&ez, &hy, builder.radius()));
        let (m, stats) = builder.gradient_from_pairs(&ez, &hy, &[0, 1], &pairs);
        let op = builder.gradient(&ez, &hy, &[0, 1]);
        assert_eq!(stats.pairs, op.stats.pairs);
        assert_eq!(stats.nnz, op.stats.nnz);
        assert_eq!(m.len(), 2);
        for (ma, oa) in m.iter().zip(&op.matrices) {
            assert_eq!(ma, oa);
        }
    }
}

/// The curl assembly (`maxwell::assemble_curl`, its own two-pass pair loop on the
/// concrete kernel type) and the gradient builder (`OperatorBuilder::gradient`)
/// compute the same SPH sum: every curl term's block, read back with
/// `term_gradient` (sign and 1/ε or 1/μ divided out), equals `G_a(T ← S)` from the
/// builder — the same pattern, and values equal up to the rounding of the scale.
#[test]
fn curl_assembly_agrees_with_the_gradient_builder() {
    use sph_op::kernel::{QuinticSpline, WendlandC2};
    use sph_op::maxwell::{all_terms, assemble_curl, term_gradient, Medium};
    let dx = 0.1;
    let cases: [(Polarization, Layout, &[usize], &[f64]); 4] = [
        (Polarization::OneD, Layout::Staggered, &[30], &[0.2]),
        (Polarization::TMz, Layout::Yee, &[9, 7], &[-0.3, 0.8]),
        (Polarization::TEz, Layout::Collocated, &[8, 6], &[0.1, -0.4]),
        (
            Polarization::ThreeD,
            Layout::Yee,
            &[4, 3, 5],
            &[0.0, 0.3, -0.2],
        ),
    ];
    let kernels: Vec<Box<dyn SmoothingKernel>> = vec![
        Box::new(CubicSpline),
        Box::new(Gaussian { sigma: 3.0 }),
        Box::new(WendlandC2),
        Box::new(QuinticSpline),
    ];
    let medium = Medium {
        eps: 3.1 * sph_op::units::EPS0,
        mu: 1.7 * sph_op::units::MU0,
    };
    for (pol, layout, cells, origin) in cases {
        let mut arr = Arrangement::lattice(layout, pol, cells, dx, origin).unwrap();
        for (n, set) in arr.sets.iter_mut().enumerate() {
            *set = jitter(set, 0.2, dx, 11 + n as u64);
        }
        for k in &kernels {
            let b = 1.1 * dx;
            let (ops, _) = assemble_curl(&arr, k.as_ref(), b, medium, 0.0);
            for term in all_terms(&ops) {
                let what = format!("{} {:?} {:?}", k.name(), pol, term);
                let got = term_gradient(&ops, &term, medium.eps, medium.mu);
                let want = OperatorBuilder::new(k.as_ref(), b).gradient(
                    arr.set(term.target),
                    arr.set(term.source),
                    &[term.axis],
                );
                let want = want.axis(term.axis);
                assert_eq!(got.shape(), want.shape(), "{what}: shape");
                assert_eq!(pattern(&got), pattern(want), "{what}: pattern");
                assert!(got.nnz() > 0, "{what}: empty");
                for (a, w) in got.data().iter().zip(want.data()) {
                    // got = (sign·(1/m)·g)·(m/sign): two roundings off the builder's g.
                    assert!(
                        (a - w).abs() <= 4.0 * f64::EPSILON * w.abs(),
                        "{what}: {a:e} against {w:e}"
                    );
                }
            }
        }
    }
}
