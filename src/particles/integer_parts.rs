//! Integer parts of doubles in inline instructions.
//!
//! On baseline x86-64, `f64::floor`, `f64::ceil` and `f64::round` are calls into
//! libm. The assembly takes them once per row and term (the lattice box search) and
//! once per pair and axis (the snapping of lattice offsets), where the call costs
//! more than the work around it. For |x| ≥ 2⁵² every double is an integer, and NaN
//! and the infinities go to libm (or are returned as they are).

/// 2⁵²: every double of at least this magnitude is an integer.
const ALL_INTEGERS: f64 = 4_503_599_627_370_496.0;

/// ⌊x⌋, bitwise `x.floor()` but for the sign of a zero result.
#[inline]
pub fn floor_inline(x: f64) -> f64 {
    if x.abs() < ALL_INTEGERS {
        let t = x as i64 as f64;
        if t > x {
            t - 1.0
        } else {
            t
        }
    } else {
        x.floor()
    }
}

/// ⌈x⌉ as [`floor_inline`] computes ⌊x⌋.
#[inline]
pub fn ceil_inline(x: f64) -> f64 {
    -floor_inline(-x)
}

/// An integer within ½ of `q` (the nearest one except possibly at a tie). Where it
/// matters to the offset snapping, within 1e-9 of an integer, it is the nearest
/// integer; `q` itself when `|q| ≥ 2⁵²`.
#[inline]
pub fn nearest_integer(q: f64) -> f64 {
    if q.abs() < ALL_INTEGERS {
        (q + 0.5f64.copysign(q)) as i64 as f64
    } else {
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inline_integer_parts_are_libms() {
        for x in [
            0.0,
            -0.0,
            0.3,
            -0.3,
            1.0,
            -1.0,
            2.5,
            -2.5,
            7.0 - 1e-12,
            -7.0 + 1e-12,
            1e15 + 0.5,
            -1e15 - 0.5,
            1e17,
            -1e17,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(floor_inline(x), x.floor(), "floor {x}");
            assert_eq!(ceil_inline(x), x.ceil(), "ceil {x}");
        }
        assert!(floor_inline(f64::NAN).is_nan() && ceil_inline(f64::NAN).is_nan());
    }

    #[test]
    fn the_nearest_integer_matches_round_near_integers() {
        for q in [
            0.0,
            1e-10,
            -1e-10,
            3.0 - 1e-10,
            -7.0 + 1e-11,
            2.5e9 + 1e-7,
            1e17,
            -1e17,
        ] {
            assert_eq!(nearest_integer(q), q.round(), "{q}");
        }
        for q in [0.3, -0.3, 4.7, -4.7, 1e6 + 0.49] {
            assert!((nearest_integer(q) - q).abs() <= 0.5, "{q}");
        }
    }
}
