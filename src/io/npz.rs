//! scipy's `.npz` layout of a CSR sparse matrix (`scipy.sparse.save_npz` /
//! `scipy.sparse.load_npz`), and a reader of `.npz` archives of stored members.
//!
//! The archive holds five `.npy` members, as `save_npz(f, m, compressed=False)`
//! writes them:
//!
//! | member       | dtype        | content                           |
//! |--------------|--------------|-----------------------------------|
//! | `data.npy`   | `<f8`        | the stored values, row by row     |
//! | `indices.npy`| `<i4` / `<i8`| the column of each stored value   |
//! | `indptr.npy` | `<i4` / `<i8`| row `i` is `indptr[i]..indptr[i+1]` |
//! | `shape.npy`  | `<i8`        | `(rows, cols)`                    |
//! | `format.npy` | `|S3`        | the 0-d byte string `b'csr'`      |
//!
//! `indices` and `indptr` share one index type, as scipy's own arrays do: `<i4` when
//! both the column count and the number of stored values fit in `i32`, `<i8`
//! otherwise. `scipy.sparse.load_npz` then returns a `csr_matrix` equal to the
//! operator, bit for bit.
//!
//! Large operators: members are stored uncompressed and streamed to the file (no
//! in-memory copy of the arrays). A member of 4 GiB or more (over 2^29 stored values)
//! is written with ZIP64 records, which Python's `zipfile` and therefore
//! `numpy.load` read; archives below that size are plain ZIP files.

use crate::error::{Error, Result};
use crate::io::npy::{npy_bytes_byte_string, parse_npy, write_elements, NpyArray, NpyData};
use crate::io::npy_header::{npy_header, NpyDtype};
use crate::io::zip::{read_zip, write_zip, Member, Zip64};
use crate::operator::SparseMatrix;
use std::borrow::Cow;
use std::io::Write;
use std::path::Path;

/// Writes `m` as a scipy CSR `.npz` archive (stored members), atomically.
///
/// A CSC-stored matrix is converted to CSR first. The result loads with
/// `scipy.sparse.load_npz(path)` and with `numpy.load(path)`.
pub fn write_scipy_csr_npz(path: &Path, m: &SparseMatrix) -> Result<()> {
    write_scipy_csr_npz_with(path, m, Zip64::WhenNeeded)
}

pub(crate) fn write_scipy_csr_npz_with(path: &Path, m: &SparseMatrix, zip64: Zip64) -> Result<()> {
    let m: Cow<'_, SparseMatrix> = if m.is_csr() {
        Cow::Borrowed(m)
    } else {
        Cow::Owned(m.to_csr())
    };
    let raw = m.indptr();
    let raw = raw.raw_storage();
    let (first, last) = (raw[0], raw[raw.len() - 1]);
    let indices = &m.indices()[first..last];
    let data = &m.data()[first..last];
    let nnz = data.len();
    let wide = m.cols() > i32::MAX as usize || nnz > i32::MAX as usize;
    let index_dtype = if wide { NpyDtype::I64 } else { NpyDtype::I32 };

    let mut members: Vec<Member<'_>> = Vec::with_capacity(5);
    let item = index_dtype.item_size() as u64;
    members.push(member(
        "indices.npy",
        npy_header(index_dtype, &[nnz]),
        nnz as u64 * item,
        move |w| {
            if wide {
                write_elements(w, indices.iter().map(|&j| (j as i64).to_le_bytes()))
            } else {
                write_elements(w, indices.iter().map(|&j| (j as i32).to_le_bytes()))
            }
        },
    ));
    members.push(member(
        "indptr.npy",
        npy_header(index_dtype, &[raw.len()]),
        raw.len() as u64 * item,
        move |w| {
            if wide {
                write_elements(w, raw.iter().map(|&p| ((p - first) as i64).to_le_bytes()))
            } else {
                write_elements(w, raw.iter().map(|&p| ((p - first) as i32).to_le_bytes()))
            }
        },
    ));
    let format = npy_bytes_byte_string(b"csr");
    members.push(member("format.npy", format, 0, |_| Ok(())));
    let shape = [m.rows() as i64, m.cols() as i64];
    members.push(member(
        "shape.npy",
        npy_header(NpyDtype::I64, &[2]),
        16,
        move |w| write_elements(w, shape.iter().map(|v| v.to_le_bytes())),
    ));
    members.push(member(
        "data.npy",
        npy_header(NpyDtype::F64, &[nnz]),
        nnz as u64 * 8,
        move |w| write_elements(w, data.iter().map(|v| v.to_le_bytes())),
    ));
    write_zip(path, members, zip64)
}

