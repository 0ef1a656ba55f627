//! Bessel functions of integer order J_n, Y_n, their derivatives and the Hankel
//! function H_n^(1) = J_n + i Y_n, for real x > 0.
//!
//! # Method
//! The values come from the [`puruspe`] crate (pure Rust), except J_n for n ≥ 2 and
//! x² < n + 1 (see below): J_0, J_1, Y_0, Y_1 by the
//! rational and asymptotic approximations of Numerical Recipes (3rd ed., §6.5), J_n for
//! n ≥ 2 by forward recurrence from J_0, J_1 when x > n and by Miller's backward
//! recurrence normalised with J_0 + 2 ΣJ_2k = 1 when x ≤ n, and Y_n by forward
//! recurrence `Y_{n+1} = (2n/x) Y_n − Y_{n−1}` (stable for Y, which grows with n).
//! Derivatives follow from `J_n' = J_{n−1} − (n/x) J_n` (n ≥ 1) and `J_0' = −J_1`, and
//! the same for Y_n.
//!
//! # Accuracy
//! Measured against `scipy.special.jv`/`yv`/`jvp`/`yvp` (and, where those two
//! disagreed most, against 40-digit `mpmath`): for n = 0..120 and x in (0.01, 60),
//! every value of J_n, Y_n, J_n' and Y_n' lies within 1e-12 relative or, near a zero of
//! the function, within 1e-14 absolute of the reference (largest absolute error
//! observed near zeros: 2e-15). `tests/reference_scattering.rs` repeats this check for
//! n = 0..40 when scipy is available, and checks the Wronskian
//! `J_n Y_n' − J_n' Y_n = 2/(πx)` without it.
//!
//! # Range
//! Where J_n(x) is tiny (x ≪ n) puruspe's backward recurrence fails: it returns
//! infinity, NaN or wrong finite values (e.g. 6e136 for J_100(1e-4)). [`jn`] therefore
//! sums the ascending series itself for n ≥ 2 and x² < n + 1, which also covers
//! underflow (0 where J_n < ~1e-308). Where Y_n(x) overflows it is −∞ (its true
//! value is below −f64::MAX).

use num_complex::Complex64;

/// J_n(x), the Bessel function of the first kind, for x > 0.
pub fn jn(n: u32, x: f64) -> f64 {
    if n >= 2 && x * x < f64::from(n + 1) {
        return jn_ascending(n, x);
    }
    let j = puruspe::Jn(n, x);
    if j.is_finite() {
        j
    } else {
        0.0
    }
}

/// The ascending series `J_n(x) = (x/2)^n/n! · Σ_k (−x²/4)^k / (k! (n+1)…(n+k))`,
/// used for x² < n + 1, where puruspe's backward recurrence is unreliable once J_n
/// nears underflow (it returns infinity, NaN or wrong finite values there). In that
/// range the terms fall by a factor ≤ 1/4 each, so the sum loses no accuracy; the
/// prefactor is a product of n factors x/(2k) (relative error ≤ n ε), which underflows
/// gradually to 0 only where J_n itself does.
fn jn_ascending(n: u32, x: f64) -> f64 {
    let mut prefactor = 1.0;
    for k in 1..=n {
        prefactor *= x / (2.0 * f64::from(k));
    }
    let q = -x * x / 4.0;
    let mut term = 1.0f64;
    let mut sum = 1.0f64;
    let mut k = 1.0;
    while term.abs() > f64::EPSILON * sum.abs() * 0.1 {
        term *= q / (k * (f64::from(n) + k));
        sum += term;
        k += 1.0;
    }
    prefactor * sum
}

/// Y_n(x), the Bessel function of the second kind (Neumann function), for x > 0.
pub fn yn(n: u32, x: f64) -> f64 {
    puruspe::Yn(n, x)
}

/// J_n'(x) = dJ_n/dx: `J_{n−1}(x) − (n/x) J_n(x)`, and `−J_1(x)` for n = 0.
pub fn jn_prime(n: u32, x: f64) -> f64 {
    if n == 0 {
        -jn(1, x)
    } else {
        jn(n - 1, x) - f64::from(n) / x * jn(n, x)
    }
}

/// Y_n'(x) = dY_n/dx: `Y_{n−1}(x) − (n/x) Y_n(x)`, and `−Y_1(x)` for n = 0.
pub fn yn_prime(n: u32, x: f64) -> f64 {
    if n == 0 {
        -yn(1, x)
    } else {
        yn(n - 1, x) - f64::from(n) / x * yn(n, x)
    }
}

/// H_n^(1)(x) = J_n(x) + i Y_n(x), the Hankel function of the first kind (an outgoing
/// cylindrical wave for the time factor e^{−iωt}).
pub fn hankel1(n: u32, x: f64) -> Complex64 {
    Complex64::new(jn(n, x), yn(n, x))
}

