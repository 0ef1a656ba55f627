//! Writing an operator file.

use super::format::{
    MatrixInfo, OperatorHeader, FORMAT_VERSION, FORMAT_VERSION_WITHOUT_ORDER, MAGIC,
};
use super::wire::{encode_header, CrcWriter};
use crate::error::Result;
use crate::io::write_atomic_with;
use crate::model::Model;
use crate::operator::SparseMatrix;
use std::io::Write;
use std::path::Path;

fn info(name: &str, m: &SparseMatrix) -> MatrixInfo {
    MatrixInfo {
        name: name.into(),
        rows: m.rows() as u64,
        cols: m.cols() as u64,
        nnz: m.nnz() as u64,
    }
}

/// The header describing `model`; `scene` is the TOML text it was built from.
pub fn header_of(model: &Model, scene: &str) -> OperatorHeader {
    let ops = &model.operators;
    let arr = &model.arrangement;
    let sigma = match model.kernel {
        crate::kernel::KernelKind::Gaussian { sigma } => sigma,
        _ => 0.0,
    };
    OperatorHeader {
        crate_version: env!("CARGO_PKG_VERSION").into(),
        kernel: model.kernel.name().into(),
        sigma,
        b: model.b(),
        b_over_dx: model.b_over_dx,
        layout: arr.layout,
        polarization: arr.polarization,
        dim: arr.polarization.dim() as u32,
        dx: arr.dx,
        dt: ops.dt,
        dt_max: model.stability.dt_max,
        eps: model.medium.eps,
        mu: model.medium.mu,
        component_set: arr
            .component_set
            .iter()
            .map(|&(c, s)| (c, s as u64))
            .collect(),
        e_blocks: ops.e_blocks.clone(),
        h_blocks: ops.h_blocks.clone(),
        set_sizes: arr.sets.iter().map(|s| s.len() as u64).collect(),
        matrices: vec![info("C_EH", &ops.c_eh), info("C_HE", &ops.c_he)],
        consistency: model
            .report
            .as_ref()
            .map(|r| {
                r.terms
                    .iter()
                    .map(|t| (t.term.clone(), t.grad1.interior_max))
                    .collect()
            })
            .unwrap_or_default(),
        scene: scene.into(),
    }
}

/// Writes `model` (operators with their current dt folded in) to `path`, atomically.
/// Returns the number of bytes written.
pub fn write_operator_file(path: &Path, model: &Model, scene: &str) -> Result<u64> {
    let header = encode_header(&header_of(model, scene));
    let arr = &model.arrangement;
    let reordered = (0..arr.sets.len()).any(|k| arr.given_order(k).is_some());
    let version = if reordered {
        FORMAT_VERSION
    } else {
        FORMAT_VERSION_WITHOUT_ORDER
    };
    let mut size = 0;
    write_atomic_with(path, |w| {
        w.write_all(&MAGIC)?;
        let mut cw = CrcWriter::new(w);
        cw.put(&version.to_le_bytes())?;
        cw.put(&(header.len() as u64).to_le_bytes())?;
        cw.put(&header)?;
        for set in &model.arrangement.sets {
            for a in 0..set.dim() {
                cw.put_array(set.axis(a))?;
            }
            cw.put_array(set.volumes())?;
        }
        for m in [&model.operators.c_eh, &model.operators.c_he] {
            // usize is u64 here (64-bit targets only, see `read`).
            cw.put_array(m.indptr().raw_storage())?;
            cw.put_array(m.indices())?;
            cw.put_array(m.data())?;
        }
        if reordered {
            for k in 0..arr.sets.len() {
                let order: Vec<u64> = arr
                    .given_order(k)
                    .map(|o| o.iter().map(|&i| i as u64).collect())
                    .unwrap_or_default();
                cw.put_array(&order)?;
            }
        }
        let crc = cw.crc.clone().finalize();
        size = MAGIC.len() as u64 + cw.written + 4;
        cw.inner.write_all(&crc.to_le_bytes())
    })?;
    Ok(size)
}
