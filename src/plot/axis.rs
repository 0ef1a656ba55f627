//! Axis scales: linear or log10, the map from data to drawing coordinates, and tick
//! labels.

/// Default floor of log axes: values at or below it (zeros, negative numbers) are drawn
/// at the floor.
pub const LOG_FLOOR: f64 = 1e-17;

/// How one axis maps data values to drawing coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Scale {
    /// Drawing coordinate = value.
    Linear,
    /// Drawing coordinate = log10(max(value, floor)).
    Log {
        /// Smallest value drawn.
        floor: f64,
    },
}

impl Scale {
    /// Drawing coordinate of a data value; `None` for NaN and ±∞ on linear axes (and
    /// NaN or +∞ on log axes, where −∞ and non-positive values go to the floor).
    pub(crate) fn to_axis(self, v: f64) -> Option<f64> {
        match self {
            Scale::Linear => v.is_finite().then_some(v),
            Scale::Log { floor } => {
                if v.is_nan() || v == f64::INFINITY {
                    None
                } else {
                    Some(v.max(floor).log10())
                }
            }
        }
    }

    /// The range drawn for data spanning `[lo, hi]` in drawing coordinates: whole
    /// decades on log axes, 5 % padding on linear axes unless `tight`.
    pub(crate) fn nice_range(self, lo: f64, hi: f64, tight: bool) -> (f64, f64) {
        let (mut lo, mut hi) = (lo, hi);
        match self {
            Scale::Log { .. } => {
                lo = (lo + 1e-9).floor();
                hi = (hi - 1e-9).ceil();
                if hi <= lo {
                    lo -= 1.0;
                    hi += 1.0;
                }
            }
            Scale::Linear => {
                if hi <= lo {
                    let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
                    lo -= d;
                    hi += d;
                } else if !tight {
                    let d = 0.05 * (hi - lo);
                    lo -= d;
                    hi += d;
                }
            }
        }
        (lo, hi)
    }

    /// Tick label of drawing coordinate `v` on an axis spanning `span` drawing units.
    pub(crate) fn label(self, v: f64, span: f64) -> String {
        match self {
            Scale::Linear => linear_label(v, span),
            Scale::Log { .. } => {
                let r = v.round();
                if (v - r).abs() < 1e-6 {
                    power_of_ten(r as i32)
                } else {
                    let x = 10f64.powf(v);
                    format!("{x:.0e}")
                }
            }
        }
    }
}

/// `v` with as many decimals as ticks a tenth of `span` apart need.
fn linear_label(v: f64, span: f64) -> String {
    let step = (span / 10.0).abs().max(f64::MIN_POSITIVE);
    let mag = v.abs().max(step);
    if !(1e-4..1e6).contains(&mag) {
        return format!("{v:.1e}");
    }
    let decimals = (-(step.log10().floor())).clamp(0.0, 8.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// `10ᵏ` with Unicode superscripts.
fn power_of_ten(k: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if k < 0 {
        s.push('⁻');
    }
    for d in k.unsigned_abs().to_string().bytes() {
        s.push(SUP[(d - b'0') as usize]);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_axis_clamps_non_positive_values_to_the_floor() {
        let s = Scale::Log { floor: 1e-17 };
        assert_eq!(s.to_axis(0.0), Some(-17.0));
        assert_eq!(s.to_axis(-3.0), Some(-17.0));
        assert_eq!(s.to_axis(f64::NEG_INFINITY), Some(-17.0));
        assert_eq!(s.to_axis(f64::NAN), None);
        assert!((s.to_axis(1e-3).unwrap() + 3.0).abs() < 1e-12);
    }

    #[test]
    fn labels() {
        let s = Scale::Log { floor: 1e-17 };
        assert_eq!(s.label(-12.0, 10.0), "10⁻¹²");
        assert_eq!(s.label(0.0, 10.0), "10⁰");
        assert_eq!(Scale::Linear.label(0.5, 1.3), "0.5");
        assert_eq!(Scale::Linear.label(-0.0001, 1.3), "0.0");
        assert_eq!(Scale::Linear.label(20.0, 40.0), "20");
    }

    #[test]
    fn ranges() {
        let s = Scale::Log { floor: 1e-17 };
        assert_eq!(s.nice_range(-16.3, 0.2, false), (-17.0, 1.0));
        assert_eq!(s.nice_range(-2.0, -2.0, false), (-3.0, -1.0));
        assert_eq!(Scale::Linear.nice_range(0.2, 1.5, true), (0.2, 1.5));
    }
}