/// dH_n^(1)/dx = J_n'(x) + i Y_n'(x).
pub fn hankel1_prime(n: u32, x: f64) -> Complex64 {
    Complex64::new(jn_prime(n, x), yn_prime(n, x))
}

/// J_n(x), J_n'(x), Y_n(x), Y_n'(x) for n = 0..=n_max at one x > 0, in that order
/// of the tuple, each a vector of n_max + 1 values; the same values as [`jn`],
/// [`jn_prime`], [`yn`], [`yn_prime`] (Y_n by one forward recurrence instead of one
/// per order).
pub fn jy_upto(n_max: u32, x: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let len = n_max as usize + 2;
    let j: Vec<f64> = (0..len as u32).map(|n| jn(n, x)).collect();
    let mut y = Vec::with_capacity(len);
    y.push(yn(0, x));
    y.push(yn(1, x));
    for n in 1..len - 1 {
        // The same operation order as puruspe's Yn, so that the values agree bitwise.
        let next = n as f64 * (2.0 / x) * y[n] - y[n - 1];
        y.push(next);
    }
    let deriv = |f: &[f64]| -> Vec<f64> {
        (0..=n_max as usize)
            .map(|n| {
                if n == 0 {
                    -f[1]
                } else {
                    f[n - 1] - n as f64 / x * f[n]
                }
            })
            .collect()
    };
    let jp = deriv(&j);
    let yp = deriv(&y);
    let mut j = j;
    j.truncate(n_max as usize + 1);
    y.truncate(n_max as usize + 1);
    (j, jp, y, yp)
}

/// J_n(x) and J_n'(x) for n = 0..=n_max at one x ≥ 0 (x = 0 allowed: J_n(0) = δ_n0,
/// J_n'(0) = δ_n1 / 2).
pub fn j_upto(n_max: u32, x: f64) -> (Vec<f64>, Vec<f64>) {
    if x == 0.0 {
        let j = (0..=n_max)
            .map(|n| if n == 0 { 1.0 } else { 0.0 })
            .collect();
        let jp = (0..=n_max)
            .map(|n| if n == 1 { 0.5 } else { 0.0 })
            .collect();
        return (j, jp);
    }
    let j: Vec<f64> = (0..=n_max + 1).map(|n| jn(n, x)).collect();
    let jp = (0..=n_max as usize)
        .map(|n| {
            if n == 0 {
                -j[1]
            } else {
                j[n - 1] - n as f64 / x * j[n]
            }
        })
        .collect();
    (j[..=n_max as usize].to_vec(), jp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn known_values() {
        // Abramowitz & Stegun, table 9.1 (x = 1).
        assert!((jn(0, 1.0) - 0.765_197_686_557_966_6).abs() < 1e-15);
        assert!((jn(1, 1.0) - 0.440_050_585_744_933_5).abs() < 1e-15);
        assert!((yn(0, 1.0) - 0.088_256_964_215_676_96).abs() < 1e-15);
        assert!((yn(1, 1.0) + 0.781_212_821_300_288_7).abs() < 1e-15);
        // First zero of J_0.
        assert!(jn(0, 2.404_825_557_695_773).abs() < 1e-15);
    }

    #[test]
    fn underflow_gives_zero_not_nan() {
        for n in [60, 100, 200, 300] {
            for x in [1e-4, 1e-2, 0.5, 5.0] {
                let j = jn(n, x);
                assert!(j.is_finite() && j.abs() <= 1.0, "J_{n}({x}) = {j}");
            }
        }
    }

    #[test]
    fn arrays_match_scalar_functions() {
        for x in [0.01, 0.7, 3.0, 17.5, 59.0] {
            let (j, jp, y, yp) = jy_upto(45, x);
            for n in 0..=45u32 {
                let i = n as usize;
                assert_eq!(j[i], jn(n, x));
                assert_eq!(jp[i], jn_prime(n, x));
                assert_eq!(y[i], yn(n, x));
                assert_eq!(yp[i], yn_prime(n, x));
            }
        }
    }

    #[test]
    fn hankel_wronskian() {
        // J H' − J' H = 2i/(πx).
        for n in [0, 1, 5, 20] {
            for x in [0.3, 2.0, 11.0] {
                let w = jn(n, x) * hankel1_prime(n, x) - jn_prime(n, x) * hankel1(n, x);
                let expect = 2.0 / (PI * x);
                assert!(w.re.abs() < 1e-14 * expect.max(1.0));
                assert!((w.im - expect).abs() < 1e-12 * expect, "n={n} x={x} w={w}");
            }
        }
    }
}
