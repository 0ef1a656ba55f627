//! Writes the particle sets of a scene (after its grading, jitter and volumes) as
//! particle CSV files, one per set, named by the components on it:
//! `PREFIX_Ex.csv`, `PREFIX_Hy.csv` in 1-D, `PREFIX_Ez.csv`, `PREFIX_Hx.csv`, … on a
//! 2-D Yee layout. The files are what `domain.particles` reads (`x[,y[,z]],volume`,
//! every number in shortest round-trip form, so the same bits come back).
//!
//! ```text
//! cargo run --release --example write_particle_sets -- SCENE.toml PREFIX
//! ```
//! The scene is assembled in full (the sets are those its operators use).

use sph_op::io::write_particles_csv;
use sph_op::scene::load_scene;
use sph_op::simulation::Model;
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, prefix] = args.as_slice() else {
        return Err("usage: write_particle_sets SCENE.toml PREFIX".into());
    };
    let model = Model::build(&load_scene(Path::new(scene))?)?;
    let arr = &model.arrangement;
    for (k, set) in arr.sets.iter().enumerate() {
        let names: Vec<&str> = arr
            .component_set
            .iter()
            .filter(|(_, s)| *s == k)
            .map(|(c, _)| c.name())
            .collect();
        let path = PathBuf::from(format!("{prefix}_{}.csv", names.join("_")));
        write_particles_csv(&path, set)?;
        println!(
            "{}: {} particles ({})",
            path.display(),
            set.len(),
            names.join(", ")
        );
    }
    Ok(())
}
