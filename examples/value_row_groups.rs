//! Prints, for each operator of a scene, the runs and distinct value rows of the
//! stencil storage and how many of its rows lie in uniform pieces: stretches of at
//! least 8 rows with one value row, which the run kernel steps as a
//! constant-coefficient stencil (`src/stepper/uniform_block.rs`) without reading a
//! per-row value start.
//!
//! ```text
//! cargo run --release --example value_row_groups [-- SCENE.toml]
//! ```
//! Default scene: `bench/scenes/tmz_n1000.toml`.

use sph_op::scene::parse_scene;
use sph_op::simulation::Simulation;
use sph_op::stepper::ValueStore;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "bench/scenes/tmz_n1000.toml".into());
    let text = std::fs::read_to_string(&path)?;
    let dir = Path::new(&path).parent().unwrap_or(Path::new("."));
    let sim = Simulation::new(parse_scene(&text, &path, dir)?)?;
    let (se, sh) = sim.stepper.operator_storage();
    for (name, store) in [("C_EH", se), ("C_HE", sh)] {
        match store {
            ValueStore::Stencil(op) => println!(
                "{name}: stencil storage, {} runs, {} value rows, {} of {} rows in uniform pieces",
                op.runs(),
                op.value_rows(),
                op.uniform_rows(),
                op.rows()
            ),
            _ => println!("{name}: not stored as stencil runs"),
        }
    }
    Ok(())
}
