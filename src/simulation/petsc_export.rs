//! A prepared run written for PETSc: operators, fields, sources and probes in PETSc's
//! binary format and a locality order, for the distributed stepper in
//! `python/sph_op_petsc/`.
//!
//! Folder contents (`sph-op export FILE --format petsc -o DIR`):
//!
//! | file | content |
//! |---|---|
//! | `C_EH.petsc`, `C_HE.petsc` | the update operators (dt folded in), PETSc AIJ ([`crate::io::write_petsc_matrix`]) |
//! | `E0.petsc`, `H0.petsc` | initial fields `E^{−½}`, `H^0`, PETSc vectors |
//! | `energy_weights_E.petsc`, `energy_weights_H.petsc` | `ε V`, `μ V` per entry |
//! | `perm_E.npy`, `perm_H.npy` | `<i8`: entry `k` of a file vector is entry `perm[k]` of sph-op's vector |
//! | `sources.json`, `source_<n>.npy` | per drive: vector (E/H), mode (add/impose), file rows, and the values `a_i s(t − τ_i)` of each step it acts in |
//! | `probes.json` | per probe: name, vector, file rows and weights (summed in the listed order) |
//! | `coords_<C>.npy` | particle positions in sph-op's order (as the other exports) |
//! | `meta.json` | dt, steps, blocks (sph-op's order), index width, file list |
//!
//! Rows and columns are renumbered along a Z-order curve ([`morton_order`]) so that
//! the contiguous row blocks PETSc gives each process are compact subdomains. The
//! source values are evaluated here with the same closures and stage times as
//! [`crate::stepper::Stepper`], so the distributed stepper adds exactly the same
//! numbers without re-implementing the time profiles.

use super::run::Simulation;
use crate::error::{Error, Result};
use crate::io::{
    check_petsc_counts, npy_bytes_i64, write_atomic, write_coordinates_npy, write_npy_f64,
    write_petsc_matrix, write_petsc_vector, PetscIndex,
};
use crate::maxwell::{axis_name, ComponentBlock};
use crate::particles::{inverse_permutation, morton_order, Arrangement};
use crate::scene::FaceKind;
use crate::stepper::DriveMode;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Checks that the distributed stepper can run `sim` and every count of the run
/// against the index width, before anything is written.
///
/// The distributed stepper does the plain leapfrog with additive or imposed drives,
/// so what acts through the operators and drives is exported: PEC/PMC walls and
/// PEC objects (rows and columns removed from the operators), ε_r/μ_r (folded into
/// the operators), periodic faces (in the assembly) and plane waves (their TF/SF
/// corrections are drives, evaluated here like any source). What needs a stage of
/// the Rust stepper is refused, naming the key: a `pml` face (`boundary.<axis>`,
/// the CPML's ψ fields), a conductive object (`object[k].sigma` / `.sigma_m`, the
/// semi-implicit loss) and `[[dft]]` tables (`dft`, the running transforms). Index
/// overflow names `--petsc-index`.
pub fn check_petsc_export(sim: &Simulation, index: PetscIndex) -> Result<()> {
    let scene = &sim.scene;
    let dim = scene.dim();
    for axis in 0..dim {
        if scene.boundary.faces(dim, axis).contains(&FaceKind::Pml) {
            return Err(Error::scene(
                format!("boundary.{}", axis_name(dim, axis)),
                "a pml face cannot be exported for PETSc: the distributed stepper has no \
                 CPML auxiliary fields; step this scene with `sph-op step`",
            ));
        }
    }
    for (k, o) in scene.objects.iter().enumerate() {
        for (name, value) in [("sigma", o.sigma()), ("sigma_m", o.sigma_m())] {
            if value > 0.0 {
                return Err(Error::scene(
                    format!("object[{k}].{name}"),
                    "a conductive object cannot be exported for PETSc: the distributed \
                     stepper has no semi-implicit loss update; step this scene with `sph-op step`",
                ));
            }
        }
    }
    if !scene.dfts.is_empty() {
        return Err(Error::scene(
            "dft",
            "[[dft]] tables cannot be exported for PETSc: the distributed stepper writes \
             probes and final fields, not running DFTs; step this scene with `sph-op step`",
        ));
    }
    let ops = sim.stepper.operators();
    for (name, m) in [("C_EH", &ops.c_eh), ("C_HE", &ops.c_he)] {
        check_petsc_counts(
            index,
            name,
            m.rows() as u64,
            m.cols() as u64,
            m.nnz() as u64,
        )
        .map_err(|r| Error::arg("--petsc-index", r))?;
    }
    Ok(())
}

