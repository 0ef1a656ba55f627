//! Snapshots for ParaView (`output.format` containing `"vtk"`): the snapshot
//! components grouped by the particle set they live on and by field (E at half steps,
//! H at whole steps), one `.vtu` per group and snapshot and one `.pvd` time series per
//! group ([`crate::io::write_vtu_points`], [`crate::io::write_pvd`]).
//!
//! A group holding every E (H) component of the polarization is called `E` (`H`),
//! otherwise it is named by its components (`Hx`, `HxHy`). Its files are
//! `snapshots/<group>_<step>.vtu` (point arrays named after the components) and
//! `<group>.pvd` beside `summary.json`, rewritten at every snapshot so that an
//! interrupted run leaves a series of the snapshots written so far. With
//! `output.slice` a group holds the particles of its slice only.

use crate::error::Result;
use crate::io::{write_pvd, write_vtu_points};
use crate::particles::{Arrangement, Component, ParticleSet, Polarization};
use crate::stepper::Stepper;
use std::path::{Path, PathBuf};

/// One particle set's snapshot components of one field.
struct VtkGroup {
    name: String,
    electric: bool,
    set: usize,
    components: Vec<Component>,
    /// The slice's particle indices within the set, and the slice's particles.
    slice: Option<(Vec<usize>, ParticleSet)>,
    /// (time, file relative to the run folder) of every snapshot written.
    series: Vec<(f64, String)>,
}

/// The VTK outputs of one run.
pub(super) struct VtkSnapshots {
    groups: Vec<VtkGroup>,
}

impl VtkSnapshots {
    /// Groups `comps` (with their `slices`, as the `.npy` snapshots use them).
    pub(super) fn new(
        pol: Polarization,
        arrangement: &Arrangement,
        stepper: &Stepper,
        comps: &[Component],
        slices: &[Option<Vec<usize>>],
    ) -> VtkSnapshots {
        let mut groups: Vec<VtkGroup> = Vec::new();
        for (&c, slice) in comps.iter().zip(slices) {
            let set = stepper.block(c).expect("component").set;
            let electric = c.is_electric();
            match groups
                .iter_mut()
                .find(|g| g.set == set && g.electric == electric)
            {
                Some(g) => g.components.push(c),
                None => groups.push(VtkGroup {
                    name: String::new(),
                    electric,
                    set,
                    components: vec![c],
                    slice: slice
                        .as_ref()
                        .map(|idx| (idx.clone(), arrangement.sets[set].permuted(idx))),
                    series: Vec::new(),
                }),
            }
        }
        for g in &mut groups {
            let all = if g.electric {
                pol.e_components()
            } else {
                pol.h_components()
            };
            let whole =
                g.components.len() == all.len() && all.iter().all(|c| g.components.contains(c));
            g.name = if whole {
                (if g.electric { "E" } else { "H" }).to_string()
            } else {
                g.components.iter().map(|c| c.name()).collect()
            };
        }
        VtkSnapshots { groups }
    }

    /// The time-series files written (relative to the run folder): one per group
    /// once a snapshot was written.
    pub(super) fn series_files(&self) -> Vec<String> {
        self.groups
            .iter()
            .filter(|g| !g.series.is_empty())
            .map(|g| format!("{}.pvd", g.name))
            .collect()
    }

    /// Writes the current fields of every group into `run_dir/snapshots/` and
    /// rewrites the groups' `.pvd` files; returns the last `.vtu` written.
    pub(super) fn write(
        &mut self,
        run_dir: &Path,
        arrangement: &Arrangement,
        stepper: &Stepper,
    ) -> Result<PathBuf> {
        let step = stepper.steps();
        let mut last = run_dir.to_path_buf();
        for g in &mut self.groups {
            let field = if g.electric { stepper.e() } else { stepper.h() };
            let values: Vec<Vec<f64>> = g
                .components
                .iter()
                .map(|&c| {
                    let blk = stepper.block(c).expect("component");
                    let all = &field[blk.offset..blk.offset + blk.len];
                    match &g.slice {
                        Some((idx, _)) => idx.iter().map(|&i| all[i]).collect(),
                        None => all.to_vec(),
                    }
                })
                .collect();
            let fields: Vec<(&str, &[f64])> = g
                .components
                .iter()
                .zip(&values)
                .map(|(c, v)| (c.name(), &v[..]))
                .collect();
            let set = match &g.slice {
                Some((_, points)) => points,
                None => &arrangement.sets[g.set],
            };
            let file = format!("snapshots/{}_{step:06}.vtu", g.name);
            let path = run_dir.join(&file);
            write_vtu_points(&path, set, &fields)?;
            let time = if g.electric {
                stepper.time_e()
            } else {
                stepper.time_h()
            };
            g.series.push((time, file));
            write_pvd(&run_dir.join(format!("{}.pvd", g.name)), &g.series)?;
            last = path;
        }
        Ok(last)
    }
}
