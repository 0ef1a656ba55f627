//! `sph-op step`.

use clap::Args;
use sph_op::plot::write_run_figures;
use sph_op::scene::{load_scene_with, parse_scene_with, Scene, DEFAULT_SCENE};
use sph_op::simulation::{
    check_scene_fits, install_interrupt_handler, RunFinisher, RunOptions, RunSummary, Simulation,
};
use sph_op::store::{read_operator_file, LoadedOperators};
use sph_op::{Error, Result};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    /// No pictures: without it the run leaves `plots/<component>.png` (its last
    /// fields) and `plots/probes.png`.
    #[arg(long)]
    no_plots: bool,
}

/// The scene to step an operator file with: `scene` if given, else the scene stored
/// in the file, with `adjust` applied before validation. Its polarization must match
/// the file's and its domain must fit the file's particles.
pub fn scene_for_ops(
    loaded: &LoadedOperators,
    file: &Path,
    scene: Option<&Path>,
    adjust: impl FnOnce(&mut Scene),
) -> Result<Scene> {
    let scene = match scene {
        None => parse_scene_with(
            &loaded.header.scene,
            &format!("scene stored in {}", file.display()),
            Path::new("."),
            adjust,
        )?,
        Some(p) => load_scene_with(p, adjust)?,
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
    check_scene_fits(&scene, &loaded.model.arrangement)?;
    Ok(scene)
}

pub fn run(a: StepArgs) -> Result<()> {
    if a.steps == Some(0) {
        return Err(Error::arg("--steps", "must be at least 1"));
    }
    let loaded = match &a.ops {
        Some(f) => Some(read_operator_file(f)?),
        None => None,
    };
    // The flags that change the scene act before its validation (a Courant number
    // above 1 is valid only with allow_unstable).
    let (allow_unstable, no_active_set) = (a.allow_unstable, a.no_active_set);
    let adjust = move |s: &mut Scene| {
        if allow_unstable {
            s.time.allow_unstable = true;
        }
        if no_active_set {
            s.time.active_set = false;
        }
    };
    let scene = match (&loaded, &a.scene) {
        (Some(l), scene) => {
            scene_for_ops(l, a.ops.as_deref().expect("ops"), scene.as_deref(), adjust)?
        }
        (None, Some(p)) => load_scene_with(p, adjust)?,
        (None, None) => parse_scene_with(
            DEFAULT_SCENE,
            "<embedded default scene>",
            Path::new("."),
            adjust,
        )?,
    };
    for w in sph_op::scene::scene_warnings(&scene) {
        eprintln!("warning: {w}");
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
        inputs: a.scene.iter().chain(&a.ops).cloned().collect(),
        finish: if a.no_plots {
            None
        } else {
            let finish: RunFinisher = Arc::new(write_run_figures);
            Some(finish)
        },
    };
    install_interrupt_handler();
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
        "  {} steps in {:.3} s ({:.1} M unknown-steps/s); assembly {:.3} s; setup {:.3} s; total {:.3} s",
        s.steps,
        s.step_s,
        s.steps as f64 * s.unknowns as f64 / s.step_s.max(1e-9) / 1e6,
        s.build_s,
        s.setup_s,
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
        let mut shown: Vec<String> = s
            .files
            .iter()
            .filter(|f| !f.starts_with("coords_") && !f.starts_with("plots/"))
            .cloned()
            .collect();
        let pictures = s.files.iter().filter(|f| f.starts_with("plots/")).count();
        if pictures > 0 {
            shown.push(format!("{pictures} pictures in plots/"));
        }
        if s.snapshots > 0 {
            shown.push(format!("{} snapshot steps in snapshots/", s.snapshots));
        }
        println!("  outputs in {d}/ ({})", shown.join(", "));
    }
}
