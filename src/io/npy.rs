//! NumPy `.npy` arrays (format versions 1.0, 2.0 and 3.0), little-endian only.
//!
//! The format (<https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html>):
//! the magic `\x93NUMPY`, a major and a minor version byte, the header length
//! (`u16` in version 1, `u32` in versions 2 and 3), then an ASCII (version 3: UTF-8)
//! Python dict literal `{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }`
//! padded with spaces and a final newline so that the data starts on a 64-byte
//! boundary, then the raw elements in C (row-major) order.
//!
//! Writers produce version 1.0 (2.0 only if the header would not fit in 64 KiB), C
//! order, little-endian, exactly as `numpy.save` does. Readers accept versions 1–3 and
//! the element types of [`NpyDtype`]; they reject big-endian data, structured dtypes,
//! Fortran-ordered arrays of two or more dimensions, truncated files and files with
//! bytes after the array. Every length read from a file is checked against the file
//! size before anything is allocated.

use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use crate::io::npy_header::{
    header_from_bytes, npy_header, parse_header, parse_preamble, shape_text, truncated_header,
    Header, NpyDtype,
};
use std::io::{Read, Write};
use std::path::Path;

/// Elements are converted in chunks of this many bytes.
const CHUNK: usize = 1 << 16;

/// The elements of a `.npy` array, by element type.
#[derive(Debug, Clone, PartialEq)]
pub enum NpyData {
    /// `<f8` elements.
    F64(Vec<f64>),
    /// `<f4` elements.
    F32(Vec<f32>),
    /// `<i4` elements.
    I32(Vec<i32>),
    /// `<i8` elements.
    I64(Vec<i64>),
    /// `<u4` elements.
    U32(Vec<u32>),
    /// `|b1` elements.
    Bool(Vec<bool>),
    /// `|S<item_size>` elements, concatenated (each zero-padded to `item_size` bytes).
    Bytes {
        /// Width of one string in bytes.
        item_size: usize,
        /// `len × item_size` bytes.
        bytes: Vec<u8>,
    },
}

/// A `.npy` array read into memory: its shape and its elements in C order.
///
/// # Invariants
/// The number of elements equals the product of `shape` (1 for a 0-d array).
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    /// Extent of each axis; empty for a 0-d (scalar) array.
    pub shape: Vec<usize>,
    /// The elements in C (row-major) order.
    pub data: NpyData,
}

