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
use std::io::{Read, Write};
use std::path::Path;

const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// Data alignment of the writers (numpy uses 64 since 1.14).
const ALIGN: usize = 64;
/// Elements are converted in chunks of this many bytes.
const CHUNK: usize = 1 << 16;

/// Element type of a `.npy` array handled by this module (all little-endian).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NpyDtype {
    /// `<f8`: IEEE-754 binary64.
    F64,
    /// `<f4`: IEEE-754 binary32.
    F32,
    /// `<i4`: signed 32-bit integer.
    I32,
    /// `<i8`: signed 64-bit integer.
    I64,
    /// `<u4`: unsigned 32-bit integer.
    U32,
    /// `|b1`: boolean, one byte 0 or 1.
    Bool,
    /// `|S<n>`: fixed-width byte string of `n ≥ 1` bytes, zero-padded.
    Bytes(usize),
}

impl NpyDtype {
    /// The numpy `descr` string, e.g. `<f8` or `|S3`.
    pub fn descr(&self) -> String {
        match self {
            NpyDtype::F64 => "<f8".into(),
            NpyDtype::F32 => "<f4".into(),
            NpyDtype::I32 => "<i4".into(),
            NpyDtype::I64 => "<i8".into(),
            NpyDtype::U32 => "<u4".into(),
            NpyDtype::Bool => "|b1".into(),
            NpyDtype::Bytes(n) => format!("|S{n}"),
        }
    }

    /// Size of one element in bytes.
    pub fn item_size(&self) -> usize {
        match self {
            NpyDtype::F64 | NpyDtype::I64 => 8,
            NpyDtype::F32 | NpyDtype::I32 | NpyDtype::U32 => 4,
            NpyDtype::Bool => 1,
            NpyDtype::Bytes(n) => *n,
        }
    }

    fn parse(descr: &str) -> std::result::Result<Self, String> {
        let supported = "supported: <f8, <f4, <i4, <i8, <u4, |b1, |S<n>";
        match descr {
            "<f8" => return Ok(NpyDtype::F64),
            "<f4" => return Ok(NpyDtype::F32),
            "<i4" => return Ok(NpyDtype::I32),
            "<i8" => return Ok(NpyDtype::I64),
            "<u4" => return Ok(NpyDtype::U32),
            "|b1" => return Ok(NpyDtype::Bool),
            _ => {}
        }
        if let Some(n) = descr.strip_prefix("|S") {
            return match n.parse::<usize>() {
                Ok(n) if n >= 1 => Ok(NpyDtype::Bytes(n)),
                _ => Err(format!("unsupported dtype '{descr}' ({supported})")),
            };
        }
        if descr.starts_with('>') {
            return Err(format!(
                "big-endian dtype '{descr}' is not supported (save the array as little-endian, \
                 e.g. with a.astype('<f8'))"
            ));
        }
        Err(format!("unsupported dtype '{descr}' ({supported})"))
    }
}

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

/// Python tuple literal of a shape: `()`, `(5,)`, `(3, 4)`.
fn shape_literal(shape: &[usize]) -> String {
    match shape {
        [] => "()".into(),
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// Human-readable shape for error messages.
fn shape_text(shape: &[usize]) -> String {
    shape_literal(shape)
}

/// Preamble and header of a C-order little-endian array, padded so that the data
/// starts on a 64-byte boundary. Version 1.0 unless the header needs more than 64 KiB.
pub(crate) fn npy_header(dtype: NpyDtype, shape: &[usize]) -> Vec<u8> {
    let dict = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}",
        dtype.descr(),
        shape_literal(shape)
    );
    let padded = |preamble: usize| {
        let unpadded = preamble + dict.len() + 1;
        dict.len() + (ALIGN - unpadded % ALIGN) % ALIGN + 1
    };
    let (major, preamble) = if padded(10) <= u16::MAX as usize {
        (1u8, 10)
    } else {
        (2u8, 12)
    };
    let header_len = padded(preamble);
    let mut out = Vec::with_capacity(preamble + header_len);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[major, 0]);
    if major == 1 {
        out.extend_from_slice(&(header_len as u16).to_le_bytes());
    } else {
        out.extend_from_slice(&(header_len as u32).to_le_bytes());
    }
    out.extend_from_slice(dict.as_bytes());
    out.resize(preamble + header_len - 1, b' ');
    out.push(b'\n');
    out
}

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
// Header parsing
// ---------------------------------------------------------------------------------

