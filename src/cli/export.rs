//! `sph-op export`.

use clap::{Args, ValueEnum};
use sph_op::io::{
    write_atomic, write_coordinates_npy, write_dir_atomic, write_field_npy, write_matrix_market,
    write_scipy_csr_npz, PetscIndex,
};
use sph_op::maxwell::{given_vector_order, vector_in_given_order};
use sph_op::simulation::{check_petsc_export, weights, write_petsc_export, Simulation};
use sph_op::store::read_operator_file;
use sph_op::{Error, Result};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Format {
    /// scipy.sparse.save_npz layout (`scipy.sparse.load_npz`).
    Npz,
    /// MatrixMarket coordinate (`scipy.io.mmread`, MATLAB, Julia).
    Mtx,
    /// PETSc binary matrices and vectors (`MatLoad`, `VecLoad`) in a locality order,
    /// with the sources, probes and permutations of a run, for
    /// `python/sph_op_petsc/step.py` under `mpiexec`.
    Petsc,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Operator file written by `sph-op build`.
    file: PathBuf,
    /// Export format.
    #[arg(long, value_enum)]
    format: Format,
    /// Output folder (`--format petsc`: a new or empty folder, filled as a whole).
    #[arg(long, short = 'o')]
    output: PathBuf,
    /// `--format petsc`: width of PETSc's indices in the files, 32 (default PETSc
    /// builds) or 64 (`--with-64-bit-indices`).
    #[arg(long, value_name = "32|64")]
    petsc_index: Option<String>,
    /// `--format petsc`: scene whose sources, probes and time the export carries
    /// (default: the scene stored in FILE), as `sph-op step --ops FILE SCENE`.
    #[arg(long, value_name = "SCENE.toml")]
    scene: Option<PathBuf>,
}

pub fn run(a: ExportArgs) -> Result<()> {
    if let Format::Petsc = a.format {
        return run_petsc(a);
    }
    for (flag, given) in [
        ("--petsc-index", a.petsc_index.is_some()),
        ("--scene", a.scene.is_some()),
    ] {
        if given {
            return Err(Error::arg(flag, "only with --format petsc"));
        }
    }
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
    let arr = &m.arrangement;
    // Sets stepped in another order than their particle files give are written in
    // the files' order: the matrices renumbered, the coordinates and weights with them.
    let reordered = (0..arr.sets.len()).any(|s| arr.given_order(s).is_some());
    if reordered {
        let (eh, he) = (&m.operators.c_eh, &m.operators.c_he);
        let bytes = 12.0 * (eh.nnz() + he.nnz()) as f64 + 8.0 * (eh.rows() + he.rows()) as f64;
        sph_op::memory::check_budget(
            bytes,
            "the operators renumbered into the particle files' order",
            "FILE",
            false,
        )?;
    }
    let given = m.operators.in_given_order(arr)?;
    let ops = given.as_ref().unwrap_or(&m.operators);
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
            Format::Petsc => unreachable!("handled by run_petsc"),
        };
        written.push(path);
    }
    for b in ops.e_blocks.iter().chain(&ops.h_blocks) {
        let set = &arr.sets[b.set];
        let name = format!("coords_{}", b.component.name());
        written.push(match arr.given_order(b.set) {
            Some(order) => write_coordinates_npy(dir, &name, &set.permuted(order))?,
            None => write_coordinates_npy(dir, &name, set)?,
        });
    }
    let as_given =
        |w: Vec<f64>, blocks: &[sph_op::maxwell::ComponentBlock]| match given_vector_order(
            arr, blocks,
        ) {
            Some(order) => vector_in_given_order(&w, &order),
            None => w,
        };
    let ew = as_given(weights(arr, &ops.e_blocks, m.medium.eps), &ops.e_blocks);
    let hw = as_given(weights(arr, &ops.h_blocks, m.medium.mu), &ops.h_blocks);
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
        "order": if given.is_some() { "as the particle files list the particles" } else { "as stepped" },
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

/// `--format petsc`: prepares the run `sph-op step --ops FILE [SCENE]` would take and
/// writes it for PETSc (see `sph_op::simulation::write_petsc_export`).
fn run_petsc(a: ExportArgs) -> Result<()> {
    let index = match a.petsc_index.as_deref().unwrap_or("32") {
        "32" => PetscIndex::I32,
        "64" => PetscIndex::I64,
        other => {
            return Err(Error::arg(
                "--petsc-index",
                format!("must be 32 or 64, got '{other}'"),
            ))
        }
    };
    let loaded = read_operator_file(&a.file)?;
    let scene = super::step::scene_for_ops(&loaded, &a.file, a.scene.as_deref(), |_| {})?;
    let header = loaded.header.clone();
    let sim = Simulation::from_model(scene, loaded.model)?;
    check_petsc_export(&sim, index)?;
    let mut extra = serde_json::Map::new();
    extra.insert("scene".into(), serde_json::json!(sim.scene.name));
    extra.insert("dt_max".into(), serde_json::json!(header.dt_max));
    extra.insert("kernel".into(), serde_json::json!(header.kernel));
    extra.insert("b".into(), serde_json::json!(header.b));
    extra.insert("b_over_dx".into(), serde_json::json!(header.b_over_dx));
    extra.insert("eps".into(), serde_json::json!(header.eps));
    extra.insert("mu".into(), serde_json::json!(header.mu));
    let files = write_dir_atomic(&a.output, "-o", |dir| {
        write_petsc_export(&sim, dir, index, extra)
    })?;
    println!(
        "exported {} files ({}-bit PETSc indices, {} steps) to {}",
        files.len(),
        index.bits(),
        sim.steps,
        a.output.display()
    );
    Ok(())
}
