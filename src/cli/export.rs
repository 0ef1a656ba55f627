//! `sph-op export`.

use clap::{Args, ValueEnum};
use sph_op::io::{
    write_atomic, write_coordinates_npy, write_field_npy, write_matrix_market, write_scipy_csr_npz,
};
use sph_op::simulation::weights;
use sph_op::store::read_operator_file;
use sph_op::{Error, Result};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Format {
    /// scipy.sparse.save_npz layout (`scipy.sparse.load_npz`).
    Npz,
    /// MatrixMarket coordinate (`scipy.io.mmread`, MATLAB, Julia).
    Mtx,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Operator file written by `sph-op build`.
    file: PathBuf,
    /// Export format.
    #[arg(long, value_enum)]
    format: Format,
    /// Output folder.
    #[arg(long, short = 'o')]
    output: PathBuf,
}

pub fn run(a: ExportArgs) -> Result<()> {
    let loaded = read_operator_file(&a.file)?;
    let target = &a.output;
    if sph_op::io::is_inside(&a.file, target) {
        return Err(Error::arg(
            "--output",
            format!(
                "{} holds the input {}; the export replaces the folder as a whole",
                target.display(),
                a.file.display()
            ),
        ));
    }
    let stage = sph_op::io::StagedFolder::new(target)?;
    let count = match write_export(&a, &loaded, stage.path()) {
        Ok(n) => n,
        Err(e) => {
            stage.discard();
            return Err(e);
        }
    };
    stage.commit()?;
    println!("exported {count} files to {}", target.display());
    Ok(())
}

/// Writes every export file into `dir`; returns how many.
fn write_export(
    a: &ExportArgs,
    loaded: &sph_op::store::LoadedOperators,
    dir: &std::path::Path,
) -> Result<usize> {
    let m = &loaded.model;
    let ops = &m.operators;
    let mut written = Vec::new();
    for (name, mat) in [("C_EH", &ops.c_eh), ("C_HE", &ops.c_he)] {
        let path = match a.format {
            Format::Npz => {
                let p = dir.join(format!("{name}.npz"));
                write_scipy_csr_npz(&p, mat)?;
                p
            }
            Format::Mtx => {
                let p = dir.join(format!("{name}.mtx"));
                write_matrix_market(&p, mat)?;
                p
            }
        };
        written.push(path);
    }
    for b in ops.e_blocks.iter().chain(&ops.h_blocks) {
        let set = &m.arrangement.sets[b.set];
        written.push(write_coordinates_npy(
            dir,
            &format!("coords_{}", b.component.name()),
            set,
        )?);
    }
    let ew = weights(&m.arrangement, &ops.e_blocks, m.medium.eps);
    let hw = weights(&m.arrangement, &ops.h_blocks, m.medium.mu);
    written.push(write_field_npy(dir, "energy_weights_E", &ew)?);
    written.push(write_field_npy(dir, "energy_weights_H", &hw)?);
    let meta = serde_json::json!({
        "update": "E += C_EH @ H; then H += C_HE @ E (E at half steps, H at whole steps)",
        "dt": ops.dt,
        "dt_max": loaded.header.dt_max,
        "kernel": loaded.header.kernel,
        "b": loaded.header.b,
        "b_over_dx": loaded.header.b_over_dx,
        "polarization": ops.polarization.name(),
        "eps": m.medium.eps,
        "mu": m.medium.mu,
        "e_blocks": ops.e_blocks.iter().map(|b| serde_json::json!({"component": b.component.name(), "offset": b.offset, "len": b.len})).collect::<Vec<_>>(),
        "h_blocks": ops.h_blocks.iter().map(|b| serde_json::json!({"component": b.component.name(), "offset": b.offset, "len": b.len})).collect::<Vec<_>>(),
        "energy": "U = 0.5 * (H·(w_H*H) + E_prev·(w_E*E_next)) with w from energy_weights_*.npy",
    });
    let meta_path = dir.join("meta.json");
    write_atomic(
        &meta_path,
        serde_json::to_string_pretty(&meta)
            .expect("json")
            .as_bytes(),
    )?;
    written.push(meta_path);
    Ok(written.len())
}
