//! CSV tables through the `csv` crate: the writers of every CSV file sph-op produces
//! and the record reader, with one-line errors naming the file and the line, that its
//! CSV readers share.
//!
//! Quoting follows RFC 4180 (<https://www.rfc-editor.org/rfc/rfc4180>): a field holding
//! a comma, a double quote or a line break is enclosed in double quotes, its quotes
//! doubled; records end in `\n`.
//!
//! Numbers are formatted by the caller (`{}`, `{:e}`, `{:.6}`, …) and handed over as
//! text, so a file's numbers are the strings its format has always had, not the
//! crate's serde float format (ryu writes `1.0` and `1e-7` where `{}` writes `1` and
//! `0.0000001`).

use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use std::io::{Read, Write};
use std::path::Path;

/// A CSV writer over `w`: `\n` record ends, fields quoted where needed, every record
/// with as many fields as the first (a record of another length is an error).
pub fn csv_writer<W: Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new().from_writer(w)
}

/// Writes `header`, then `rows`, to `w`.
fn write_table<W, I, R, F>(w: W, header: &[&str], rows: I) -> csv::Result<W>
where
    W: Write,
    I: IntoIterator<Item = R>,
    R: IntoIterator<Item = F>,
    F: AsRef<[u8]>,
{
    let mut out = csv_writer(w);
    out.write_record(header)?;
    for row in rows {
        out.write_record(row)?;
    }
    out.into_inner().map_err(|e| e.into_error().into())
}

/// The CSV text of `header` and `rows` (each row a sequence of already formatted
/// fields).
///
/// # Panics
/// If a row has not as many fields as `header`.
pub fn csv_text<I, R, F>(header: &[&str], rows: I) -> String
where
    I: IntoIterator<Item = R>,
    R: IntoIterator<Item = F>,
    F: AsRef<[u8]>,
{
    let bytes = write_table(Vec::new(), header, rows)
        .unwrap_or_else(|e| panic!("CSV table with header {header:?}: {e}"));
    String::from_utf8(bytes).unwrap_or_else(|e| panic!("CSV fields are not UTF-8: {e}"))
}

/// Writes `header` and `rows` (already formatted fields) to `path` as CSV, atomically.
/// Errors name the file; a row with another number of fields than `header` is one.
pub fn write_csv_atomic<I, R, F>(path: &Path, header: &[&str], rows: I) -> Result<()>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator<Item = F>,
    F: AsRef<[u8]>,
{
    write_atomic_with(path, |w| {
        write_table(w, header, rows).map(drop).map_err(|e| {
            let text = e.to_string();
            match e.into_kind() {
                csv::ErrorKind::Io(io) => io,
                _ => std::io::Error::other(text),
            }
        })
    })
}

/// The settings of [`csv_reader`] and [`CsvLines`], to add to (e.g. comment lines).
pub fn csv_reader_builder() -> csv::ReaderBuilder {
    let mut builder = csv::ReaderBuilder::new();
    builder
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All);
    builder
}

/// A CSV reader over `r` for tables whose header, if any, the caller checks: no
/// header row taken out, records of any length, fields trimmed of spaces. Blank lines
/// are skipped.
pub fn csv_reader<R: Read>(r: R) -> csv::Reader<R> {
    csv_reader_builder().from_reader(r)
}

/// The error [`LineTracker`] raises: line `line` is longer than its limit.
#[derive(Debug)]
struct LineTooLong {
    line: u64,
}

impl std::fmt::Display for LineTooLong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {} is too long", self.line)
    }
}

impl std::error::Error for LineTooLong {}

/// A reader that notes where its lines end, so that a record's byte offset gives its
/// line (the `csv` crate's own line count does not count blank lines), and that fails
/// once a line (with its `\n`) is longer than `max_line` bytes.
struct LineTracker<R> {
    inner: R,
    /// Bytes read so far.
    offset: u64,
    /// Offsets of the `\n` read but not yet passed by [`Self::line_of`].
    ends: std::collections::VecDeque<u64>,
    /// Line breaks already passed.
    passed: u64,
    /// Line breaks read.
    breaks: u64,
    /// Bytes of the current line so far.
    in_line: usize,
    max_line: usize,
}

