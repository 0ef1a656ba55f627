//! Morton (Z-order) numbering of points, so that contiguous index ranges are compact
//! patches of space.
//!
//! A distributed matrix is split into contiguous row blocks, one per process; when the
//! rows are numbered along a Z-order curve each block is a compact subdomain and the
//! columns a block needs from other processes (its halo) lie on the block's surface.
//! The concatenated field vectors of sph-op (Hx then Hy, say) are far from that: a
//! block would hold one component of the whole domain.

/// The order of `points` along a Z-order curve: `order[k]` is the index of the point
/// that comes `k`-th.
///
/// Coordinates are quantised to `quantum` (half the lattice spacing keeps the
/// staggered Yee positions apart) from the smallest coordinate on each axis; 32 bits
/// per axis in 2-D, 21 in 3-D. Points with the same key keep their input order (a
/// stable sort), so the order is deterministic.
///
/// # Panics
/// If `dim` is not 1, 2 or 3 or `quantum` is not positive.
pub fn morton_order(points: &[[f64; 3]], dim: usize, quantum: f64) -> Vec<usize> {
    assert!((1..=3).contains(&dim), "morton: dim {dim}");
    assert!(quantum > 0.0, "morton: quantum {quantum}");
    let mut lo = [f64::INFINITY; 3];
    for p in points {
        for a in 0..dim {
            lo[a] = lo[a].min(p[a]);
        }
    }
    let bits = match dim {
        1 => 63,
        2 => 32,
        _ => 21,
    };
    let cap = (1u64 << bits) - 1;
    let key = |p: &[f64; 3]| -> u64 {
        let mut q = [0u64; 3];
        for a in 0..dim {
            let v = ((p[a] - lo[a]) / quantum).round();
            q[a] = if v.is_finite() && v > 0.0 {
                (v as u64).min(cap)
            } else {
                0
            };
        }
        let mut k = 0u64;
        for b in 0..bits {
            for (a, qa) in q.iter().enumerate().take(dim) {
                k |= ((qa >> b) & 1) << (b * dim as u32 + a as u32);
            }
        }
        k
    };
    let keys: Vec<u64> = points.iter().map(key).collect();
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by_key(|&i| keys[i]);
    order
}

/// The inverse of a permutation: `rank[order[k]] = k`.
pub fn inverse_permutation(order: &[usize]) -> Vec<usize> {
    let mut rank = vec![0; order.len()];
    for (k, &i) in order.iter().enumerate() {
        rank[i] = k;
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_4x4_grid_comes_in_z_order_and_halves_are_compact() {
        let pts: Vec<[f64; 3]> = (0..16)
            .map(|i| [(i % 4) as f64, (i / 4) as f64, 0.0])
            .collect();
        let order = morton_order(&pts, 2, 1.0);
        assert_eq!(&order[..4], &[0, 1, 4, 5]);
        // The first half is the lower half in y (the last interleaved bit).
        assert!(order[..8].iter().all(|&i| pts[i][1] < 2.0));
        let rank = inverse_permutation(&order);
        assert!(order.iter().enumerate().all(|(k, &i)| rank[i] == k));
    }

    #[test]
    fn ties_keep_their_input_order() {
        let pts = vec![[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]];
        assert_eq!(morton_order(&pts, 1, 1.0), vec![0, 1, 2]);
    }
}