/// A member made of an `.npy` header and a body of `body_len` bytes.
fn member<'a>(
    name: &str,
    header: Vec<u8>,
    body_len: u64,
    body: impl FnOnce(&mut dyn Write) -> std::io::Result<()> + 'a,
) -> Member<'a> {
    Member {
        name: name.to_string(),
        len: header.len() as u64 + body_len,
        body: Box::new(move |w: &mut dyn Write| {
            w.write_all(&header)?;
            body(w)
        }),
    }
}

/// Reads every member of an `.npz` archive of stored (uncompressed) members, as
/// `numpy.savez` writes them: `(key, array)` in archive order, the key being the
/// member name without its `.npy` suffix (the key of `numpy.load(path)[key]`).
///
/// Compressed archives (`numpy.savez_compressed`) and members that are not `.npy`
/// arrays are an error.
pub fn read_npz_members(path: &Path) -> Result<Vec<(String, NpyArray)>> {
    read_zip(path)?
        .into_iter()
        .map(|(name, bytes)| {
            let key = name.strip_suffix(".npy").ok_or_else(|| {
                Error::bad_file(path, format!("member '{name}' is not a .npy array"))
            })?;
            let array = parse_npy(&format!("{} (member {name})", path.display()), &bytes)?;
            Ok((key.to_string(), array))
        })
        .collect()
}

/// Non-negative integers of an index member, as `usize`.
fn index_values(path: &Path, key: &str, a: &NpyArray) -> Result<Vec<usize>> {
    let bad = |r: String| Error::bad_file(path, format!("member '{key}': {r}"));
    if a.shape.len() != 1 {
        return Err(bad(format!(
            "expected a 1-D array, got shape {:?}",
            a.shape
        )));
    }
    let signed: Box<dyn Iterator<Item = i64> + '_> = match &a.data {
        NpyData::I32(v) => Box::new(v.iter().map(|&x| x as i64)),
        NpyData::I64(v) => Box::new(v.iter().copied()),
        NpyData::U32(v) => Box::new(v.iter().map(|&x| x as i64)),
        _ => {
            return Err(bad(format!(
                "dtype '{}' is not an integer index type (expected <i4 or <i8)",
                a.dtype().descr()
            )))
        }
    };
    signed
        .enumerate()
        .map(|(k, x)| usize::try_from(x).map_err(|_| bad(format!("entry {k} is negative ({x})"))))
        .collect()
}

