//! `sph-op step`.

use clap::Args;
use sph_op::scene::{load_scene, parse_scene, Scene, DEFAULT_SCENE};
use sph_op::simulation::{RunOptions, RunSummary, Simulation};
use sph_op::store::{read_operator_file, LoadedOperators};
use sph_op::{Error, Result};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct StepArgs {
    /// Scene file (TOML). Without it, the embedded default scene runs.
    scene: Option<PathBuf>,
    /// Output folder (default: out/<scene name>).
    #[arg(long, short = 'o')]
    out: Option<PathBuf>,
    /// Override the number of steps.
    #[arg(long)]
    steps: Option<usize>,
    /// Print one JSON object with the run summary.
    #[arg(long)]
    json: bool,
    /// No progress bar and no report.
    #[arg(long, short = 'q')]
    quiet: bool,
    /// Accept a fixed dt above dt_max.
    #[arg(long)]
    allow_unstable: bool,
    /// Step from an operator file written by `sph-op build` instead of assembling.
    /// The particles and operators come from the file; sources, probes, time and
    /// outputs from SCENE (default: the scene stored in the file).
    #[arg(long, value_name = "FILE")]
    ops: Option<PathBuf>,
    /// Update every row every step (no active set; same fields, for timing).
    #[arg(long)]
    no_active_set: bool,
}

/// Loads the scene named on the command line or the embedded default.
pub fn scene_from(path: Option<&Path>) -> Result<Scene> {
    match path {
        Some(p) => load_scene(p),
        None => parse_scene(DEFAULT_SCENE, "<embedded default scene>", Path::new(".")),
    }
}

/// The scene to step an operator file with: `scene` if given (its polarization must
/// match the file's), else the scene stored in the file.
pub fn scene_for_ops(loaded: &LoadedOperators, file: &Path, scene: Option<&Path>) -> Result<Scene> {
    let scene = match scene {
        None => parse_scene(
            &loaded.header.scene,
            &format!("scene stored in {}", file.display()),
            Path::new("."),
        )?,
        Some(p) => load_scene(p)?,
    };
    if scene.domain.polarization != loaded.header.polarization {
        return Err(Error::scene(
            "domain.polarization",
            format!(
                "`{}` does not match the operator file's `{}`",
                scene.domain.polarization.name(),
                loaded.header.polarization.name()
            ),
        ));
    }
    Ok(scene)
}

pub fn run(a: StepArgs) -> Result<()> {
    let loaded = match &a.ops {
        Some(f) => Some(read_operator_file(f)?),
        None => None,
    };
    let mut scene = match &loaded {
        Some(l) => scene_for_ops(l, a.ops.as_deref().expect("ops"), a.scene.as_deref())?,
        None => scene_from(a.scene.as_deref())?,
    };
    if a.allow_unstable {
        scene.time.allow_unstable = true;
    }
    if a.no_active_set {
        scene.time.active_set = false;
    }
    if a.steps == Some(0) {
        return Err(Error::arg("--steps", "must be at least 1"));
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scene.name));
    let mut sim = match loaded {
        Some(l) => Simulation::from_model(scene, l.model)?,
        None => Simulation::new(scene)?,
    };
    let opts = RunOptions {
        steps: a.steps,
        out_dir: Some(out),
        progress: !a.quiet && !a.json && std::io::stderr().is_terminal(),
    };
    let summary = sim.run(&opts)?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).expect("summary serialises")
        );
    } else if !a.quiet {
        print_report(&summary);
    }
    Ok(())
}

fn print_report(s: &RunSummary) {
    println!(
        "scene {}: {} {} particles ({} unknowns), kernel {} b = {:.4} dx, layout {}",
        s.scene, s.polarization, s.particles, s.unknowns, s.kernel, s.b_over_dx, s.layout
    );
    if let Some(g) = s.consistency_grad1 {
        println!("  consistency (9), worst interior residual: {g:.3e}");
    }
    println!(
        "  operators: {} nonzeros; dt = {:.4e} s = {:.3} dt_max (dt_max = {:.4e} s)",
        s.nnz, s.dt, s.courant, s.dt_max
    );
    println!(
        "  {} steps in {:.3} s ({:.1} M unknown-steps/s); assembly {:.3} s; total {:.3} s",
        s.steps,
        s.step_s,
        s.steps as f64 * s.unknowns as f64 / s.step_s.max(1e-9) / 1e6,
        s.build_s,
        s.wall_s
    );
    if let Some(d) = s.energy_drift {
        println!("  energy drift after the sources stopped: {d:.3e}");
    }
    if let (Some(e), Some(c)) = (&s.error, &s.error_component) {
        println!(
            "  error of {c} against the exact solution: rel L2 {:.4e}, max abs {:.4e}",
            e.rel_l2, e.max_abs
        );
    }
    if let Some(d) = &s.output_dir {
        println!("  outputs in {d}/ (summary.json, probes.csv, snapshots/)");
    }
}
