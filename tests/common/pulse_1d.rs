//! The 1-D travelling Gaussian pulse of `data/scenes/validation_1d_pulse.toml` as scene
//! text, shared by the correction tests.

/// The pulse (width 1 m on a 60 m staggered line, Courant 0.9, compared with the exact
/// pulse after 100 ns) at spacing `dx`; `domain` goes into `[domain]` and `kernel` is
/// the body of `[kernel]`.
pub fn pulse_1d_scene(dx: f64, domain: &str, kernel: &str) -> String {
    format!(
        r#"
[domain]
polarization = "1d"
layout = "staggered"
size = [60.0]
dx = {dx}
{domain}
[kernel]
{kernel}
[time]
duration = 1.0006922855944561e-7
courant = 0.9
[initial]
center = 15.0
width = 1.0
direction = 1.0
amplitude = 1.0
[reference]
kind = "pulse_1d"
"#
    )
}
