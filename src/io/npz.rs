//! scipy's `.npz` layout of a CSR sparse matrix (`scipy.sparse.save_npz` /
//! `scipy.sparse.load_npz`). Nothing in sph-op reads these archives back: the tests
//! check them with the `zip` and `npyz` crates and with scipy itself.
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

use crate::error::Result;
use crate::io::npy::{npy_bytes_byte_string, write_elements};
use crate::io::npy_header::{npy_header, NpyDtype};
use crate::io::zip::{write_zip, Member, Zip64};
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    fn sample() -> SparseMatrix {
        SparseMatrix::new(
            (3, 4),
            vec![0, 2, 2, 4],
            vec![0, 3, 1, 2],
            vec![1.5, -0.0, f64::MIN_POSITIVE, 1e300],
        )
    }

    #[test]
    fn zip64_archive_holds_the_matrix_and_python_reads_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("op64.npz");
        let m = sample();
        write_scipy_csr_npz_with(&path, &m, Zip64::Always).unwrap();
        // Every local header needs version 4.5 (ZIP64) and every member is stored.
        let bytes = std::fs::read(&path).unwrap();
        let mut archive = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
        assert_eq!(archive.len(), 5);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for k in 0..archive.len() {
            let mut f = archive.by_index(k).unwrap();
            assert_eq!(f.compression(), zip::CompressionMethod::Stored);
            let at = f.header_start() as usize;
            assert_eq!(&bytes[at..at + 4], b"PK\x03\x04");
            assert_eq!(u16::from_le_bytes([bytes[at + 4], bytes[at + 5]]), 45);
            let mut body = Vec::new();
            f.read_to_end(&mut body).unwrap();
            if f.name() == "data.npy" {
                let npy = npyz::NpyFile::new(&body[..]).unwrap();
                assert_eq!(bits(&npy.into_vec::<f64>().unwrap()), bits(m.data()));
            }
        }
        // Python's zipfile (numpy.load, scipy.sparse.load_npz) reads the ZIP64 form.
        let have_scipy = std::process::Command::new("python3")
            .args(["-c", "import scipy"])
            .output()
            .is_ok_and(|o| o.status.success());
        if !have_scipy {
            assert!(
                std::env::var_os("SPH_OP_REQUIRE_SCIPY").is_none(),
                "SPH_OP_REQUIRE_SCIPY is set but python3 cannot import scipy"
            );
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
