//! Globally adaptive Gauss–Kronrod (7, 15) quadrature (the QUADPACK QAG scheme
//! without extrapolation; Piessens et al. 1983), used by the exact solutions.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Kronrod 15-point abscissae on [−1, 1] (non-negative half, QUADPACK `qk15`; the
/// published digits are kept as printed).
#[allow(clippy::excessive_precision)]
const XGK: [f64; 8] = [
    0.991_455_371_120_812_639_206_854_697_526_329,
    0.949_107_912_342_758_524_526_189_684_047_851,
    0.864_864_423_359_769_072_789_712_788_640_926,
    0.741_531_185_599_394_439_863_864_773_280_788,
    0.586_087_235_467_691_130_294_144_845_693_013,
    0.405_845_151_377_397_166_906_606_412_076_961,
    0.207_784_955_007_898_467_600_689_403_773_245,
    0.0,
];

/// Kronrod weights matching [`XGK`].
#[allow(clippy::excessive_precision)]
const WGK: [f64; 8] = [
    0.022_935_322_010_529_224_963_732_008_058_970,
    0.063_092_092_629_978_553_290_700_663_189_204,
    0.104_790_010_322_250_183_839_876_322_541_518,
    0.140_653_259_715_525_918_745_189_590_510_238,
    0.169_004_726_639_267_902_826_583_426_598_550,
    0.190_350_578_064_785_409_913_256_402_421_014,
    0.204_432_940_075_298_892_414_161_999_234_649,
    0.209_482_141_084_727_828_012_999_174_891_714,
];

/// Gauss 7-point weights at XGK[1], XGK[3], XGK[5], XGK[7].
#[allow(clippy::excessive_precision)]
const WG: [f64; 4] = [
    0.129_484_966_168_869_693_270_611_432_679_082,
    0.279_705_391_489_276_667_901_467_771_423_780,
    0.381_830_050_505_118_944_950_369_775_488_975,
    0.417_959_183_673_469_387_755_102_040_816_327,
];

/// Largest number of subintervals before giving up on the tolerance.
const MAX_INTERVALS: usize = 4000;

/// One subinterval with its Kronrod estimate, |Kronrod − Gauss| and ∫|f|.
#[derive(Debug, Clone, Copy)]
struct Piece {
    a: f64,
    b: f64,
    integral: f64,
    error: f64,
    magnitude: f64,
}

impl PartialEq for Piece {
    fn eq(&self, other: &Self) -> bool {
        self.error.total_cmp(&other.error) == Ordering::Equal
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Piece {
    fn cmp(&self, other: &Self) -> Ordering {
        self.error.total_cmp(&other.error)
    }
}

fn gauss_kronrod(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> Piece {
    let centre = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let fc = f(centre);
    let mut kronrod = WGK[7] * fc;
    let mut gauss = WG[3] * fc;
    let mut magnitude = WGK[7] * fc.abs();
    for j in 0..7 {
        let dx = half * XGK[j];
        let (f1, f2) = (f(centre - dx), f(centre + dx));
        kronrod += WGK[j] * (f1 + f2);
        magnitude += WGK[j] * (f1.abs() + f2.abs());
        if j % 2 == 1 {
            gauss += WG[j / 2] * (f1 + f2);
        }
    }
    Piece {
        a,
        b,
        integral: kronrod * half,
        error: ((kronrod - gauss) * half).abs(),
        magnitude: magnitude * half.abs(),
    }
}

/// ∫_a^b f(x) dx, with [a, b] first split at the `breakpoints` inside it, then the
/// piece of largest error estimate |K15 − G7| bisected until the summed estimate is
/// at most `rel_tol · ∫_a^b |f|` (the tolerance is relative to the integral of |f|,
/// so a result that cancels to ≈ 0 still converges) or 4000 pieces are used.
/// Returns 0 for b ≤ a.
pub(crate) fn integrate(
    f: impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    breakpoints: &[f64],
    rel_tol: f64,
) -> f64 {
    if b.partial_cmp(&a) != Some(Ordering::Greater) {
        return 0.0;
    }
    let mut cuts: Vec<f64> = breakpoints
        .iter()
        .copied()
        .filter(|&x| x > a && x < b)
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut heap = BinaryHeap::new();
    let mut left = a;
    for &x in cuts.iter().chain(std::iter::once(&b)) {
        heap.push(gauss_kronrod(&f, left, x));
        left = x;
    }
    loop {
        let (integral, error, magnitude) = heap.iter().fold((0.0, 0.0, 0.0), |s, p| {
            (s.0 + p.integral, s.1 + p.error, s.2 + p.magnitude)
        });
        if error <= rel_tol * magnitude || heap.len() >= MAX_INTERVALS {
            return integral;
        }
        let worst = heap.pop().expect("heap holds at least one piece");
        let mid = 0.5 * (worst.a + worst.b);
        if !(mid > worst.a && mid < worst.b) {
            // Interval at the resolution of f64: keep it as is.
            heap.push(Piece {
                error: 0.0,
                ..worst
            });
            continue;
        }
        heap.push(gauss_kronrod(&f, worst.a, mid));
        heap.push(gauss_kronrod(&f, mid, worst.b));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn kronrod_is_exact_for_degree_22() {
        // K15 integrates polynomials up to degree 3·7 + 1 = 22 exactly.
        let p = gauss_kronrod(&|x: f64| x.powi(22), -1.0, 1.0);
        assert!((p.integral - 2.0 / 23.0).abs() < 1e-15);
    }

    #[test]
    fn adaptive_meets_relative_tolerance_on_oscillatory_integral() {
        // ∫_0^{20π} sin²(x) e^{−x/30} dx has a closed form.
        let f = |x: f64| x.sin().powi(2) * (-x / 30.0).exp();
        let b = 20.0 * PI;
        // ∫ sin² e^{−kx} = ½∫e^{−kx} − ½∫cos(2x)e^{−kx}.
        let k = 1.0 / 30.0;
        let part1 = 0.5 * (1.0 - (-k * b).exp()) / k;
        let part2 = 0.5 * k * (1.0 - (-k * b).exp()) / (k * k + 4.0);
        let exact = part1 - part2;
        let got = integrate(f, 0.0, b, &[], 1e-12);
        assert!((got - exact).abs() <= 1e-12 * exact, "{got} vs {exact}");
    }

    #[test]
    fn breakpoints_resolve_a_kink() {
        // ∫_0^3 |x − 1.3| dx = (1.3² + 1.7²)/2.
        let got = integrate(|x: f64| (x - 1.3).abs(), 0.0, 3.0, &[1.3], 1e-14);
        assert!((got - 0.5 * (1.3f64.powi(2) + 1.7f64.powi(2))).abs() < 1e-14);
    }
}
