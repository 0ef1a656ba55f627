//! `sph-op check`.

use clap::Args;
use sph_op::maxwell::{all_terms, axis_name, term_gradient};
use sph_op::operator::{gradient_residuals, interior_rows, ResidualStats};
use sph_op::simulation::weights;
use sph_op::stepper::stable_dt;
use sph_op::store::read_operator_file;
use sph_op::Result;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Operator file written by `sph-op build`.
    file: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(a: CheckArgs) -> Result<()> {
    let loaded = read_operator_file(&a.file)?;
    let m = &loaded.model;
    let ops = &m.operators;
    let radius = m.kernel.kernel().support() * m.b();
    let mut terms = Vec::new();
    for t in all_terms(ops) {
        let g = term_gradient(ops, &t, m.medium.eps, m.medium.mu);
        let target = m.arrangement.set(t.target);
        let source = m.arrangement.set(t.source);
        let res = gradient_residuals(&g, t.axis, target, source);
        let interior = interior_rows(target, source, radius);
        let g0 = ResidualStats::from_rows(&res.order0, 1, &interior);
        let g1 = ResidualStats::from_rows(&res.order1, target.dim(), &interior);
        terms.push(serde_json::json!({
            "term": format!("{} <- {} d/d{}", t.target.name(), t.source.name(), axis_name(target.dim(), t.axis)),
            "grad0": g0,
            "grad1": g1,
        }));
    }
    let ew = weights(&m.arrangement, &ops.e_blocks, m.medium.eps);
    let hw = weights(&m.arrangement, &ops.h_blocks, m.medium.mu);
    let est = stable_dt(ops, &ew, &hw, Some(&m.arrangement));
    let report = serde_json::json!({
        "file": a.file.display().to_string(),
        "bytes": loaded.bytes,
        "kernel": loaded.header.kernel,
        "b_over_dx": loaded.header.b_over_dx,
        "polarization": ops.polarization.name(),
        "nnz": ops.nnz(),
        "dt": ops.dt,
        "dt_max_stored": loaded.header.dt_max,
        "dt_max": est.dt_max,
        "dt_max_method": est.method,
        "courant": ops.dt / est.dt_max,
        "skew_defect": est.skew_defect,
        "terms": terms,
    });
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report).expect("json"));
        return Ok(());
    }
    println!(
        "{}: {} bytes, kernel {} b = {:.6} dx, {}, {} nonzeros",
        a.file.display(),
        loaded.bytes,
        loaded.header.kernel,
        loaded.header.b_over_dx,
        ops.polarization.name(),
        ops.nnz()
    );
    println!("consistency (interior max / boundary max):");
    for t in &terms {
        println!(
            "  {:<16} (8) {:.3e} / {:.3e}   (9) {:.3e} / {:.3e}",
            t["term"].as_str().unwrap_or(""),
            t["grad0"]["interior_max"].as_f64().unwrap_or(f64::NAN),
            t["grad0"]["boundary_max"].as_f64().unwrap_or(f64::NAN),
            t["grad1"]["interior_max"].as_f64().unwrap_or(f64::NAN),
            t["grad1"]["boundary_max"].as_f64().unwrap_or(f64::NAN),
        );
    }
    println!(
        "dt_max = {:.6e} s ({}; stored {:.6e} s); dt = {:.6e} s = {:.4} dt_max",
        est.dt_max,
        est.method,
        loaded.header.dt_max,
        ops.dt,
        ops.dt / est.dt_max
    );
    println!(
        "skew-adjointness defect ‖C_HE + M_H⁻¹ C_EHᵀ M_E‖/‖C_HE‖ = {:.3e}{}",
        est.skew_defect,
        if est.skew_defect < 1e-10 {
            " (energy-conserving pair)"
        } else {
            " (not skew-adjoint: leapfrog energy is not conserved)"
        }
    );
    Ok(())
}
