//! A minimal ZIP archive of stored (uncompressed) members: what `numpy.savez` writes
//! and Python's `zipfile` (hence `numpy.load`) reads.
//!
//! Writing streams every member once: the local header is written with a zero CRC,
//! the body follows while its CRC-32 is computed, then the CRC is patched in place.
//! ZIP64 records are used only where a 32-bit field would overflow (a member of
//! 4 GiB or more, an offset past 4 GiB, more than 65 534 members), so ordinary
//! archives are plain ZIP 2.0 files. Timestamps are fixed at 1980-01-01 00:00 so the
//! same content always gives the same bytes.
//!
//! Reading accepts stored members only (`numpy.savez_compressed` output is refused
//! with a reason), ZIP64 or not, checks every offset and size against the file size
//! before allocating, refuses members that together claim more bytes than the file
//! holds, and verifies each CRC-32.

use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

const LOCAL_SIG: u32 = 0x0403_4b50;
const CENTRAL_SIG: u32 = 0x0201_4b50;
const EOCD_SIG: u32 = 0x0605_4b50;
const EOCD64_SIG: u32 = 0x0606_4b50;
const LOCATOR64_SIG: u32 = 0x0706_4b50;
const ZIP64_EXTRA: u16 = 0x0001;
const MAX32: u64 = 0xFFFF_FFFF;
const MAX16: u64 = 0xFFFF;
/// DOS date 1980-01-01 (day 1, month 1, year 0 since 1980); time 00:00:00.
const DOS_DATE: u16 = (1 << 5) | 1;
const DOS_TIME: u16 = 0;
/// "Version made by": Unix (3) host, spec 2.0 or 4.5.
const HOST_UNIX: u16 = 3 << 8;
/// Regular file, rw-r--r--.
const EXTERNAL_ATTR: u32 = 0o100644 << 16;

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
    /// Everywhere (tests the ZIP64 path on small archives).
    #[cfg_attr(not(test), allow(dead_code))]
    Always,
}

/// A writer that counts bytes and computes their CRC-32.
struct Tee<'w> {
    inner: &'w mut dyn Write,
    crc: crc32fast::Hasher,
    count: u64,
}

impl Write for Tee<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.crc.update(&buf[..n]);
        self.count += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