/// A parsed and validated header.
#[derive(Debug)]
struct Header {
    dtype: NpyDtype,
    shape: Vec<usize>,
    count: usize,
    /// Offset of the first data byte.
    data_offset: usize,
    /// Bytes of data the shape needs.
    data_len: u64,
}

/// A value of the Python literal subset used by `.npy` headers.
#[derive(Debug)]
enum Value {
    Str(String),
    Bool(bool),
    Int(u128),
    Seq(Vec<Value>),
    Other(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Str(s) => write!(f, "'{s}'"),
            Value::Bool(b) => write!(f, "{}", if *b { "True" } else { "False" }),
            Value::Int(n) => write!(f, "{n}"),
            Value::Seq(items) => {
                write!(f, "(")?;
                for (k, v) in items.iter().enumerate() {
                    if k > 0 {
                        write!(f, ", ")?;
                    }
                    write!(f, "{v}")?;
                }
                write!(f, ")")
            }
            Value::Other(w) => write!(f, "{w}"),
        }
    }
}

struct Literal<'a> {
    s: &'a [u8],
    pos: usize,
}

impl<'a> Literal<'a> {
    fn skip_ws(&mut self) {
        while self.pos < self.s.len() && matches!(self.s[self.pos], b' ' | b'\t' | b'\r' | b'\n') {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.s.get(self.pos).copied()
    }

    fn err(&self, what: &str) -> String {
        format!("cannot parse the header dict: {what} at byte {}", self.pos)
    }

    fn expect(&mut self, c: u8) -> std::result::Result<(), String> {
        if self.peek() == Some(c) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err(&format!("expected '{}'", c as char)))
        }
    }

    fn string(&mut self) -> std::result::Result<String, String> {
        let quote = self.s[self.pos];
        self.pos += 1;
        let start = self.pos;
        while self.pos < self.s.len() && self.s[self.pos] != quote {
            if self.s[self.pos] == b'\\' {
                return Err(self.err("escape sequences are not supported"));
            }
            self.pos += 1;
        }
        if self.pos >= self.s.len() {
            return Err(self.err("unterminated string"));
        }
        let text = String::from_utf8_lossy(&self.s[start..self.pos]).into_owned();
        self.pos += 1;
        Ok(text)
    }

    fn value(&mut self, depth: usize) -> std::result::Result<Value, String> {
        if depth > 8 {
            return Err(self.err("nesting too deep"));
        }
        match self.peek() {
            Some(b'\'') | Some(b'"') => Ok(Value::Str(self.string()?)),
            Some(open @ (b'(' | b'[')) => {
                let close = if open == b'(' { b')' } else { b']' };
                self.pos += 1;
                let mut items = Vec::new();
                loop {
                    if self.peek() == Some(close) {
                        self.pos += 1;
                        break;
                    }
                    items.push(self.value(depth + 1)?);
                    match self.peek() {
                        Some(b',') => self.pos += 1,
                        Some(c) if c == close => {}
                        _ => return Err(self.err("expected ',' or a closing bracket")),
                    }
                }
                Ok(Value::Seq(items))
            }
            Some(c) if c.is_ascii_digit() => {
                let start = self.pos;
                while self.pos < self.s.len() && self.s[self.pos].is_ascii_digit() {
                    self.pos += 1;
                }
                let digits = std::str::from_utf8(&self.s[start..self.pos]).unwrap_or("");
                let n = digits
                    .parse::<u128>()
                    .map_err(|_| self.err("integer too large"))?;
                // Python 2 long suffix, as written by old numpy versions.
                if self.pos < self.s.len() && matches!(self.s[self.pos], b'L' | b'l') {
                    self.pos += 1;
                }
                Ok(Value::Int(n))
            }
            Some(c) if c.is_ascii_alphabetic() || c == b'-' || c == b'{' => {
                let start = self.pos;
                while self.pos < self.s.len()
                    && (self.s[self.pos].is_ascii_alphanumeric()
                        || matches!(self.s[self.pos], b'_' | b'-'))
                {
                    self.pos += 1;
                }
                let word = String::from_utf8_lossy(&self.s[start..self.pos]).into_owned();
                match word.as_str() {
                    "True" => Ok(Value::Bool(true)),
                    "False" => Ok(Value::Bool(false)),
                    "" => Err(self.err("unexpected character")),
                    _ => Ok(Value::Other(word)),
                }
            }
            Some(_) => Err(self.err("unexpected character")),
            None => Err(self.err("unexpected end")),
        }
    }

    /// Parses `{ 'key': value, ... }` followed only by whitespace.
    fn dict(&mut self) -> std::result::Result<Vec<(String, Value)>, String> {
        self.expect(b'{')?;
        let mut entries = Vec::new();
        loop {
            match self.peek() {
                Some(b'}') => {
                    self.pos += 1;
                    break;
                }
                Some(b'\'') | Some(b'"') => {}
                _ => return Err(self.err("expected a quoted key or '}'")),
            }
            let key = self.string()?;
            self.expect(b':')?;
            let value = self.value(0)?;
            entries.push((key, value));
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b'}') => {}
                _ => return Err(self.err("expected ',' or '}'")),
            }
        }
        if self.peek().is_some() {
            return Err(self.err("unexpected text after the dict"));
        }
        Ok(entries)
    }
}

