//! The bincode wire format, kept in this one module.
//!
//! The bincode crate is unmaintained (RUSTSEC-2025-0141) and its 3.0.0 release is a
//! tombstone that does not compile, so the dependency is pinned to `=2.0.1`. It is
//! used for the small header only. The large arrays are written in the same wire
//! format (a fixed-width u64 length, then the little-endian elements) by bulk copies,
//! because element-wise serde decoding cannot reach the load-speed target and would
//! need a second copy of the data; `tests/store_wire.rs` decodes a whole payload with
//! bincode's serde decoder to show the layouts agree.

use bytemuck::Pod;
use std::io::{Read, Write};

/// The bincode configuration of the file: little-endian, fixed-width integers.
pub fn config() -> bincode::config::Configuration<
    bincode::config::LittleEndian,
    bincode::config::Fixint,
    bincode::config::Limit<{ MAX_HEADER_BYTES }>,
> {
    bincode::config::standard()
        .with_little_endian()
        .with_fixed_int_encoding()
        .with_limit::<{ MAX_HEADER_BYTES }>()
}

/// Largest header accepted (64 MiB; real headers are a few kB).
pub const MAX_HEADER_BYTES: usize = 64 << 20;

/// Encodes the header.
pub fn encode_header<T: serde::Serialize>(h: &T) -> Vec<u8> {
    bincode::serde::encode_to_vec(h, config()).expect("header encodes")
}

/// Decodes the header; the error says what is wrong in words (bincode's own text is
/// a debug dump).
pub fn decode_header<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<(T, usize), String> {
    bincode::serde::decode_from_slice(bytes, config()).map_err(|e| describe_decode(&e))
}

/// A sentence for a bincode decoding error.
fn describe_decode(e: &bincode::error::DecodeError) -> String {
    use bincode::error::DecodeError as D;
    match e {
        D::UnexpectedEnd { additional } => {
            format!("the header ends {additional} byte(s) too early")
        }
        D::LimitExceeded => {
            format!("a length in the header exceeds the header limit of {MAX_HEADER_BYTES} bytes")
        }
        D::InvalidIntegerType { .. } | D::OutsideUsizeRange(_) => {
            "an integer in the header is out of range".into()
        }
        D::UnexpectedVariant {
            type_name, found, ..
        } => {
            format!("unknown variant {found} of {type_name} in the header")
        }
        D::Utf8 { .. } => "a text field of the header is not valid UTF-8".into(),
        D::InvalidCharEncoding(_) => "a character in the header is not valid".into(),
        D::InvalidBooleanValue(v) => format!("a flag in the header is {v}, not 0 or 1"),
        D::ArrayLengthMismatch { required, found } => {
            format!("an array in the header has {found} entries, expected {required}")
        }
        D::OtherString(s) => s.clone(),
        D::Other(s) => (*s).to_string(),
        D::Io { inner, .. } => format!("read error in the header: {inner}"),
        _ => "the header does not decode".into(),
    }
}

/// A writer that keeps the CRC-32 of what passes through.
pub struct CrcWriter<W: Write> {
    /// The inner writer.
    pub inner: W,
    /// Running checksum.
    pub crc: crc32fast::Hasher,
    /// Bytes written.
    pub written: u64,
}

impl<W: Write> CrcWriter<W> {
    /// Wraps `inner`.
    pub fn new(inner: W) -> Self {
        CrcWriter {
            inner,
            crc: crc32fast::Hasher::new(),
            written: 0,
        }
    }

    /// Writes and checksums.
    pub fn put(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.crc.update(bytes);
        self.written += bytes.len() as u64;
        self.inner.write_all(bytes)
    }

    /// Writes one array as a bincode Vec (u64 length + LE elements).
    pub fn put_array<T: Pod>(&mut self, data: &[T]) -> std::io::Result<()> {
        self.put(&(data.len() as u64).to_le_bytes())?;
        // The machine is little-endian (checked at compile time in `read`), so the
        // in-memory bytes are the wire bytes.
        self.put(bytemuck::cast_slice(data))
    }
}

/// Read granularity of large arrays (fits in L2 with the checksum pass).
const CHUNK: usize = 1 << 20;

/// A reader that checksums what passes through and knows how much is left.
pub struct CrcReader<R: Read> {
    inner: R,
    /// Running checksum.
    pub crc: crc32fast::Hasher,
    /// Bytes left before the trailer.
    pub remaining: u64,
}

impl<R: Read> CrcReader<R> {
    /// Wraps `inner` with `remaining` checksummed bytes ahead.
    pub fn new(inner: R, remaining: u64) -> Self {
        CrcReader {
            inner,
            crc: crc32fast::Hasher::new(),
            remaining,
        }
    }

    /// The inner reader (for the unchecksummed trailer).
    pub fn into_inner(self) -> R {
        self.inner
    }

    /// Reads exactly `buf.len()` bytes; `Err(None)` if fewer remain.
    pub fn take(&mut self, buf: &mut [u8]) -> Result<(), Option<std::io::Error>> {
        if (buf.len() as u64) > self.remaining {
            return Err(None);
        }
        // Chunked, so the checksum runs over bytes still in cache.
        for chunk in buf.chunks_mut(CHUNK) {
            self.inner.read_exact(chunk).map_err(Some)?;
            self.crc.update(chunk);
        }
        self.remaining -= buf.len() as u64;
        Ok(())
    }

    /// Reads one bincode Vec of `T`, checking the claimed length against `expected`
    /// and against the bytes left before allocating.
    pub fn take_array<T: Pod>(&mut self, expected: u64) -> Result<Vec<T>, String> {
        let n = self.take_length()?;
        if n != expected {
            return Err(format!(
                "array claims {n} elements where the header says {expected}"
            ));
        }
        self.take_elements(n)
    }

    /// An array of `expected` elements, or an empty one (`None`).
    pub fn take_optional_array<T: Pod>(&mut self, expected: u64) -> Result<Option<Vec<T>>, String> {
        match self.take_length()? {
            0 => Ok(None),
            n if n == expected => self.take_elements(n).map(Some),
            n => Err(format!(
                "array claims {n} elements where the header says 0 or {expected}"
            )),
        }
    }

    /// The u64 length prefix of an array.
    fn take_length(&mut self) -> Result<u64, String> {
        let mut len = [0u8; 8];
        self.take(&mut len).map_err(describe)?;
        Ok(u64::from_le_bytes(len))
    }

    /// `n` elements of an array whose length prefix has been read.
    fn take_elements<T: Pod>(&mut self, n: u64) -> Result<Vec<T>, String> {
        let bytes = n
            .checked_mul(std::mem::size_of::<T>() as u64)
            .filter(|&b| b <= self.remaining)
            .ok_or_else(|| {
                format!(
                    "array of {n} elements needs more bytes than the {} left in the file",
                    self.remaining
                )
            })?;
        let len = bytes as usize / std::mem::size_of::<T>().max(1);
        let mut v: Vec<T> = Vec::new();
        v.try_reserve_exact(len).map_err(|_| {
            format!("cannot allocate {bytes} bytes for an array of {n} elements (out of memory)")
        })?;
        v.resize(len, T::zeroed());
        self.take(bytemuck::cast_slice_mut(&mut v))
            .map_err(describe)?;
        Ok(v)
    }
}

fn describe(e: Option<std::io::Error>) -> String {
    match e {
        None => "truncated: the file ends inside the payload".into(),
        Some(e) => format!("read failed: {e}"),
    }
}