/// Positions of the entries of a concatenated field vector.
fn vector_positions(arr: &Arrangement, blocks: &[ComponentBlock]) -> Vec<[f64; 3]> {
    blocks
        .iter()
        .flat_map(|b| {
            let set = &arr.sets[b.set];
            (0..b.len).map(move |k| set.position(k))
        })
        .collect()
}

/// Writes the PETSc export of `sim` (its operators at its time step, its initial
/// fields, drives and probes for `sim.steps` steps) into the existing folder `dir`;
/// `extra` is merged into `meta.json`. Returns the files written.
pub fn write_petsc_export(
    sim: &Simulation,
    dir: &Path,
    index: PetscIndex,
    extra: serde_json::Map<String, serde_json::Value>,
) -> Result<Vec<PathBuf>> {
    check_petsc_export(sim, index)?;
    let st = &sim.stepper;
    let ops = st.operators();
    let arr = &sim.arrangement;
    let dim = arr.sets.first().map_or(1, |s| s.dim());
    let quantum = arr.dx / 2.0;
    let order_e = morton_order(&vector_positions(arr, &ops.e_blocks), dim, quantum);
    let order_h = morton_order(&vector_positions(arr, &ops.h_blocks), dim, quantum);
    let (rank_e, rank_h) = (inverse_permutation(&order_e), inverse_permutation(&order_h));
    let mut files = Vec::new();
    let mut put = |name: &str| {
        let p = dir.join(name);
        files.push(p.clone());
        p
    };

    write_petsc_matrix(&put("C_EH.petsc"), &ops.c_eh, &order_e, &rank_h, index)?;
    write_petsc_matrix(&put("C_HE.petsc"), &ops.c_he, &order_h, &rank_e, index)?;
    let (we, wh) = st.energy_weights();
    write_petsc_vector(&put("E0.petsc"), st.e(), &order_e, index)?;
    write_petsc_vector(&put("H0.petsc"), st.h(), &order_h, index)?;
    write_petsc_vector(&put("energy_weights_E.petsc"), &we, &order_e, index)?;
    write_petsc_vector(&put("energy_weights_H.petsc"), &wh, &order_h, index)?;
    for (name, order) in [("perm_E.npy", &order_e), ("perm_H.npy", &order_h)] {
        let v: Vec<i64> = order.iter().map(|&i| i as i64).collect();
        write_atomic(&put(name), &npy_bytes_i64(&v))?;
    }

    let dt = st.dt();
    let mut sources = Vec::new();
    for (n, d) in st.drives().iter().enumerate() {
        let mut values = Vec::new();
        let mut acting = 0;
        while acting < sim.steps {
            let t = d.stage_time(acting, dt);
            if !d.acts(t, acting) {
                break;
            }
            values.extend(d.entries.iter().map(|&(_, a, tau)| a * (d.signal)(t - tau)));
            acting += 1;
        }
        let rank = if d.on_e { &rank_e } else { &rank_h };
        let file = format!("source_{n}.npy");
        write_npy_f64(&put(&file), &[acting, d.entries.len()], &values)?;
        sources.push(json!({
            "field": if d.on_e { "E" } else { "H" },
            "mode": match d.mode { DriveMode::Add => "add", DriveMode::Impose => "impose" },
            "rows": d.entries.iter().map(|e| rank[e.0]).collect::<Vec<_>>(),
            "steps": acting,
            "values": file,
        }));
    }
    let sources = json!({
        "order": "each step: E += C_EH H; E sources in list order; H += C_HE E; H sources",
        "values": "source_<n>.npy[s, i] is added to (add) or assigned to (impose) row rows[i] in step s",
        "sources": sources,
    });
    write_atomic(&put("sources.json"), pretty(&sources).as_bytes())?;

    let probes: Vec<_> = sim
        .probes
        .iter()
        .map(|p| {
            let e = p.component.is_electric();
            let rank = if e { &rank_e } else { &rank_h };
            json!({
                "name": p.name,
                "component": p.component.name(),
                "field": if e { "E" } else { "H" },
                "rows": p.weights.iter().map(|w| rank[w.0]).collect::<Vec<_>>(),
                "weights": p.weights.iter().map(|w| w.1).collect::<Vec<_>>(),
            })
        })
        .collect();
    let probe_every = sim.scene.output.probe_every.unwrap_or(1);
    let probes = json!({
        "every": probe_every,
        "value": "sum over i in order of weights[i] * field[rows[i]]; E probes at t = (n - 1/2) dt, H at n dt after n steps",
        "probes": probes,
    });
    write_atomic(&put("probes.json"), pretty(&probes).as_bytes())?;

    for b in ops.e_blocks.iter().chain(&ops.h_blocks) {
        files.push(write_coordinates_npy(
            dir,
            &format!("coords_{}", b.component.name()),
            &arr.sets[b.set],
        )?);
    }

    let blocks = |bs: &[ComponentBlock]| -> Vec<serde_json::Value> {
        bs.iter()
            .map(|b| json!({"component": b.component.name(), "offset": b.offset, "len": b.len}))
            .collect()
    };
    let mut meta = serde_json::Map::new();
    meta.insert("format".into(), json!("petsc"));
    meta.insert("petsc_index_bits".into(), json!(index.bits()));
    meta.insert(
        "update".into(),
        json!("E += C_EH @ H; then H += C_HE @ E (E at half steps, H at whole steps)"),
    );
    meta.insert("dt".into(), json!(dt));
    meta.insert("steps".into(), json!(sim.steps));
    meta.insert("e_len".into(), json!(ops.e_len()));
    meta.insert("h_len".into(), json!(ops.h_len()));
    meta.insert("nnz_C_EH".into(), json!(ops.c_eh.nnz()));
    meta.insert("nnz_C_HE".into(), json!(ops.c_he.nnz()));
    meta.insert("polarization".into(), json!(ops.polarization.name()));
    meta.insert("e_blocks".into(), json!(blocks(&ops.e_blocks)));
    meta.insert("h_blocks".into(), json!(blocks(&ops.h_blocks)));
    meta.insert(
        "order".into(),
        json!(format!(
            "Z-order (Morton) of the positions quantised to dx/2 = {quantum:e}; file entry k is \
             sph-op entry perm_E[k] / perm_H[k]"
        )),
    );
    meta.insert(
        "energy".into(),
        json!("U = 0.5 * (H·(w_H*H) + E_prev·(w_E*E_next)) with w from energy_weights_*.petsc"),
    );
    for (k, v) in extra {
        meta.insert(k, v);
    }
    let names: Vec<String> = files
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .chain(["meta.json".to_string()])
        .collect();
    meta.insert("files".into(), json!(names));
    let meta_path = dir.join("meta.json");
    write_atomic(
        &meta_path,
        pretty(&serde_json::Value::Object(meta)).as_bytes(),
    )?;
    files.push(meta_path);
    Ok(files)
}

fn pretty(v: &serde_json::Value) -> String {
    serde_json::to_string_pretty(v).expect("json")
}
