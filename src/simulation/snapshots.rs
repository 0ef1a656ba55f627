//! Field snapshots of a run: which components (`output.components`), which particles
//! (`output.slice`), and the files (`snapshots/<C>_<step>.npy` with
//! `coords_<C>.npy`, and/or the VTK series of [`super::vtk_snapshots`]).

use super::run::Simulation;
use super::vtk_snapshots::VtkSnapshots;
use crate::error::Result;
use crate::io::{write_coordinates_npy, write_field_npy};
use crate::particles::Component;
use std::path::{Path, PathBuf};

impl Simulation {
    /// Components written in snapshots (`output.components`, default every component
    /// of the polarization).
    pub fn snapshot_components(&self) -> Vec<Component> {
        let pol = self.scene.domain.polarization;
        if self.scene.output.components.is_empty() {
            pol.components()
        } else {
            self.scene
                .output
                .components
                .iter()
                .filter_map(|c| Component::parse(c))
                .collect()
        }
    }

    /// The particles of component `c` written by its outputs, in the order written:
    /// those in the `output.slice` of the scene ([`Simulation::layer_indices`] of the
    /// slice's plane), in the order the particles were given
    /// ([`crate::particles::Arrangement::given_order`]). `None`: every particle, in the
    /// order stepped, which is the order given.
    pub fn slice_indices(&self, c: Component) -> Option<Vec<usize>> {
        match self.scene.output.slice.as_ref() {
            Some(slice) => {
                let axis = crate::scene::slice_axis(&self.scene, slice).ok()?;
                self.layer_indices(c, axis, slice.position)
            }
            None => self.given_order(c).map(<[usize]>::to_vec),
        }
    }

    /// The particles of component `c` in the layer one Δx thick around the plane
    /// `x_axis = position`: the indices within its set whose coordinate along `axis`
    /// lies in `[position − Δx/2, position + Δx/2)` (one layer of any lattice, whatever
    /// its staggering), in the order the particles were given.
    pub fn layer_indices(&self, c: Component, axis: usize, position: f64) -> Option<Vec<usize>> {
        let blk = self.stepper.block(c)?;
        let coords = self.arrangement.sets[blk.set].axis(axis);
        let half = 0.5 * self.arrangement.dx;
        let (lo, hi) = (position - half, position + half);
        let inside = |i: &usize| coords[*i] >= lo && coords[*i] < hi;
        Some(match self.given_order(c) {
            Some(order) => order.iter().copied().filter(inside).collect(),
            None => (0..coords.len()).filter(inside).collect(),
        })
    }

    /// The order component `c`'s particles were given in, when it is not the order
    /// stepped ([`crate::particles::Arrangement::given_order`] of its set).
    pub fn given_order(&self, c: Component) -> Option<&[usize]> {
        let blk = self.stepper.block(c)?;
        self.arrangement.given_order(blk.set)
    }
}

/// The snapshot outputs of one run.
pub(super) struct SnapshotWriter {
    comps: Vec<Component>,
    slices: Vec<Option<Vec<usize>>>,
    npy: bool,
    vtk: Option<VtkSnapshots>,
}

impl SnapshotWriter {
    /// The scene's snapshot components and slices; VTK files only when the run has an
    /// output folder (`to_folder`).
    pub(super) fn new(sim: &Simulation, to_folder: bool) -> Self {
        let comps = sim.snapshot_components();
        let slices: Vec<Option<Vec<usize>>> = comps.iter().map(|&c| sim.slice_indices(c)).collect();
        let vtk = (to_folder && sim.scene.output.writes_vtk()).then(|| {
            VtkSnapshots::new(
                sim.scene.domain.polarization,
                &sim.arrangement,
                &sim.stepper,
                &comps,
                &slices,
            )
        });
        SnapshotWriter {
            npy: sim.scene.output.writes_npy(),
            comps,
            slices,
            vtk,
        }
    }

    /// Writes `coords_<C>.npy` of every snapshot component into the run folder `dir`
    /// (`.npy` snapshots only); returns the file names.
    pub(super) fn write_coordinates(&self, sim: &Simulation, dir: &Path) -> Result<Vec<String>> {
        let mut files = Vec::new();
        if !self.npy {
            return Ok(files);
        }
        for (&c, slice) in self.comps.iter().zip(&self.slices) {
            let blk = sim.stepper.block(c).expect("component");
            let name = format!("coords_{}", c.name());
            let set = &sim.arrangement.sets[blk.set];
            match slice {
                Some(idx) => write_coordinates_npy(dir, &name, &set.permuted(idx))?,
                None => write_coordinates_npy(dir, &name, set)?,
            };
            files.push(format!("{name}.npy"));
        }
        Ok(files)
    }

    /// Writes one snapshot of the current fields into the run folder `run_dir`;
    /// returns the last file written.
    pub(super) fn write(&mut self, sim: &Simulation, run_dir: &Path) -> Result<PathBuf> {
        let dir = run_dir.join("snapshots");
        let mut last = dir.clone();
        if self.npy {
            for (&c, slice) in self.comps.iter().zip(&self.slices) {
                let blk = sim.stepper.block(c).expect("component");
                let f = if c.is_electric() {
                    sim.stepper.e()
                } else {
                    sim.stepper.h()
                };
                let all = &f[blk.offset..blk.offset + blk.len];
                let name = format!("{}_{:06}", c.name(), sim.stepper.steps());
                last = match slice {
                    Some(idx) => {
                        let values: Vec<f64> = idx.iter().map(|&i| all[i]).collect();
                        write_field_npy(&dir, &name, &values)?
                    }
                    None => write_field_npy(&dir, &name, all)?,
                };
            }
        }
        if let Some(v) = self.vtk.as_mut() {
            last = v.write(run_dir, &sim.arrangement, &sim.stepper)?;
        }
        Ok(last)
    }

    /// The `.pvd` series written (relative to the run folder).
    pub(super) fn series_files(&self) -> Vec<String> {
        self.vtk
            .as_ref()
            .map(VtkSnapshots::series_files)
            .unwrap_or_default()
    }
}
