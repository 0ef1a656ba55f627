//! The jittered TMz Yee patch of the global-correction tests.

/// A TMz Yee patch of 24 × 24 cells of 0.1 m (seed 7) with the cubic kernel at b/Δx
/// `b`, the global correction, and 10 steps.
pub fn tmz_patch(jitter: f64, b: &str) -> String {
    format!(
        r#"
[domain]
polarization = "tmz"
layout = "yee"
size = [2.4, 2.4]
dx = 0.1
jitter = {jitter}
seed = 7
[kernel]
name = "cubic"
b = {b}
correction = "global"
[time]
steps = 10
"#
    )
}