/// Parses the preamble from the first bytes of a file: `(major, minor, preamble
/// length, header length)`. `available` holds up to the first 12 bytes.
fn parse_preamble(available: &[u8]) -> std::result::Result<(u8, u8, usize, usize), String> {
    if available.is_empty() {
        return Err("empty file (expected a .npy array)".into());
    }
    let m = available.len().min(MAGIC.len());
    if available[..m] != MAGIC[..m] {
        return Err(format!(
            "not a .npy file (it starts with b\"{}\", not the magic b\"\\x93NUMPY\")",
            available[..m].escape_ascii()
        ));
    }
    if available.len() < 10 {
        return Err(format!(
            "truncated header: the file has {} bytes, shorter than the .npy preamble",
            available.len()
        ));
    }
    let (major, minor) = (available[6], available[7]);
    let (preamble, header_len) = match major {
        1 => (
            10,
            u16::from_le_bytes([available[8], available[9]]) as usize,
        ),
        2 | 3 => {
            if available.len() < 12 {
                return Err(format!(
                    "truncated header: the file has {} bytes, shorter than the .npy {major}.{minor} \
                     preamble",
                    available.len()
                ));
            }
            let n = u32::from_le_bytes([available[8], available[9], available[10], available[11]]);
            (12, n as usize)
        }
        _ => {
            return Err(format!(
                "unsupported .npy format version {major}.{minor} (supported: 1.0, 2.0, 3.0)"
            ))
        }
    };
    if minor != 0 {
        return Err(format!(
            "unsupported .npy format version {major}.{minor} (supported: 1.0, 2.0, 3.0)"
        ));
    }
    Ok((major, minor, preamble, header_len))
}

