//! Plane waves by total-field/scattered-field (TF/SF) injection on any operator pair.
//!
//! The domain is split by a box into a total-field region (inside, closed) and a
//! scattered-field region. Every stored entry `C_ij` of `C_EH` or `C_HE` whose row i
//! and column j lie on different sides reads a field of the wrong kind; the injection
//! adds the missing incident part (Taflove & Hagness, 3rd ed., §5.6, written here for a
//! general sparse operator instead of the Yee stencil):
//!
//! ```text
//! row inside,  column outside:  f_i += C_ij g_j^inc(t)
//! row outside, column inside:   f_i −= C_ij g_j^inc(t)
//! ```
//! with `g^inc` the incident H (for E rows, at t^n) or E (for H rows, at t^{n+½}). The
//! incident wave is the exact plane wave of the homogeneous medium,
//! `u(x, t) = p · s(t − k̂·(x − x₀)/c − t₀)`, with the component factors `p` of
//! [`IncidentWave::factor`]. Since the discrete wave travels at the discrete phase
//! speed, the cancellation outside the box is exact only up to the scheme's
//! dispersion error (the leakage is reported by `tests/plane_wave.rs`). `t₀` makes the
//! front enter the box at t = 0 at its upstream corner, so the fields start at rest.

use crate::error::{Error, Result};
use crate::maxwell::{CurlRows, Medium};
use crate::particles::{Arrangement, Component, Polarization};
use crate::scene::SourceSpec;
use crate::source::Signal;
use crate::stepper::{Drive, DriveMode, DriveSignal};
use std::sync::Arc;

/// An incident plane wave.
#[derive(Clone)]
pub struct IncidentWave {
    /// Polarization of the wave: the scene's in 1-D and 2-D; in 3-D, TMz for a wave
    /// given by its Ez amplitude (E ∥ z, k̂ in the (x, y) plane) and TEz for one given
    /// by its Hz amplitude (H ∥ z), whose component factors are those of the 2-D case.
    pub polarization: Polarization,
    /// Unit propagation vector k̂ (in 1-D only the first entry, ±1).
    pub direction: [f64; 2],
    /// Phase origin x₀ (m).
    pub origin: [f64; 2],
    /// Time shift t₀ (s): the incident field at x₀ is `A s(t − t₀)`.
    pub t0: f64,
    /// Speed c (m/s) and impedance η (Ω) of the medium.
    pub c: f64,
    /// Impedance η = √(μ/ε) (Ω).
    pub eta: f64,
    /// Amplitude A of the reference component (Ex in 1-D, Ez in TMz, Hz in TEz).
    pub amplitude: f64,
    /// The time profile s.
    pub signal: DriveSignal,
}

impl std::fmt::Debug for IncidentWave {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IncidentWave")
            .field("direction", &self.direction)
            .field("origin", &self.origin)
            .field("t0", &self.t0)
            .finish()
    }
}

impl IncidentWave {
    /// The reference component that carries the amplitude: Ex (1-D), Ez (TMz and, by
    /// default, 3-D), Hz (TEz).
    pub fn reference_component(p: Polarization) -> Component {
        match p {
            Polarization::OneD => Component::Ex,
            Polarization::TMz | Polarization::ThreeD => Component::Ez,
            Polarization::TEz => Component::Hz,
        }
    }

    /// The polarization of a wave of reference component `c` in a scene of
    /// polarization `p` (see [`IncidentWave::polarization`]).
    pub fn wave_polarization(p: Polarization, c: Component) -> Polarization {
        match (p, c) {
            (Polarization::ThreeD, Component::Hz) => Polarization::TEz,
            (Polarization::ThreeD, _) => Polarization::TMz,
            (p, _) => p,
        }
    }

    /// Factor p of component `c` relative to the reference component, from
    /// H = k̂ × E / η and E = −η k̂ × H (k̂ = (cos θ, sin θ)):
    /// TMz: `Ez = 1, Hx = sin θ/η, Hy = −cos θ/η`; TEz: `Hz = 1, Ex = −η sin θ,
    /// Ey = η cos θ`; 1-D (along z, k̂ = ±1): `Ex = 1, Hy = ±1/η`.
    pub fn factor(&self, c: Component) -> f64 {
        let [kx, ky] = self.direction;
        match (self.polarization, c) {
            (Polarization::OneD, Component::Ex) => 1.0,
            (Polarization::OneD, Component::Hy) => kx / self.eta,
            (Polarization::TMz, Component::Ez) => 1.0,
            (Polarization::TMz, Component::Hx) => ky / self.eta,
            (Polarization::TMz, Component::Hy) => -kx / self.eta,
            (Polarization::TEz, Component::Hz) => 1.0,
            (Polarization::TEz, Component::Ex) => -self.eta * ky,
            (Polarization::TEz, Component::Ey) => self.eta * kx,
            _ => 0.0,
        }
    }

    /// Delay of the wave at `x` relative to t = 0: `k̂·(x − x₀)/c + t₀`.
    pub fn delay(&self, x: &[f64]) -> f64 {
        let mut s = 0.0;
        for (a, xa) in x.iter().enumerate().take(2) {
            s += self.direction[a] * (xa - self.origin[a]);
        }
        s / self.c + self.t0
    }

    /// Value of component `c` of the incident wave at `x` and time `t`.
    pub fn value(&self, c: Component, x: &[f64], t: f64) -> f64 {
        self.amplitude * self.factor(c) * (self.signal)(t - self.delay(x))
    }
}

