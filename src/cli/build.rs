//! `sph-op build`.

use clap::Args;
use sph_op::scene::parse_scene;
use sph_op::simulation::Model;
use sph_op::store::write_operator_file;
use sph_op::{Error, Result};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct BuildArgs {
    /// Scene file (TOML).
    scene: PathBuf,
    /// Operator file to write.
    #[arg(long, short = 'o')]
    output: PathBuf,
}

/// Reads a scene file, returning its text too.
pub fn read_scene_text(path: &Path) -> Result<(String, sph_op::scene::Scene)> {
    let text = sph_op::io::read_text_file(path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let scene = parse_scene(&text, &path.display().to_string(), base)?;
    Ok((text, scene))
}

pub fn run(a: BuildArgs) -> Result<()> {
    // Refused before anything is assembled: a non-regular output, or the scene itself.
    sph_op::io::check_output_file(&a.output).map_err(|e| Error::arg("--output", e.to_string()))?;
    sph_op::io::check_not_input(&a.output, &[&a.scene], "--output")?;
    let (text, scene) = read_scene_text(&a.scene)?;
    if let Some(files) = &scene.domain.particles {
        sph_op::io::check_not_input(&a.output, &files.paths(), "--output")?;
    }
    if !scene.objects.is_empty() {
        // Refused before assembling: the file would keep the material-scaled operators
        // but not the per-particle ε, μ, σ that the energy weights and losses need.
        return Err(Error::scene(
            "object",
            "operator files do not store the material map yet; run scenes with objects \
             with `sph-op step SCENE`",
        ));
    }
    let mut model = Model::build(&scene)?;
    let dt = match scene.time.dt {
        Some(dt) => {
            if dt > model.dt_max() && !scene.time.allow_unstable {
                return Err(Error::Unstable(format!(
                    "scene key `time.dt`: {dt:.6e} s is above dt_max = {:.6e} s (dt/dt_max = {:.4})",
                    model.dt_max(),
                    dt / model.dt_max()
                )));
            }
            dt
        }
        None => scene.time.courant * model.dt_max(),
    };
    model.operators.set_dt(dt);
    let t0 = std::time::Instant::now();
    let bytes = write_operator_file(&a.output, &model, &text)?;
    let write_s = t0.elapsed().as_secs_f64();
    println!(
        "built {}: {} {} particles, kernel {} b = {:.6} dx, {} nonzeros in {:.3} s",
        scene.name,
        scene.domain.polarization.name(),
        model.arrangement.particle_count(),
        model.kernel.name(),
        model.b_over_dx,
        model.operators.nnz(),
        model.build_seconds
    );
    if let Some(r) = &model.report {
        println!("consistency of the assembled derivatives (interior rows / boundary rows, max):");
        for t in &r.terms {
            println!(
                "  {:<16} (8) {:.3e} / {:.3e}   (9) {:.3e} / {:.3e}",
                t.term,
                t.grad0.interior_max,
                t.grad0.boundary_max,
                t.grad1.interior_max,
                t.grad1.boundary_max
            );
        }
    }
    println!(
        "dt_max = {:.6e} s ({}, {} iterations, {:.3} s); dt = {:.6e} s ({:.3} dt_max) folded in",
        model.dt_max(),
        model.stability.method,
        model.stability.iterations,
        model.stability.seconds,
        dt,
        dt / model.dt_max()
    );
    println!(
        "wrote {} ({} bytes, {:.3} s, {:.2} GB/s)",
        a.output.display(),
        bytes,
        write_s,
        bytes as f64 / write_s.max(1e-9) / 1e9
    );
    Ok(())
}
