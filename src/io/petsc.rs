//! PETSc's binary format for sparse matrices and vectors (`MatLoad`, `VecLoad`).
//!
//! The layout, as PETSc's own reader `lib/petsc/bin/PetscBinaryIO.py`
//! (`readMatSparse`, `readVec`) and `MatLoad_SeqAIJ_Binary` / `VecLoad_Binary` read
//! it. Every number is **big-endian**; `int` is `PetscInt` — 4 bytes in a default
//! PETSc build, 8 bytes in one configured `--with-64-bit-indices` — and `scalar` is
//! an 8-byte IEEE double (`PetscScalar` real, double precision):
//!
//! ```text
//! matrix (AIJ)                              vector
//! int     MAT_FILE_CLASSID = 1211216        int     VEC_FILE_CLASSID = 1211214
//! int     M (rows)                          int     n (entries)
//! int     N (columns)                       scalar  values[n]
//! int     nz (stored values)
//! int     row_lengths[M]
//! int     column_indices[nz]   (row by row, sorted within a row)
//! scalar  values[nz]           (same order)
//! ```
//! The index width of a file must match the PETSc build that reads it (the header
//! itself is read as `PetscInt`), so both widths are written on request, and a count
//! that does not fit the chosen width is refused before anything is written
//! ([`check_petsc_counts`]).
//!
//! The writers stream row by row (no copy of the arrays) and can renumber rows and
//! columns on the way, which is how the locality order of
//! [`crate::particles::morton_order`] is applied.

use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use crate::operator::SparseMatrix;
use std::io::Write;
use std::path::Path;

/// `MAT_FILE_CLASSID`, the first number of a PETSc binary matrix.
pub const PETSC_MAT_CLASSID: i64 = 1_211_216;
/// `VEC_FILE_CLASSID`, the first number of a PETSc binary vector.
pub const PETSC_VEC_CLASSID: i64 = 1_211_214;

/// Width of `PetscInt` in the files (must match the reading PETSc build).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PetscIndex {
    /// 4-byte indices (default PETSc builds).
    I32,
    /// 8-byte indices (`--with-64-bit-indices`).
    I64,
}

impl PetscIndex {
    /// Bits per index.
    pub fn bits(self) -> u32 {
        match self {
            PetscIndex::I32 => 32,
            PetscIndex::I64 => 64,
        }
    }

    /// The largest count or index the width holds.
    pub fn max(self) -> u64 {
        match self {
            PetscIndex::I32 => i32::MAX as u64,
            PetscIndex::I64 => i64::MAX as u64,
        }
    }

    fn put(self, w: &mut dyn Write, v: u64) -> std::io::Result<()> {
        match self {
            PetscIndex::I32 => w.write_all(&(v as i32).to_be_bytes()),
            PetscIndex::I64 => w.write_all(&(v as i64).to_be_bytes()),
        }
    }
}

/// Checks that `rows`, `cols` and `nnz` of a matrix named `name` fit the index width;
/// the error names the count, its value and the limit.
pub fn check_petsc_counts(
    index: PetscIndex,
    name: &str,
    rows: u64,
    cols: u64,
    nnz: u64,
) -> std::result::Result<(), String> {
    for (what, v) in [("rows", rows), ("columns", cols), ("nonzeros", nnz)] {
        if v > index.max() {
            return Err(format!(
                "{name} has {v} {what}, more than {} fits in {}-bit PETSc indices; use \
                 --petsc-index 64 with a PETSc built --with-64-bit-indices",
                index.max(),
                index.bits()
            ));
        }
    }
    Ok(())
}

