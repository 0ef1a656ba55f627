//! ZIP archives of stored (uncompressed) members, written with the `zip` crate: what
//! `numpy.savez` writes and Python's `zipfile` (hence `numpy.load`) reads.
//!
//! Every member is streamed once (the crate patches the CRC-32 and sizes into the
//! local header afterwards). ZIP64 records are used for members of 4 GiB or more, or
//! everywhere with [`Zip64::Always`] (to test that path on small archives); the crate
//! adds the ZIP64 end records when offsets or the member count need them. Timestamps
//! are fixed at 1980-01-01 00:00 and permissions at rw-r--r--, so the same content
//! always gives the same bytes.

use crate::error::Result;
use crate::io::atomic::write_atomic_with;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One member to write: its name, its exact length in bytes and a function that
/// writes exactly that many bytes.
pub(crate) struct Member<'a> {
    /// Name inside the archive (ASCII).
    pub(crate) name: String,
    /// Exact number of bytes `body` writes.
    pub(crate) len: u64,
    /// Writes the member content.
    #[allow(clippy::type_complexity)]
    pub(crate) body: Box<dyn FnOnce(&mut dyn Write) -> std::io::Result<()> + 'a>,
}

/// When to use ZIP64 records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Zip64 {
    /// Only where a 32-bit field would overflow.
    WhenNeeded,
    /// On every member (tests the ZIP64 path on small archives).
    #[cfg_attr(not(test), allow(dead_code))]
    Always,
}

/// A writer that counts the bytes passed through it.
struct Counted<'w, W: Write> {
    inner: &'w mut W,
    count: u64,
}

impl<W: Write> Write for Counted<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.count += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Writes `members` as a stored ZIP archive at `path`, atomically.
pub(crate) fn write_zip(path: &Path, members: Vec<Member<'_>>, zip64: Zip64) -> Result<()> {
    write_atomic_with(path, |w| {
        let mut zip = ZipWriter::new(w);
        for m in members {
            let options = SimpleFileOptions::default()
                .compression_method(CompressionMethod::Stored)
                .last_modified_time(DateTime::default())
                .unix_permissions(0o644)
                .large_file(zip64 == Zip64::Always || m.len >= u32::MAX as u64);
            zip.start_file(m.name.as_str(), options)
                .map_err(std::io::Error::other)?;
            let mut counted = Counted {
                inner: &mut zip,
                count: 0,
            };
            (m.body)(&mut counted)?;
            if counted.count != m.len {
                return Err(std::io::Error::other(format!(
                    "internal error: member {} wrote {} bytes, {} declared",
                    m.name, counted.count, m.len
                )));
            }
        }
        zip.finish().map_err(std::io::Error::other)?;
        Ok(())
    })
}
