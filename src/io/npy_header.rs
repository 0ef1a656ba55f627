//! The `.npy` header: magic, version, header length and the Python dict literal
//! `{'descr': ..., 'fortran_order': ..., 'shape': ...}`; writing it and parsing it.
//!
//! Parsing validates everything a reader needs before it allocates: the version and
//! the header length against the file size (here: npyz allocates whatever length the
//! preamble claims), the dict literal (parsed by npyz), the dtype, the order, and the
//! data size the shape implies against the bytes that follow.

const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// Data alignment of the writers (numpy uses 64 since 1.14).
const ALIGN: usize = 64;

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
pub(crate) fn shape_text(shape: &[usize]) -> String {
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

// ---------------------------------------------------------------------------------
// Header parsing
// ---------------------------------------------------------------------------------

/// A parsed and validated header.
#[derive(Debug)]
pub(crate) struct Header {
    pub(crate) dtype: NpyDtype,
    pub(crate) shape: Vec<usize>,
    pub(crate) count: usize,
    /// Offset of the first data byte.
    pub(crate) data_offset: usize,
    /// Bytes of data the shape needs.
    pub(crate) data_len: u64,
}

/// Parses the preamble from the first bytes of a file: `(major, minor, preamble
/// length, header length)`. `available` holds up to the first 12 bytes.
pub(crate) fn parse_preamble(
    available: &[u8],
) -> std::result::Result<(u8, u8, usize, usize), String> {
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

/// Validates the header of version `major` of a file of `total_len` bytes: `prefix` is
/// the file's first bytes up to the first data byte (preamble, then `header_text_at..`
/// the header text), already checked by [`parse_preamble`] and bounded by the file size.
///
/// The dict literal is parsed by [`npyz::NpyHeader`]; this checks the text encoding
/// first (npyz decodes every version as UTF-8) and then what npyz leaves to its
/// caller: the element type, the order, and the data size the shape implies against
/// the bytes that follow (npyz would read an element stream of any claimed length).
pub(crate) fn parse_header(
    major: u8,
    prefix: &[u8],
    header_text_at: usize,
    total_len: u64,
) -> std::result::Result<Header, String> {
    let text = &prefix[header_text_at..];
    if major < 3 && !text.is_ascii() {
        return Err("the header is not ASCII text".into());
    }
    if major == 3 && std::str::from_utf8(text).is_err() {
        return Err("the header is not UTF-8 text".into());
    }
    let parsed = npyz::NpyHeader::from_reader(prefix)
        .map_err(|e| format!("cannot parse the header: {e}"))?;
    let dtype = match parsed.dtype() {
        npyz::DType::Plain(type_str) => NpyDtype::parse(&type_str.to_string())?,
        npyz::DType::Record(_) | npyz::DType::Array(..) => {
            return Err("structured (record) dtypes are not supported".into());
        }
    };
    let fortran = parsed.order() == npyz::Order::Fortran;
    let shape: Vec<usize> = parsed
        .shape()
        .iter()
        .map(|&n| {
            usize::try_from(n).map_err(|_| format!("header shape entry {n} does not fit in memory"))
        })
        .collect::<std::result::Result<_, _>>()?;
    let data_offset = prefix.len();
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
pub(crate) fn header_from_bytes(bytes: &[u8]) -> std::result::Result<Header, String> {
    let (major, _, preamble, header_len) = parse_preamble(&bytes[..bytes.len().min(12)])?;
    let end = preamble
        .checked_add(header_len)
        .filter(|&e| e <= bytes.len())
        .ok_or_else(|| truncated_header(header_len, bytes.len() - preamble))?;
    parse_header(major, &bytes[..end], preamble, bytes.len() as u64)
}

pub(crate) fn truncated_header(header_len: usize, available: usize) -> String {
    format!(
        "truncated header: it claims {header_len} bytes but only {available} follow the \
         preamble"
    )
}