/// Writes `m` as a PETSc binary AIJ matrix at `path`, atomically.
///
/// Row `k` of the file is row `row_order[k]` of `m`, and column `j` of `m` becomes
/// column `col_rank[j]` of the file (`row_order` lists old indices in new order,
/// `col_rank` maps old to new); column indices are sorted within each row. The caller
/// checks the counts with [`check_petsc_counts`] first.
///
/// # Panics
/// If `row_order` is not `m.rows()` long or `col_rank` not `m.cols()` long.
pub fn write_petsc_matrix(
    path: &Path,
    m: &SparseMatrix,
    row_order: &[usize],
    col_rank: &[usize],
    index: PetscIndex,
) -> Result<()> {
    assert_eq!(row_order.len(), m.rows(), "petsc: row order length");
    assert_eq!(col_rank.len(), m.cols(), "petsc: column rank length");
    assert!(m.is_csr(), "petsc: CSR matrix expected");
    let ptr = m.indptr();
    let ptr = ptr.raw_storage();
    let (idx, val) = (m.indices(), m.data());
    let nnz = (ptr[m.rows()] - ptr[0]) as u64;
    write_atomic_with(path, |w| {
        for v in [
            PETSC_MAT_CLASSID as u64,
            m.rows() as u64,
            m.cols() as u64,
            nnz,
        ] {
            index.put(w, v)?;
        }
        for &r in row_order {
            index.put(w, (ptr[r + 1] - ptr[r]) as u64)?;
        }
        let mut row: Vec<(usize, f64)> = Vec::new();
        let sorted_row = |r: usize, row: &mut Vec<(usize, f64)>| {
            row.clear();
            row.extend((ptr[r]..ptr[r + 1]).map(|k| (col_rank[idx[k] as usize], val[k])));
            row.sort_unstable_by_key(|e| e.0);
        };
        for &r in row_order {
            sorted_row(r, &mut row);
            for &(j, _) in &row {
                index.put(w, j as u64)?;
            }
        }
        for &r in row_order {
            sorted_row(r, &mut row);
            for &(_, v) in &row {
                w.write_all(&v.to_be_bytes())?;
            }
        }
        Ok(())
    })
}

/// Writes `values[order[k]]` for `k = 0..n` as a PETSc binary vector at `path`,
/// atomically. The caller checks `n` against the index width.
///
/// # Panics
/// If `order` is not `values.len()` long.
pub fn write_petsc_vector(
    path: &Path,
    values: &[f64],
    order: &[usize],
    index: PetscIndex,
) -> Result<()> {
    assert_eq!(order.len(), values.len(), "petsc: vector order length");
    if values.len() as u64 > index.max() {
        return Err(Error::bad_file(
            path,
            format!(
                "{} entries do not fit {}-bit PETSc indices",
                values.len(),
                index.bits()
            ),
        ));
    }
    write_atomic_with(path, |w| {
        index.put(w, PETSC_VEC_CLASSID as u64)?;
        index.put(w, values.len() as u64)?;
        for &k in order {
            w.write_all(&values[k].to_be_bytes())?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_beyond_32_bits_are_refused_and_64_bits_accept_them() {
        let big = i32::MAX as u64 + 1;
        let e = check_petsc_counts(PetscIndex::I32, "C_EH", 10, 10, big).unwrap_err();
        assert!(e.contains("C_EH has 2147483648 nonzeros"), "{e}");
        assert!(check_petsc_counts(PetscIndex::I32, "C_EH", big, 1, 1).is_err());
        assert!(check_petsc_counts(PetscIndex::I32, "C_EH", 1, big, 1).is_err());
        assert!(check_petsc_counts(PetscIndex::I32, "C_EH", 1, 1, i32::MAX as u64).is_ok());
        assert!(check_petsc_counts(PetscIndex::I64, "C_EH", big, big, big).is_ok());
    }

    #[test]
    fn matrix_bytes_follow_the_petsc_layout() {
        // [[0, 2], [3, 4]] with the rows swapped and the columns kept.
        let m = SparseMatrix::new((2, 2), vec![0, 1, 3], vec![1, 0, 1], vec![2.0, 3.0, 4.0]);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.petsc");
        write_petsc_matrix(&p, &m, &[1, 0], &[0, 1], PetscIndex::I32).unwrap();
        let b = std::fs::read(&p).unwrap();
        let int = |k: usize| i32::from_be_bytes(b[4 * k..4 * k + 4].try_into().unwrap());
        let head: Vec<i32> = (0..9).map(int).collect();
        assert_eq!(head, [1_211_216, 2, 2, 3, 2, 1, 0, 1, 1]);
        let vals: Vec<f64> = (0..3)
            .map(|k| f64::from_be_bytes(b[36 + 8 * k..44 + 8 * k].try_into().unwrap()))
            .collect();
        assert_eq!(vals, [3.0, 4.0, 2.0]);
        assert_eq!(b.len(), 36 + 24);
    }

    #[test]
    fn vector_bytes_follow_the_petsc_layout() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.petsc");
        write_petsc_vector(&p, &[1.5, -2.0], &[1, 0], PetscIndex::I64).unwrap();
        let b = std::fs::read(&p).unwrap();
        assert_eq!(i64::from_be_bytes(b[0..8].try_into().unwrap()), 1_211_214);
        assert_eq!(i64::from_be_bytes(b[8..16].try_into().unwrap()), 2);
        assert_eq!(f64::from_be_bytes(b[16..24].try_into().unwrap()), -2.0);
        assert_eq!(f64::from_be_bytes(b[24..32].try_into().unwrap()), 1.5);
    }
}