/// Reads a scipy CSR `.npz` archive (stored members, as written by
/// [`write_scipy_csr_npz`] or `scipy.sparse.save_npz(f, m, compressed=False)`) into a
/// [`SparseMatrix`].
///
/// Checks the `format` (`csr`), the `shape`, the index arrays (`indptr` starts at 0,
/// never decreases and ends at the number of stored values; every column is inside
/// the shape and fits the `u32` column index of [`SparseMatrix`]) and the lengths.
/// Unsorted columns within a row are sorted and duplicates summed, which is what
/// scipy means by them. `<f4` values are converted to `f64`.
pub fn read_scipy_csr_npz(path: &Path) -> Result<SparseMatrix> {
    let mut members = read_npz_members(path)?;
    let mut take = |key: &str| -> Result<NpyArray> {
        let k = members.iter().position(|(n, _)| n == key).ok_or_else(|| {
            Error::bad_file(path, format!("no '{key}' member (not a scipy sparse .npz)"))
        })?;
        Ok(members.swap_remove(k).1)
    };
    let bad = |r: String| Error::bad_file(path, r);

    let format = take("format")?;
    match &format.data {
        NpyData::Bytes { bytes, .. } if format.shape.is_empty() => {
            let text = String::from_utf8_lossy(bytes);
            let text = text.trim_end_matches('\0');
            if text != "csr" {
                return Err(bad(format!(
                    "sparse format '{text}' is not supported (expected 'csr'; convert with \
                     m.tocsr())"
                )));
            }
        }
        _ => return Err(bad("member 'format' is not a 0-d byte string".into())),
    }
    let shape = index_values(path, "shape", &take("shape")?)?;
    let [rows, cols] = shape[..] else {
        return Err(bad(format!(
            "member 'shape' has {} entries, expected 2",
            shape.len()
        )));
    };
    if cols > u32::MAX as usize + 1 {
        return Err(bad(format!(
            "{cols} columns do not fit the u32 column index of the operator type"
        )));
    }
    let indptr = index_values(path, "indptr", &take("indptr")?)?;
    let indices = index_values(path, "indices", &take("indices")?)?;
    let data_member = take("data")?;
    if data_member.shape.len() != 1 {
        return Err(bad(format!(
            "member 'data': expected a 1-D array, got shape {:?}",
            data_member.shape
        )));
    }
    let data: Vec<f64> = match data_member.data {
        NpyData::F64(v) => v,
        NpyData::F32(v) => v.into_iter().map(f64::from).collect(),
        other => {
            let a = NpyArray {
                shape: data_member.shape,
                data: other,
            };
            return Err(bad(format!(
                "member 'data': dtype '{}' is not <f8 or <f4",
                a.dtype().descr()
            )));
        }
    };
    if indptr.len() != rows + 1 {
        return Err(bad(format!(
            "member 'indptr' has {} entries for {rows} rows (expected {})",
            indptr.len(),
            rows + 1
        )));
    }
    if indices.len() != data.len() {
        return Err(bad(format!(
            "member 'indices' has {} entries but 'data' has {}",
            indices.len(),
            data.len()
        )));
    }
    if indptr[0] != 0 || indptr[rows] != data.len() {
        return Err(bad(format!(
            "member 'indptr' must run from 0 to the {} stored values, it runs from {} to {}",
            data.len(),
            indptr[0],
            indptr[rows]
        )));
    }
    if let Some(i) = (0..rows).find(|&i| indptr[i] > indptr[i + 1]) {
        return Err(bad(format!("member 'indptr' decreases at row {i}")));
    }
    if let Some(k) = indices.iter().position(|&j| j >= cols) {
        return Err(bad(format!(
            "member 'indices': entry {k} is column {} but the matrix has {cols} columns",
            indices[k]
        )));
    }

    // Sort each row and sum duplicates.
    let mut out_ptr = Vec::with_capacity(rows + 1);
    let mut out_idx: Vec<u32> = Vec::with_capacity(indices.len());
    let mut out_val = Vec::with_capacity(data.len());
    out_ptr.push(0usize);
    let mut row: Vec<(usize, f64)> = Vec::new();
    for i in 0..rows {
        let range = indptr[i]..indptr[i + 1];
        let sorted = indices[range.clone()].windows(2).all(|w| w[0] < w[1]);
        if sorted {
            out_idx.extend(indices[range.clone()].iter().map(|&j| j as u32));
            out_val.extend_from_slice(&data[range]);
        } else {
            row.clear();
            row.extend(range.map(|k| (indices[k], data[k])));
            row.sort_by_key(|e| e.0);
            for &(j, v) in &row {
                if out_idx.len() > out_ptr[i] && *out_idx.last().expect("nonempty") == j as u32 {
                    *out_val.last_mut().expect("nonempty") += v;
                } else {
                    out_idx.push(j as u32);
                    out_val.push(v);
                }
            }
        }
        out_ptr.push(out_idx.len());
    }
    SparseMatrix::try_new((rows, cols), out_ptr, out_idx, out_val)
        .map_err(|(.., e)| bad(format!("invalid CSR structure: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> SparseMatrix {
        SparseMatrix::new(
            (3, 4),
            vec![0, 2, 2, 4],
            vec![0, 3, 1, 2],
            vec![1.5, -0.0, f64::MIN_POSITIVE, 1e300],
        )
    }

    #[test]
    fn zip64_archive_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("op64.npz");
        let m = sample();
        write_scipy_csr_npz_with(&path, &m, Zip64::Always).unwrap();
        let back = read_scipy_csr_npz(&path).unwrap();
        assert_eq!(back.indptr().raw_storage(), m.indptr().raw_storage());
        assert_eq!(back.indices(), m.indices());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(back.data()), bits(m.data()));
        // Python's zipfile (numpy.load, scipy.sparse.load_npz) reads the ZIP64 form.
        let have_scipy = std::process::Command::new("python3")
            .args(["-c", "import scipy"])
            .output()
            .is_ok_and(|o| o.status.success());
        if !have_scipy {
            eprintln!("note: python3 with scipy not found; skipping the ZIP64 scipy check");
            return;
        }
        let script = "import sys, zipfile, scipy.sparse as sp\n\
                      z = zipfile.ZipFile(sys.argv[1]); assert z.testzip() is None\n\
                      m = sp.load_npz(sys.argv[1]).tocsr()\n\
                      print(m.shape, m.indptr.tolist(), m.indices.tolist(), \
                      m.data.view('<u8').tolist())";
        let out = std::process::Command::new("python3")
            .args(["-c", script, path.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "python failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let expected = format!("(3, 4) [0, 2, 2, 4] [0, 3, 1, 2] {:?}", bits(m.data()));
        assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), expected);
    }
}
