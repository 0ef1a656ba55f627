//! Colours: the line palette and the diverging colour map of field maps.

use plotters::style::RGBColor;

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// Line colours, distinguishable in print and for the common colour-vision deficiencies
/// (Okabe–Ito order: blue, vermillion, bluish green, orange, reddish purple, sky blue,
/// yellow, black).
pub const PALETTE: [Rgb; 8] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [230, 159, 0],
    [204, 121, 167],
    [86, 180, 233],
    [240, 228, 66],
    [0, 0, 0],
];

/// The `k`-th palette colour, cycling.
pub fn palette(k: usize) -> Rgb {
    PALETTE[k % PALETTE.len()]
}

/// Stops of the diverging map (ColorBrewer RdBu, reversed: blue negative, red positive),
/// at t = −1, −½, 0, ½, 1.
const DIVERGING: [Rgb; 5] = [
    [5, 48, 97],
    [67, 147, 195],
    [247, 247, 247],
    [214, 96, 77],
    [103, 0, 31],
];

/// Colour of `t ∈ [−1, 1]` in the diverging map (near-white at 0); `t` is clamped, and
/// a non-finite `t` gives mid grey.
pub fn diverging(t: f64) -> Rgb {
    if !t.is_finite() {
        return [160, 160, 160];
    }
    let s = (t.clamp(-1.0, 1.0) + 1.0) * 2.0; // 0..4
    let k = (s.floor() as usize).min(3);
    let f = s - k as f64;
    let (a, b) = (DIVERGING[k], DIVERGING[k + 1]);
    let mix = |i: usize| (a[i] as f64 + f * (b[i] as f64 - a[i] as f64)).round() as u8;
    [mix(0), mix(1), mix(2)]
}

/// The plotters colour of an [`Rgb`].
pub(crate) fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}