impl NpyArray {
    /// The element type.
    pub fn dtype(&self) -> NpyDtype {
        match &self.data {
            NpyData::F64(_) => NpyDtype::F64,
            NpyData::F32(_) => NpyDtype::F32,
            NpyData::I32(_) => NpyDtype::I32,
            NpyData::I64(_) => NpyDtype::I64,
            NpyData::U32(_) => NpyDtype::U32,
            NpyData::Bool(_) => NpyDtype::Bool,
            NpyData::Bytes { item_size, .. } => NpyDtype::Bytes(*item_size),
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// True when the array holds no element (some axis has extent 0).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

// ---------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------

/// Writes fixed-size encoded elements through a bounded buffer.
pub(crate) fn write_elements<W: Write + ?Sized, const N: usize>(
    w: &mut W,
    elements: impl Iterator<Item = [u8; N]>,
) -> std::io::Result<()> {
    let mut buf = Vec::with_capacity(CHUNK);
    for e in elements {
        buf.extend_from_slice(&e);
        if buf.len() + N > CHUNK {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    w.write_all(&buf)
}

fn element_count(shape: &[usize]) -> usize {
    shape
        .iter()
        .try_fold(1usize, |acc, &n| acc.checked_mul(n))
        .unwrap_or_else(|| panic!("npy: shape {} overflows usize", shape_text(shape)))
}

fn check_shape(shape: &[usize], len: usize) {
    let count = element_count(shape);
    assert_eq!(
        count,
        len,
        "npy: shape {} holds {count} elements but {len} were given",
        shape_text(shape)
    );
}

/// Writes `data` (C order) with the given `shape` as a `<f8` `.npy` file, atomically.
///
/// # Panics
/// If the product of `shape` is not `data.len()`.
pub fn write_npy_f64(path: &Path, shape: &[usize], data: &[f64]) -> Result<()> {
    check_shape(shape, data.len());
    let header = npy_header(NpyDtype::F64, shape);
    write_atomic_with(path, |w| {
        w.write_all(&header)?;
        write_elements(w, data.iter().map(|v| v.to_le_bytes()))
    })
}

/// The bytes of a `<f8` `.npy` file holding `data` (C order) with the given `shape`.
///
/// # Panics
/// If the product of `shape` is not `data.len()`.
pub fn npy_bytes_f64(shape: &[usize], data: &[f64]) -> Vec<u8> {
    check_shape(shape, data.len());
    let mut out = npy_header(NpyDtype::F64, shape);
    out.reserve(data.len() * 8);
    data.iter()
        .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    out
}

/// The bytes of a 1-D `<u4` `.npy` file.
pub fn npy_bytes_u32(data: &[u32]) -> Vec<u8> {
    let mut out = npy_header(NpyDtype::U32, &[data.len()]);
    out.reserve(data.len() * 4);
    data.iter()
        .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    out
}

/// The bytes of a 1-D `<i4` `.npy` file.
pub fn npy_bytes_i32(data: &[i32]) -> Vec<u8> {
    let mut out = npy_header(NpyDtype::I32, &[data.len()]);
    out.reserve(data.len() * 4);
    data.iter()
        .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    out
}

/// The bytes of a 1-D `<i8` `.npy` file.
pub fn npy_bytes_i64(data: &[i64]) -> Vec<u8> {
    let mut out = npy_header(NpyDtype::I64, &[data.len()]);
    out.reserve(data.len() * 8);
    data.iter()
        .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    out
}

/// The bytes of a 0-d `|S<n>` `.npy` file holding the byte string `s`, as
/// `numpy.save(f, b'csr')` writes it (`n = s.len()`; an empty string is stored as
/// `|S1` with one zero byte, as numpy does).
pub fn npy_bytes_byte_string(s: &[u8]) -> Vec<u8> {
    let n = s.len().max(1);
    let mut out = npy_header(NpyDtype::Bytes(n), &[]);
    out.extend_from_slice(s);
    out.resize(out.len() + (n - s.len()), 0);
    out
}

// ---------------------------------------------------------------------------------
// Element decoding
// ---------------------------------------------------------------------------------

/// Decodes `count` elements of `dtype` read in chunks by `fill` (which fills the whole
/// slice it is given). The allocation is `count` elements, validated by the caller.
fn decode<E>(
    dtype: NpyDtype,
    count: usize,
    mut fill: impl FnMut(&mut [u8]) -> std::result::Result<(), E>,
) -> std::result::Result<std::result::Result<NpyData, String>, E> {
    macro_rules! numbers {
        ($t:ty, $n:expr, $variant:ident) => {{
            let mut out: Vec<$t> = Vec::new();
            if out.try_reserve_exact(count).is_err() {
                return Ok(Err(format!(
                    "cannot allocate {count} elements (out of memory)"
                )));
            }
            let mut buf = vec![0u8; CHUNK.min(count * $n).max($n)];
            let mut left = count;
            while left > 0 {
                let k = left.min(buf.len() / $n);
                fill(&mut buf[..k * $n])?;
                out.extend(
                    buf[..k * $n]
                        .chunks_exact($n)
                        .map(|c| <$t>::from_le_bytes(c.try_into().expect("chunk size"))),
                );
                left -= k;
            }
            Ok(Ok(NpyData::$variant(out)))
        }};
    }
    match dtype {
        NpyDtype::F64 => numbers!(f64, 8, F64),
        NpyDtype::F32 => numbers!(f32, 4, F32),
        NpyDtype::I32 => numbers!(i32, 4, I32),
        NpyDtype::I64 => numbers!(i64, 8, I64),
        NpyDtype::U32 => numbers!(u32, 4, U32),
        NpyDtype::Bool => {
            let mut bytes = vec![0u8; count];
            fill(&mut bytes)?;
            if let Some(i) = bytes.iter().position(|&b| b > 1) {
                return Ok(Err(format!(
                    "boolean element {i} has the byte value {} (expected 0 or 1)",
                    bytes[i]
                )));
            }
            Ok(Ok(NpyData::Bool(
                bytes.into_iter().map(|b| b == 1).collect(),
            )))
        }
        NpyDtype::Bytes(n) => {
            let mut bytes = vec![0u8; count * n];
            fill(&mut bytes)?;
            Ok(Ok(NpyData::Bytes {
                item_size: n,
                bytes,
            }))
        }
    }
}

// ---------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------

/// Opens a `.npy` file and parses its header, leaving the file at the first data byte.
fn open(path: &Path) -> Result<(std::fs::File, Header)> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let total = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut first = vec![0u8; total.min(12) as usize];
    file.read_exact(&mut first)
        .map_err(|e| Error::io(path, e))?;
    let (major, _, preamble, header_len) =
        parse_preamble(&first).map_err(|r| Error::bad_file(path, r))?;
    let available = total - preamble as u64;
    if (header_len as u64) > available {
        return Err(Error::bad_file(
            path,
            truncated_header(header_len, available as usize),
        ));
    }
    // The header length is now bounded by the file size.
    let data_offset = preamble + header_len;
    let mut prefix = first;
    prefix.truncate(data_offset);
    let start = prefix.len();
    prefix.resize(data_offset, 0);
    file.read_exact(&mut prefix[start..])
        .map_err(|e| Error::io(path, e))?;
    let header =
        parse_header(major, &prefix, preamble, total).map_err(|r| Error::bad_file(path, r))?;
    // `first` may have read past the header (a tiny header): seek to the data.
    use std::io::{Seek, SeekFrom};
    file.seek(SeekFrom::Start(data_offset as u64))
        .map_err(|e| Error::io(path, e))?;
    Ok((file, header))
}

fn read_body(path: &Path, file: &mut std::fs::File, header: &Header) -> Result<NpyData> {
    debug_assert!(header.data_len >= header.count as u64);
    decode(header.dtype, header.count, |buf| file.read_exact(buf))
        .map_err(|e| Error::io(path, e))?
        .map_err(|r| Error::bad_file(path, r))
}

/// Reads a `.npy` file of any element type of [`NpyDtype`].
pub fn read_npy(path: &Path) -> Result<NpyArray> {
    let (mut file, header) = open(path)?;
    let data = read_body(path, &mut file, &header)?;
    Ok(NpyArray {
        shape: header.shape,
        data,
    })
}

/// Reads a C-order little-endian floating-point `.npy` file: `(shape, elements)`.
/// `<f8` is returned as is, `<f4` is converted exactly to `f64`; other element types
/// are an error.
pub fn read_npy_f64(path: &Path) -> Result<(Vec<usize>, Vec<f64>)> {
    let (mut file, header) = open(path)?;
    if !matches!(header.dtype, NpyDtype::F64 | NpyDtype::F32) {
        return Err(Error::bad_file(
            path,
            format!(
                "dtype '{}' is not a floating-point array (expected '<f8' or '<f4')",
                header.dtype.descr()
            ),
        ));
    }
    let data = match read_body(path, &mut file, &header)? {
        NpyData::F64(v) => v,
        NpyData::F32(v) => v.into_iter().map(f64::from).collect(),
        _ => unreachable!("dtype checked above"),
    };
    Ok((header.shape, data))
}

/// Parses an in-memory `.npy` file (e.g. an `.npz` member). `name` is used as the file
/// name in errors.
pub fn parse_npy(name: &str, bytes: &[u8]) -> Result<NpyArray> {
    let bad = |reason: String| Error::BadFile {
        path: name.to_string(),
        reason,
    };
    let header = header_from_bytes(bytes).map_err(bad)?;
    let mut pos = header.data_offset;
    let data = decode::<std::convert::Infallible>(header.dtype, header.count, |buf| {
        buf.copy_from_slice(&bytes[pos..pos + buf.len()]);
        pos += buf.len();
        Ok(())
    })
    .unwrap_or_else(|never| match never {})
    .map_err(bad)?;
    Ok(NpyArray {
        shape: header.shape,
        data,
    })
}
