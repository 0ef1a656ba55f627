//! Counts, for each operator of a scene, the groups of 8 consecutive rows whose
//! values are bitwise equal: the groups where the stencil run kernel broadcasts one
//! value row instead of gathering one per row (`src/stepper/stencil.rs`), and the
//! runs and distinct value rows of the stencil storage.
//!
//! ```text
//! cargo run --release --example value_row_groups [-- SCENE.toml]
//! ```
//! Default scene: `bench/scenes/tmz_n1000.toml`.

use sph_op::operator::SparseMatrix;
use sph_op::scene::parse_scene;
use sph_op::simulation::Simulation;
use sph_op::stepper::ValueStore;
use std::path::Path;

/// Groups `8k .. 8k + 8` of `m` whose rows have bitwise-equal value lists, and the
/// number of such groups.
fn uniform_groups(m: &SparseMatrix) -> (usize, usize) {
    let bits = |i: usize| -> Vec<u64> {
        m.outer_view(i)
            .map(|r| r.data().iter().map(|x| x.to_bits()).collect())
            .unwrap_or_default()
    };
    let groups = m.rows() / 8;
    let uniform = (0..groups)
        .filter(|&g| {
            let first = bits(8 * g);
            (1..8).all(|l| bits(8 * g + l) == first)
        })
        .count();
    (uniform, groups)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "bench/scenes/tmz_n1000.toml".into());
    let text = std::fs::read_to_string(&path)?;
    let dir = Path::new(&path).parent().unwrap_or(Path::new("."));
    let sim = Simulation::new(parse_scene(&text, &path, dir)?)?;
    let (se, sh) = sim.stepper.operator_storage();
    for (name, store) in [("C_EH", se), ("C_HE", sh)] {
        if let ValueStore::Stencil(op) = store {
            println!(
                "{name}: stencil storage, {} runs, {} value rows",
                op.runs(),
                op.value_rows()
            );
        }
    }
    let ops = sim.stepper.operators().clone();
    for (name, m) in [("C_EH", &ops.c_eh), ("C_HE", &ops.c_he)] {
        let (uniform, groups) = uniform_groups(m);
        println!("{name}: {uniform} of {groups} 8-row groups share one value row");
    }
    Ok(())
}