/// Validates the header dict `text` (the header bytes of version `major`) of a file of
/// `total_len` bytes whose data starts at `data_offset`.
fn parse_header(
    major: u8,
    text: &[u8],
    data_offset: usize,
    total_len: u64,
) -> std::result::Result<Header, String> {
    if major < 3 && !text.is_ascii() {
        return Err("the header is not ASCII text".into());
    }
    if major == 3 && std::str::from_utf8(text).is_err() {
        return Err("the header is not UTF-8 text".into());
    }
    let entries = Literal { s: text, pos: 0 }.dict()?;
    let (mut descr, mut fortran, mut shape) = (None, None, None);
    for (key, value) in entries {
        let slot = match key.as_str() {
            "descr" => &mut descr,
            "fortran_order" => &mut fortran,
            "shape" => &mut shape,
            _ => return Err(format!("unexpected header key '{key}'")),
        };
        if slot.is_some() {
            return Err(format!("header key '{key}' appears twice"));
        }
        *slot = Some(value);
    }
    let dtype = match descr {
        None => return Err("the header has no 'descr' key".into()),
        Some(Value::Str(d)) => NpyDtype::parse(&d)?,
        Some(Value::Seq(_)) => {
            return Err("structured (record) dtypes are not supported".into());
        }
        Some(v) => return Err(format!("header 'descr' is not a string: {v}")),
    };
    let fortran = match fortran {
        None => return Err("the header has no 'fortran_order' key".into()),
        Some(Value::Bool(b)) => b,
        Some(v) => return Err(format!("header 'fortran_order' is not True/False: {v}")),
    };
    let shape: Vec<usize> = match shape {
        None => return Err("the header has no 'shape' key".into()),
        Some(Value::Seq(items)) => items
            .into_iter()
            .map(|v| match v {
                Value::Int(n) => usize::try_from(n)
                    .map_err(|_| format!("header shape entry {n} does not fit in memory")),
                v => Err(format!("header shape entry is not an integer: {v}")),
            })
            .collect::<std::result::Result<_, _>>()?,
        Some(v) => return Err(format!("header 'shape' is not a tuple: {v}")),
    };
    if fortran && shape.len() >= 2 {
        return Err(format!(
            "fortran_order is True (column-major array of shape {}): only C order is \
             supported; save with numpy.ascontiguousarray(a)",
            shape_text(&shape)
        ));
    }
    let count = shape
        .iter()
        .try_fold(1usize, |acc, &n| acc.checked_mul(n))
        .ok_or_else(|| format!("header shape {} overflows", shape_text(&shape)))?;
    let data_len = (count as u64)
        .checked_mul(dtype.item_size() as u64)
        .ok_or_else(|| format!("header shape {} overflows", shape_text(&shape)))?;
    let available = total_len.saturating_sub(data_offset as u64);
    let what = format!("shape {} of {}", shape_text(&shape), dtype.descr());
    if available < data_len {
        return Err(format!(
            "truncated data: {what} needs {data_len} bytes after the header, the file has \
             {available}"
        ));
    }
    if available > data_len {
        return Err(format!(
            "{} unexpected bytes after the array data ({what} needs {data_len} bytes)",
            available - data_len
        ));
    }
    Ok(Header {
        dtype,
        shape,
        count,
        data_offset,
        data_len,
    })
}

/// Parses the preamble and header of an in-memory `.npy` file.
fn header_from_bytes(bytes: &[u8]) -> std::result::Result<Header, String> {
    let (major, _, preamble, header_len) = parse_preamble(&bytes[..bytes.len().min(12)])?;
    let end = preamble
        .checked_add(header_len)
        .filter(|&e| e <= bytes.len())
        .ok_or_else(|| truncated_header(header_len, bytes.len() - preamble))?;
    parse_header(major, &bytes[preamble..end], end, bytes.len() as u64)
}

fn truncated_header(header_len: usize, available: usize) -> String {
    format!(
        "truncated header: it claims {header_len} bytes but only {available} follow the \
         preamble"
    )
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
            let mut out: Vec<$t> = Vec::with_capacity(count);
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
    let mut text = first[preamble.min(first.len())..].to_vec();
    text.truncate(header_len);
    let missing = header_len - text.len();
    let start = text.len();
    text.resize(header_len, 0);
    if missing > 0 {
        file.read_exact(&mut text[start..])
            .map_err(|e| Error::io(path, e))?;
    }
    let data_offset = preamble + header_len;
    let header =
        parse_header(major, &text, data_offset, total).map_err(|r| Error::bad_file(path, r))?;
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