fn put16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put64(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// What was written for one member, for its central directory entry.
struct Written {
    name: String,
    crc: u32,
    len: u64,
    offset: u64,
}

/// Writes `members` as a stored ZIP archive at `path`, atomically.
pub(crate) fn write_zip(path: &Path, members: Vec<Member<'_>>, zip64: Zip64) -> Result<()> {
    let always = zip64 == Zip64::Always;
    write_atomic_with(path, |w| {
        let mut offset = 0u64;
        let mut written = Vec::with_capacity(members.len());
        for m in members {
            let big = always || m.len >= MAX32;
            let mut local = Vec::with_capacity(30 + m.name.len() + 20);
            put32(&mut local, LOCAL_SIG);
            put16(&mut local, if big { 45 } else { 20 });
            put16(&mut local, 0); // flags
            put16(&mut local, 0); // stored
            put16(&mut local, DOS_TIME);
            put16(&mut local, DOS_DATE);
            put32(&mut local, 0); // CRC-32, patched below
            let size32 = if big { MAX32 as u32 } else { m.len as u32 };
            put32(&mut local, size32);
            put32(&mut local, size32);
            put16(&mut local, m.name.len() as u16);
            put16(&mut local, if big { 20 } else { 0 });
            local.extend_from_slice(m.name.as_bytes());
            if big {
                put16(&mut local, ZIP64_EXTRA);
                put16(&mut local, 16);
                put64(&mut local, m.len);
                put64(&mut local, m.len);
            }
            w.write_all(&local)?;
            let mut tee = Tee {
                inner: &mut *w,
                crc: crc32fast::Hasher::new(),
                count: 0,
            };
            (m.body)(&mut tee)?;
            let (crc, count) = (tee.crc.finalize(), tee.count);
            if count != m.len {
                return Err(std::io::Error::other(format!(
                    "internal error: member {} wrote {count} bytes, {} declared",
                    m.name, m.len
                )));
            }
            let end = offset + local.len() as u64 + m.len;
            w.seek(SeekFrom::Start(offset + 14))?;
            w.write_all(&crc.to_le_bytes())?;
            w.seek(SeekFrom::Start(end))?;
            written.push(Written {
                name: m.name,
                crc,
                len: m.len,
                offset,
            });
            offset = end;
        }

        let cd_start = offset;
        let mut cd = Vec::new();
        for e in &written {
            let big_size = always || e.len >= MAX32;
            let big_offset = always || e.offset >= MAX32;
            let mut extra = Vec::new();
            if big_size {
                put64(&mut extra, e.len);
                put64(&mut extra, e.len);
            }
            if big_offset {
                put64(&mut extra, e.offset);
            }
            let version = if extra.is_empty() { 20 } else { 45 };
            put32(&mut cd, CENTRAL_SIG);
            put16(&mut cd, HOST_UNIX | version);
            put16(&mut cd, version);
            put16(&mut cd, 0); // flags
            put16(&mut cd, 0); // stored
            put16(&mut cd, DOS_TIME);
            put16(&mut cd, DOS_DATE);
            put32(&mut cd, e.crc);
            let size32 = if big_size { MAX32 as u32 } else { e.len as u32 };
            put32(&mut cd, size32);
            put32(&mut cd, size32);
            put16(&mut cd, e.name.len() as u16);
            put16(
                &mut cd,
                if extra.is_empty() {
                    0
                } else {
                    extra.len() as u16 + 4
                },
            );
            put16(&mut cd, 0); // comment length
            put16(&mut cd, 0); // disk number
            put16(&mut cd, 0); // internal attributes
            put32(&mut cd, EXTERNAL_ATTR);
            put32(
                &mut cd,
                if big_offset {
                    MAX32 as u32
                } else {
                    e.offset as u32
                },
            );
            cd.extend_from_slice(e.name.as_bytes());
            if !extra.is_empty() {
                put16(&mut cd, ZIP64_EXTRA);
                put16(&mut cd, extra.len() as u16);
                cd.extend_from_slice(&extra);
            }
        }
        let cd_size = cd.len() as u64;
        let n = written.len() as u64;
        let big_dir = always || n >= MAX16 || cd_size >= MAX32 || cd_start >= MAX32;
        if big_dir {
            let eocd64_offset = cd_start + cd_size;
            put32(&mut cd, EOCD64_SIG);
            put64(&mut cd, 44); // size of the rest of this record
            put16(&mut cd, HOST_UNIX | 45);
            put16(&mut cd, 45);
            put32(&mut cd, 0); // this disk
            put32(&mut cd, 0); // disk of the central directory
            put64(&mut cd, n);
            put64(&mut cd, n);
            put64(&mut cd, cd_size);
            put64(&mut cd, cd_start);
            put32(&mut cd, LOCATOR64_SIG);
            put32(&mut cd, 0); // disk of the ZIP64 end record
            put64(&mut cd, eocd64_offset);
            put32(&mut cd, 1); // number of disks
        }
        put32(&mut cd, EOCD_SIG);
        put16(&mut cd, 0);
        put16(&mut cd, 0);
        let n16 = if big_dir { MAX16 as u16 } else { n as u16 };
        put16(&mut cd, n16);
        put16(&mut cd, n16);
        put32(
            &mut cd,
            if big_dir {
                MAX32 as u32
            } else {
                cd_size as u32
            },
        );
        put32(
            &mut cd,
            if big_dir {
                MAX32 as u32
            } else {
                cd_start as u32
            },
        );
        put16(&mut cd, 0); // comment length
        w.write_all(&cd)
    })
}

// ---------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------

fn le16(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn le32(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}

fn le64(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// Random access to a file whose every read is first checked against its size.
struct Source<'p> {
    path: &'p Path,
    file: std::fs::File,
    len: u64,
}

impl Source<'_> {
    fn bad(&self, reason: impl Into<String>) -> Error {
        Error::bad_file(self.path, reason)
    }

    /// Reads `len` bytes at `offset`, or explains that the file is too short.
    fn read_at(&mut self, offset: u64, len: u64, what: &str) -> Result<Vec<u8>> {
        match offset.checked_add(len) {
            Some(end) if end <= self.len => {}
            _ => {
                return Err(self.bad(format!(
                    "truncated archive: {what} needs {len} bytes at offset {offset}, the file \
                     has {} bytes",
                    self.len
                )))
            }
        }
        let mut buf =
            crate::memory::try_vec(len as usize, 0u8, self.path.to_string_lossy().as_ref())?;
        self.file
            .seek(SeekFrom::Start(offset))
            .and_then(|_| self.file.read_exact(&mut buf))
            .map_err(|e| Error::io(self.path, e))?;
        Ok(buf)
    }
}

/// Values of a ZIP64 extended-information extra field, for the 32-bit fields that
/// hold the 0xFFFFFFFF marker, in the order of the specification.
fn zip64_values(
    extra: &[u8],
    wanted: &mut [&mut u64],
    member: &str,
) -> std::result::Result<(), String> {
    let mut at = 0;
    while at + 4 <= extra.len() {
        let (id, size) = (le16(extra, at), le16(extra, at + 2) as usize);
        let body = extra
            .get(at + 4..at + 4 + size)
            .ok_or_else(|| format!("member '{member}': extra field runs past its header"))?;
        if id == ZIP64_EXTRA {
            let mut pos = 0;
            for slot in wanted.iter_mut().filter(|s| ***s == MAX32) {
                if pos + 8 > body.len() {
                    return Err(format!("member '{member}': ZIP64 extra field too short"));
                }
                **slot = le64(body, pos);
                pos += 8;
            }
            return Ok(());
        }
        at += 4 + size;
    }
    if wanted.iter().any(|s| **s == MAX32) {
        return Err(format!(
            "member '{member}': sizes marked as ZIP64 but no ZIP64 extra field"
        ));
    }
    Ok(())
}

/// Reads every member of a ZIP archive of stored members: `(name, bytes)` in
/// central-directory order.
pub(crate) fn read_zip(path: &Path) -> Result<Vec<(String, Vec<u8>)>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut src = Source { path, file, len };
    if len == 0 {
        return Err(src.bad("empty file (expected a ZIP/.npz archive)"));
    }
    if len < 22 {
        return Err(src.bad(format!(
            "{len} bytes is too short for a ZIP/.npz archive (no end-of-central-directory record)"
        )));
    }

    // End of central directory: the last 22 bytes, or earlier if there is a comment.
    let tail_len = len.min(22 + 0xFFFF);
    let tail_start = len - tail_len;
    let tail = src.read_at(tail_start, tail_len, "the end of the archive")?;
    let eocd_at = (0..=tail.len() - 22)
        .rev()
        .find(|&i| {
            le32(&tail, i) == EOCD_SIG && i + 22 + le16(&tail, i + 20) as usize == tail.len()
        })
        .ok_or_else(|| {
            let head = src.read_at(0, 4, "the signature").ok();
            if head.as_deref().map(|h| le32(h, 0)) == Some(LOCAL_SIG) {
                src.bad("truncated ZIP archive: no end-of-central-directory record")
            } else {
                src.bad("not a ZIP/.npz archive (no end-of-central-directory record)")
            }
        })?;
    let eocd = &tail[eocd_at..eocd_at + 22];
    let eocd_pos = tail_start + eocd_at as u64;
    if le16(eocd, 4) != 0 || le16(eocd, 6) != 0 {
        return Err(src.bad("multi-disk ZIP archives are not supported"));
    }
    let mut count = le16(eocd, 10) as u64;
    let mut cd_size = le32(eocd, 12) as u64;
    let mut cd_offset = le32(eocd, 16) as u64;
    let mut dir_end = eocd_pos;

    // ZIP64 end of central directory, found through its locator.
    let has_locator = eocd_pos >= 20 && {
        let loc = src.read_at(eocd_pos - 20, 20, "the ZIP64 locator")?;
        le32(&loc, 0) == LOCATOR64_SIG
    };
    if has_locator {
        let loc = src.read_at(eocd_pos - 20, 20, "the ZIP64 locator")?;
        let at = le64(&loc, 8);
        if at > eocd_pos - 20 {
            return Err(src.bad("ZIP64 locator points past itself"));
        }
        let rec = src.read_at(at, 56, "the ZIP64 end-of-central-directory record")?;
        if le32(&rec, 0) != EOCD64_SIG {
            return Err(src.bad("ZIP64 locator does not point at a ZIP64 end record"));
        }
        count = le64(&rec, 32);
        cd_size = le64(&rec, 40);
        cd_offset = le64(&rec, 48);
        dir_end = at;
    } else if count == MAX16 || cd_size == MAX32 || cd_offset == MAX32 {
        return Err(src.bad("ZIP64 archive without a ZIP64 end-of-central-directory locator"));
    }
    match cd_offset.checked_add(cd_size) {
        Some(end) if end <= dir_end => {}
        _ => {
            return Err(src.bad(format!(
                "central directory ({cd_size} bytes at offset {cd_offset}) does not fit before \
                 its end record at {dir_end}"
            )))
        }
    }
    if count.checked_mul(46).is_none_or(|b| b > cd_size) {
        return Err(src.bad(format!(
            "central directory claims {count} members but has only {cd_size} bytes"
        )));
    }
    let cd = src.read_at(cd_offset, cd_size, "the central directory")?;

    struct Entry {
        name: String,
        crc: u32,
        size: u64,
        offset: u64,
    }
    let mut entries = Vec::with_capacity(count as usize);
    let mut at = 0usize;
    let mut claimed = 0u64;
    for k in 0..count {
        let fixed = cd
            .get(at..at + 46)
            .filter(|h| le32(h, 0) == CENTRAL_SIG)
            .ok_or_else(|| src.bad(format!("central directory entry {k} is malformed")))?;
        let (flags, method, crc) = (le16(fixed, 8), le16(fixed, 10), le32(fixed, 16));
        let mut csize = le32(fixed, 20) as u64;
        let mut usize_ = le32(fixed, 24) as u64;
        let (nlen, elen, clen) = (
            le16(fixed, 28) as usize,
            le16(fixed, 30) as usize,
            le16(fixed, 32) as usize,
        );
        let mut offset = le32(fixed, 42) as u64;
        let var = cd
            .get(at + 46..at + 46 + nlen + elen + clen)
            .ok_or_else(|| src.bad(format!("central directory entry {k} runs past its end")))?;
        let name = String::from_utf8_lossy(&var[..nlen]).into_owned();
        let extra = &var[nlen..nlen + elen];
        // Order of the ZIP64 fields: uncompressed size, compressed size, offset.
        zip64_values(extra, &mut [&mut usize_, &mut csize, &mut offset], &name)
            .map_err(|r| src.bad(r))?;
        if flags & 1 != 0 {
            return Err(src.bad(format!("member '{name}' is encrypted")));
        }
        if method != 0 {
            let kind = if method == 8 { " (deflate)" } else { "" };
            return Err(src.bad(format!(
                "member '{name}' is compressed with method {method}{kind}; only stored \
                 (uncompressed) members are supported (write with numpy.savez, not \
                 numpy.savez_compressed)"
            )));
        }
        if csize != usize_ {
            return Err(src.bad(format!(
                "member '{name}' is stored but its compressed size {csize} differs from its \
                 size {usize_}"
            )));
        }
        claimed = claimed.saturating_add(usize_);
        if claimed > len {
            return Err(src.bad(format!(
                "members claim more bytes than the whole file ({len} bytes)"
            )));
        }
        entries.push(Entry {
            name,
            crc,
            size: usize_,
            offset,
        });
        at += 46 + nlen + elen + clen;
    }

    let mut out = Vec::with_capacity(entries.len());
    for e in entries {
        let what = format!("the local header of member '{}'", e.name);
        let local = src.read_at(e.offset, 30, &what)?;
        if le32(&local, 0) != LOCAL_SIG {
            return Err(src.bad(format!(
                "member '{}': no local header at offset {}",
                e.name, e.offset
            )));
        }
        let (nlen, elen) = (le16(&local, 26) as u64, le16(&local, 28) as u64);
        let name = src.read_at(e.offset + 30, nlen, &what)?;
        if name != e.name.as_bytes() && String::from_utf8_lossy(&name) != e.name {
            return Err(src.bad(format!(
                "member '{}': its local header names '{}'",
                e.name,
                String::from_utf8_lossy(&name)
            )));
        }
        let start = e.offset + 30 + nlen + elen;
        let data = src.read_at(start, e.size, &format!("member '{}'", e.name))?;
        let crc = crc32fast::hash(&data);
        if crc != e.crc {
            return Err(src.bad(format!(
                "member '{}': CRC-32 mismatch (recorded {:08x}, computed {crc:08x}); the \
                 file is corrupt",
                e.name, e.crc
            )));
        }
        out.push((e.name, data));
    }
    Ok(out)
}