fn inside(x: &[f64], lo: &[f64], hi: &[f64]) -> bool {
    x.iter()
        .zip(lo.iter().zip(hi))
        .all(|(v, (l, h))| *v >= *l && *v <= *h)
}

/// The incident wave of source `s` (number `n`) and the two TF/SF drives (E rows and
/// H rows) on the operators, which must already be scaled to the run's dt.
///
/// # Errors
/// A missing or malformed `total_field_box`, an angle other than 0 or 180 in 1-D.
pub fn plane_wave_drives(
    s: &SourceSpec,
    n: usize,
    arr: &Arrangement,
    ops: &CurlRows<'_>,
    medium: Medium,
) -> Result<(IncidentWave, Vec<Drive>)> {
    let pol = arr.polarization;
    let dim = pol.dim();
    let key = |k: &str| format!("source[{n}].{k}");
    let bx = s.total_field_box.as_ref().ok_or_else(|| {
        Error::scene(
            key("total_field_box"),
            "a plane wave needs the total-field box [[min...], [max...]]",
        )
    })?;
    if bx.len() != 2 || bx.iter().any(|c| c.len() != dim) {
        return Err(Error::scene(
            key("total_field_box"),
            format!("expected two corners of {dim} coordinates"),
        ));
    }
    let (lo, hi) = (&bx[0], &bx[1]);
    if lo.iter().zip(hi).any(|(l, h)| l >= h) {
        return Err(Error::scene(
            key("total_field_box"),
            "the first corner must be below the second on every axis",
        ));
    }
    let theta = s.angle.to_radians();
    let direction = if dim == 1 {
        if s.angle == 0.0 {
            [1.0, 0.0]
        } else if s.angle == 180.0 {
            [-1.0, 0.0]
        } else {
            return Err(Error::scene(
                key("angle"),
                format!(
                    "a 1-D plane wave travels at 0 (+z) or 180 (−z) degrees, got {}",
                    s.angle
                ),
            ));
        }
    } else {
        [theta.cos(), theta.sin()]
    };
    // k̂ lies in the (x, y) plane: z (3-D) does not enter the phase.
    let plane = dim.min(2);
    let mut origin = [0.0; 2];
    origin[..plane].copy_from_slice(&s.position[..plane]);
    // t0: the latest corner-to-origin advance, so every box point starts at rest.
    let mut t0: f64 = 0.0;
    for corner in 0..(1usize << plane) {
        let mut proj = 0.0;
        for a in 0..plane {
            let v = if corner >> a & 1 == 1 { hi[a] } else { lo[a] };
            proj += direction[a] * (v - origin[a]);
        }
        t0 = t0.max(-proj * medium.c().recip());
    }
    let profile = s.profile.clone();
    let signal: DriveSignal = Arc::new(move |t| Signal::value(&profile, t));
    let reference = crate::scene::component_of(&s.component, pol, &key("component"))?;
    let wave = IncidentWave {
        polarization: IncidentWave::wave_polarization(pol, reference),
        direction,
        origin,
        t0,
        c: medium.c(),
        eta: (medium.mu / medium.eps).sqrt(),
        amplitude: s.amplitude,
        signal: signal.clone(),
    };
    let positions = |blocks: &[crate::maxwell::ComponentBlock]| {
        let mut out: Vec<([f64; 3], Component)> = Vec::new();
        for b in blocks {
            let set = &arr.sets[b.set];
            for i in 0..set.len() {
                out.push((set.position(i), b.component));
            }
        }
        out
    };
    let e_pos = positions(ops.e_blocks);
    let h_pos = positions(ops.h_blocks);
    let mut max_delay: f64 = 0.0;
    let mut side = |m: &dyn crate::operator::RowEntries,
                    rows: &[([f64; 3], Component)],
                    cols: &[([f64; 3], Component)]| {
        let mut entries = Vec::new();
        let (mut hint, mut buffer) = (0, crate::operator::RowBuffer::default());
        for (i, row) in rows.iter().enumerate().take(m.rows()) {
            let in_i = inside(&row.0[..dim], lo, hi);
            let (idx, vals) = m.row(i, &mut hint, &mut buffer);
            for (&j, &v) in idx.iter().zip(vals) {
                let (xj, cj) = &cols[j as usize];
                let in_j = inside(&xj[..dim], lo, hi);
                if in_i == in_j || v == 0.0 {
                    continue;
                }
                let sign = if in_i { 1.0 } else { -1.0 };
                let a = sign * v * wave.amplitude * wave.factor(*cj);
                if a != 0.0 {
                    let tau = wave.delay(&xj[..dim]);
                    max_delay = max_delay.max(tau);
                    entries.push((i, a, tau));
                }
            }
        }
        entries
    };
    let e_entries = side(ops.c_eh, &e_pos, &h_pos);
    let h_entries = side(ops.c_he, &h_pos, &e_pos);
    if e_entries.is_empty() && h_entries.is_empty() {
        return Err(Error::scene(
            key("total_field_box"),
            "no operator entry crosses the box: it must lie inside the domain with particles on both sides",
        ));
    }
    let until = s.profile.active_until() + max_delay;
    let drive = |on_e: bool, entries| Drive {
        on_e,
        entries,
        mode: DriveMode::Add,
        signal: signal.clone(),
        until,
        max_steps: None,
    };
    Ok((
        wave.clone(),
        vec![drive(true, e_entries), drive(false, h_entries)],
    ))
}
