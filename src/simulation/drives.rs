//! Scene sources → stepper drives.

use super::plane_wave::{plane_wave_drives, IncidentWave};
use crate::error::Result;
use crate::materials::MaterialMap;
use crate::maxwell::{CurlRows, Medium};
use crate::particles::{Arrangement, Component};
use crate::scene::{component_of, Scene, SourceKind, SpatialLaw};
use crate::source::Signal;
use crate::stepper::{Drive, DriveMode, DriveSignal};
use std::sync::Arc;

/// The particle a point source or probe acts on: the nearest one of the component's
/// set, and its index in the E or H vector.
pub fn nearest_entry(
    arr: &Arrangement,
    ops: &CurlRows<'_>,
    c: Component,
    p: &[f64],
) -> (usize, usize) {
    let block = ops.block(c).expect("component in operators");
    let set = &arr.sets[block.set];
    let mut q = [0.0; 3];
    q[..p.len()].copy_from_slice(p);
    let k = set.nearest(q).expect("non-empty set");
    (k, block.offset + k)
}

/// Builds the drives of every `[[source]]` (currents scaled by the local ε or μ of
/// `materials`), and the incident wave of the first plane
/// wave source, if any (the reference of the DFT normalisation).
pub fn build_drives(
    scene: &Scene,
    arr: &Arrangement,
    ops: &CurlRows<'_>,
    eps: f64,
    mu: f64,
    materials: Option<&MaterialMap>,
) -> Result<(Vec<Drive>, Option<IncidentWave>)> {
    let dt = ops.dt;
    let c_light = 1.0 / (eps * mu).sqrt();
    let mut drives = Vec::new();
    let mut incident = None;
    for (n, s) in scene.sources.iter().enumerate() {
        if s.kind == SourceKind::PlaneWave {
            let (wave, pair) = plane_wave_drives(s, n, arr, ops, Medium { eps, mu })?;
            incident.get_or_insert(wave);
            drives.extend(pair);
            continue;
        }
        let c = component_of(
            &s.component,
            scene.domain.polarization,
            &format!("source[{n}].component"),
        )?;
        let on_e = c.is_electric();
        let profile = s.profile.clone();
        let until = profile.active_until();
        let signal: DriveSignal = Arc::new(move |t| Signal::value(&profile, t));
        let block = ops.block(c).expect("component");
        let set = &arr.sets[block.set];
        let drive = match s.kind {
            SourceKind::Hard => {
                let (_, idx) = nearest_entry(arr, ops, c, &s.position);
                Drive {
                    on_e,
                    entries: vec![(idx, 1.0, 0.0)],
                    mode: DriveMode::Impose,
                    signal,
                    until,
                    max_steps: None,
                }
            }
            SourceKind::Current => {
                let (k, idx) = nearest_entry(arr, ops, c, &s.position);
                // The local ε or μ of the particle when it lies in an object.
                let material = match (materials, on_e) {
                    (Some(m), true) => crate::units::EPS0 * m.eps_r[idx],
                    (Some(m), false) => crate::units::MU0 * m.mu_r[idx],
                    (None, true) => eps,
                    (None, false) => mu,
                };
                let a = -dt / (material * set.volumes()[k]);
                Drive {
                    on_e,
                    entries: vec![(idx, a, 0.0)],
                    mode: DriveMode::Add,
                    signal,
                    until,
                    max_steps: None,
                }
            }
            SourceKind::Region => {
                let r_min = s.radius_min.unwrap_or(scene.domain.dx);
                let r_max = s.radius_max.unwrap_or(f64::INFINITY);
                let mut entries = Vec::new();
                for k in 0..set.len() {
                    let p = set.position(k);
                    let r = (0..set.dim())
                        .map(|a| (p[a] - s.position[a]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    if r > r_max {
                        continue;
                    }
                    let amp = match s.law {
                        SpatialLaw::Uniform => s.amplitude,
                        SpatialLaw::InverseR => s.amplitude / r.max(r_min),
                    };
                    let delay = if s.retarded { r / c_light } else { 0.0 };
                    entries.push((block.offset + k, amp, delay));
                }
                Drive {
                    on_e,
                    entries,
                    mode: DriveMode::Impose,
                    signal,
                    until: f64::INFINITY,
                    max_steps: Some(s.steps),
                }
            }
            SourceKind::PlaneWave => unreachable!("handled above"),
        };
        drives.push(drive);
    }
    Ok((drives, incident))
}

/// Time after which no drive acts any more (for the energy-drift window).
pub fn drives_end(drives: &[Drive], dt: f64) -> f64 {
    drives
        .iter()
        .map(|d| {
            let by_steps = d.max_steps.map_or(f64::INFINITY, |k| (k as f64 + 1.0) * dt);
            d.until.min(by_steps)
        })
        .fold(0.0, f64::max)
}