impl<R: Read> Read for LineTracker<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for (k, &b) in buf[..n].iter().enumerate() {
            self.in_line += 1;
            if self.in_line > self.max_line {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    LineTooLong {
                        line: self.breaks + 1,
                    },
                ));
            }
            if b == b'\n' {
                self.ends.push_back(self.offset + k as u64);
                self.breaks += 1;
                self.in_line = 0;
            }
        }
        self.offset += n as u64;
        Ok(n)
    }
}

impl<R> LineTracker<R> {
    /// The 1-based line holding byte `byte` (a line's `\n` ends it, so it counts as
    /// being on it); calls must not go backwards.
    fn line_of(&mut self, byte: u64) -> u64 {
        while self.ends.front().is_some_and(|&end| end < byte) {
            self.ends.pop_front();
            self.passed += 1;
        }
        self.passed + 1
    }
}

/// The records of the CSV file `path` read from `r`, each with the line it starts
/// on; errors name the file, the line and the reason. A line longer than
/// `max_line` bytes is an error, so the memory a record takes is bounded (with
/// quoting off, as a record is then one line).
pub struct CsvLines<R: Read> {
    reader: csv::Reader<LineTracker<R>>,
    path: std::path::PathBuf,
    record: csv::StringRecord,
    max_line: usize,
}

impl<R: Read> CsvLines<R> {
    /// Reads `r` (the content of `path`) with the settings of `builder`.
    pub fn new(path: &Path, r: R, builder: &csv::ReaderBuilder, max_line: usize) -> Self {
        let tracker = LineTracker {
            inner: r,
            offset: 0,
            ends: std::collections::VecDeque::new(),
            passed: 0,
            breaks: 0,
            in_line: 0,
            max_line,
        };
        CsvLines {
            reader: builder.from_reader(tracker),
            path: path.to_path_buf(),
            record: csv::StringRecord::new(),
            max_line,
        }
    }

    /// The next record and its line, or `None` at the end.
    pub fn next_record(&mut self) -> Result<Option<(u64, &csv::StringRecord)>> {
        match self.reader.read_record(&mut self.record) {
            Ok(true) => {
                let line = self.line();
                Ok(Some((line, &self.record)))
            }
            Ok(false) => Ok(None),
            Err(e) => Err(self.error(e)),
        }
    }

    /// The line of the record just read: the line of its last byte before its line
    /// break. (A record's own start offset is the end of the record before it, ahead of
    /// any blank or comment lines between them.)
    fn line(&mut self) -> u64 {
        let end = self.reader.position().byte();
        self.reader.get_mut().line_of(end.saturating_sub(1))
    }

    /// The error `e` of the reader as an [`Error`] naming the file and the line.
    fn error(&mut self, e: csv::Error) -> Error {
        let line = self.line();
        let text = e.to_string();
        let at = |reason: String| Error::bad_file(&self.path, format!("line {line}: {reason}"));
        match e.into_kind() {
            csv::ErrorKind::Io(io) => {
                match io.get_ref().and_then(|e| e.downcast_ref::<LineTooLong>()) {
                    Some(long) => Error::bad_file(
                        &self.path,
                        format!("line {}: longer than {} bytes", long.line, self.max_line),
                    ),
                    None => Error::io(&self.path, io),
                }
            }
            csv::ErrorKind::Utf8 { err, .. } => {
                at(format!("column {} is not UTF-8 text", err.field() + 1))
            }
            _ => at(text),
        }
    }
}

/// `row` (at line `line` of the CSV file `path`) deserialized by serde with the field
/// names of `header`; errors name the file, the line and the column.
pub fn deserialize_record<T: serde::de::DeserializeOwned>(
    path: &Path,
    line: u64,
    row: &csv::StringRecord,
    header: &csv::StringRecord,
) -> Result<T> {
    row.deserialize(Some(header)).map_err(|e| {
        let text = e.to_string();
        let reason = match e.into_kind() {
            csv::ErrorKind::Deserialize { err, .. } => match err.field() {
                Some(f) => format!(
                    "column {} ({}): {}",
                    f + 1,
                    header.get(f as usize).unwrap_or("?"),
                    err.kind()
                ),
                None => err.kind().to_string(),
            },
            _ => text,
        };
        Error::bad_file(path, format!("line {line}: {reason}"))
    })
}

/// `e`, raised while writing the CSV file `path`, as an [`Error`] naming the file.
pub fn csv_write_error(path: &Path, e: csv::Error) -> Error {
    let text = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io(path, io),
        _ => Error::bad_file(path, text),
    }
}
