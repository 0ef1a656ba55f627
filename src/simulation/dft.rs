//! Running DFTs of field components (`[[dft]]`), normalised by the incident wave.

use super::plane_wave::IncidentWave;
use crate::error::Result;
use crate::io::{write_atomic, write_npy_c128};
use crate::maxwell::CurlRows;
use crate::particles::{Component, Polarization};
use crate::scene::{component_of, Scene};
use num_complex::Complex64;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;

/// One transformed component at one frequency.
#[derive(Debug, Clone)]
struct DftChannel {
    component: Component,
    offset: usize,
    frequency: f64,
    index: usize,
    sum: Vec<Complex64>,
    /// Σ_n A s(t_n − t₀) e^{iωt_n} Δt of the incident reference component at the
    /// phase origin, sampled at this component's stage times.
    incident: Complex64,
}

/// What `dft/index.json` lists per file.
#[derive(Debug, Clone, Serialize)]
pub struct DftFile {
    /// Component.
    pub component: String,
    /// Index in the file name.
    pub index: usize,
    /// Frequency (Hz).
    pub frequency: f64,
    /// File, relative to the output folder.
    pub file: String,
    /// Whether the values are divided by the incident wave's transform.
    pub normalised: bool,
}

/// The running transforms of a run.
///
/// After each step, `F_i += u_i(t) e^{2πi f t} Δt` with t the stage time of the
/// component (E at (n − ½)Δt, H at nΔt). With a plane-wave source, every channel is
/// divided at the end by the transform of the incident reference component (Ex, Ez or
/// Hz) at the phase origin sampled at the same times, so the incident wave alone has
/// amplitude 1 and phase 0 there (E components of TEz then carry the factor η, H
/// components of TMz 1/η). Without one, the raw sums are written (units of the field
/// times seconds).
#[derive(Debug, Clone, Default)]
pub struct DftAccumulator {
    channels: Vec<DftChannel>,
    incident: Option<IncidentWave>,
}

impl DftAccumulator {
    /// The channels of the scene's `[[dft]]` tables.
    pub fn new(
        scene: &Scene,
        ops: &CurlRows<'_>,
        incident: Option<IncidentWave>,
    ) -> Result<DftAccumulator> {
        let pol: Polarization = scene.domain.polarization;
        let mut channels: Vec<DftChannel> = Vec::new();
        for (k, d) in scene.dfts.iter().enumerate() {
            let comps: Vec<Component> = if d.components.is_empty() {
                pol.components()
            } else {
                d.components
                    .iter()
                    .enumerate()
                    .map(|(j, c)| component_of(c, pol, &format!("dft[{k}].components[{j}]")))
                    .collect::<Result<_>>()?
            };
            // Refused before allocating: one complex128 per particle and frequency.
            let entries: f64 = comps
                .iter()
                .map(|&c| ops.block(c).map_or(0, |b| b.len) as f64)
                .sum::<f64>()
                * d.frequencies.len() as f64;
            crate::memory::check_budget(
                16.0 * entries,
                &format!("the running DFTs of dft[{k}] ({entries:.3e} complex values)"),
                &format!("dft[{k}].frequencies"),
                true,
            )?;
            for &c in &comps {
                let blk = ops.block(c).expect("component in operators");
                for &f in &d.frequencies {
                    let index = channels.iter().filter(|ch| ch.component == c).count();
                    channels.push(DftChannel {
                        component: c,
                        offset: blk.offset,
                        frequency: f,
                        index,
                        sum: crate::memory::try_vec(
                            blk.len,
                            Complex64::new(0.0, 0.0),
                            &format!("dft[{k}]"),
                        )?,
                        incident: Complex64::new(0.0, 0.0),
                    });
                }
            }
        }
        Ok(DftAccumulator { channels, incident })
    }

    /// Whether there is nothing to transform.
    pub fn is_empty(&self) -> bool {
        self.channels.is_empty()
    }

    /// Adds the fields after a step: E at `te`, H at `th`, step `dt`.
    pub fn accumulate(&mut self, e: &[f64], h: &[f64], te: f64, th: f64, dt: f64) {
        let inc = self.incident.clone();
        for ch in &mut self.channels {
            let electric = ch.component.is_electric();
            let (field, t) = if electric { (e, te) } else { (h, th) };
            let w = Complex64::from_polar(dt, 2.0 * PI * ch.frequency * t);
            let src = &field[ch.offset..ch.offset + ch.sum.len()];
            if ch.sum.len() > 1 << 14 {
                ch.sum
                    .par_iter_mut()
                    .zip(src.par_iter())
                    .for_each(|(s, &u)| *s += w * u);
            } else {
                ch.sum.iter_mut().zip(src).for_each(|(s, &u)| *s += w * u);
            }
            if let Some(wave) = &inc {
                let r = IncidentWave::reference_component(wave.polarization);
                ch.incident += w * wave.value(r, &wave.origin[..wave.polarization.dim()], t);
            }
        }
    }

    /// The normalised transform of `component` at channel `index` (see the type docs).
    pub fn values(&self, component: Component, index: usize) -> Option<Vec<Complex64>> {
        let ch = self
            .channels
            .iter()
            .find(|c| c.component == component && c.index == index)?;
        Some(self.normalised(ch))
    }

    /// The frequency of `component`'s channel `index`.
    pub fn frequency(&self, component: Component, index: usize) -> Option<f64> {
        self.channels
            .iter()
            .find(|c| c.component == component && c.index == index)
            .map(|c| c.frequency)
    }

    fn normalised(&self, ch: &DftChannel) -> Vec<Complex64> {
        match &self.incident {
            Some(_) if ch.incident.norm() > 0.0 => ch.sum.iter().map(|v| v / ch.incident).collect(),
            _ => ch.sum.clone(),
        }
    }

    /// Writes `dft/<component>_<index>.npy` and `dft/index.json` under `dir`; returns
    /// the files written, relative to `dir`. A component whose particles were given in
    /// another order than stepped (`given_order(c) = Some(u)`, entry `i` at stepped
    /// index `u[i]`) is written in the order given, as its `coords_<C>.npy`.
    pub fn write<'s>(
        &self,
        dir: &Path,
        given_order: impl Fn(Component) -> Option<&'s [usize]>,
    ) -> Result<Vec<String>> {
        if self.channels.is_empty() {
            return Ok(Vec::new());
        }
        let sub = dir.join("dft");
        std::fs::create_dir_all(&sub).map_err(|e| crate::Error::io(&sub, e))?;
        let mut listed = Vec::new();
        let mut files = Vec::new();
        for ch in &self.channels {
            let name = format!("dft/{}_{}.npy", ch.component.name(), ch.index);
            let values = self.normalised(ch);
            let values = match given_order(ch.component) {
                Some(order) => order.iter().map(|&k| values[k]).collect(),
                None => values,
            };
            write_npy_c128(&dir.join(&name), &values)?;
            listed.push(DftFile {
                component: ch.component.name().into(),
                index: ch.index,
                frequency: ch.frequency,
                file: name.clone(),
                normalised: self.incident.is_some() && ch.incident.norm() > 0.0,
            });
            files.push(name);
        }
        let text = serde_json::to_string_pretty(&listed).expect("index serialises");
        write_atomic(&sub.join("index.json"), text.as_bytes())?;
        files.push("dft/index.json".into());
        Ok(files)
    }
}
