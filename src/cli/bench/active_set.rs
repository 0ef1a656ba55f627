//! The active set on the paper's 2-D scene: time and rows updated with and without it,
//! and whether the fields agree.

use sph_op::scene::parse_scene;
use sph_op::simulation::Simulation;
use sph_op::Result;
use std::path::Path;

const PAPER_2D: &str = include_str!("../../../data/scenes/paper_2d_cubic_b0534.toml");

/// The paper's 2-D scene (20 steps) with and without the active set.
pub(super) fn active_set_comparison() -> Result<serde_json::Value> {
    let run = |active: bool| -> Result<(f64, Vec<f64>, Vec<f64>, u64)> {
        let mut scene = parse_scene(PAPER_2D, "<paper 2-D scene>", Path::new("."))?;
        scene.time.active_set = active;
        let mut sim = Simulation::new(scene)?;
        let steps = sim.steps;
        let t0 = std::time::Instant::now();
        let mut rows = 0u64;
        for _ in 0..steps {
            sim.stepper.step()?;
            let (e, h) = sim.stepper.active_rows();
            rows += (e + h) as u64;
        }
        let t = t0.elapsed().as_secs_f64();
        Ok((t, sim.stepper.e().to_vec(), sim.stepper.h().to_vec(), rows))
    };
    let mut full_t = Vec::new();
    let mut act_t = Vec::new();
    let mut same = true;
    let mut rows = (0, 0);
    for _ in 0..5 {
        let (tf, ef, hf, rf) = run(false)?;
        let (ta, ea, ha, ra) = run(true)?;
        same &= ef == ea && hf == ha;
        full_t.push(tf);
        act_t.push(ta);
        rows = (rf, ra);
    }
    let tf = sph_op::perf::median(&mut full_t);
    let ta = sph_op::perf::median(&mut act_t);
    Ok(serde_json::json!({
        "scene": "paper_2d_cubic_b0534 (20 steps)",
        "full_s": tf,
        "active_s": ta,
        "speedup": tf / ta,
        "rows_updated_full": rows.0,
        "rows_updated_active": rows.1,
        "fields_identical": same,
    }))
}
