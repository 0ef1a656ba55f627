//! MatrixMarket (`.mtx`) export and import of a [`SparseMatrix`], through sprs's
//! `sprs::io` reader and writer.
//!
//! Written files are `%%MatrixMarket matrix coordinate real general` with 1-based
//! `row col value` lines in row order; values are printed with Rust's shortest
//! round-trip formatting, so reading them back (here, with `scipy.io.mmread`, MATLAB
//! or Julia) gives the same `f64` bits.
//!
//! Reading first checks the whole file in one streaming pass (header, size line, the
//! declared number of entries, every index inside the shape, every value a finite
//! number), so that a malformed file is reported with its line number instead of
//! reaching sprs, whose reader allocates the declared entry count up front and
//! panics on out-of-range indices. Only then does sprs parse it. Non-finite values
//! are refused both ways (an operator with NaN or infinity is a bug to catch, not a
//! number to carry along). `symmetric` and `skew-symmetric` files are accepted and
//! expanded; `array`, `integer`, `complex` and `pattern` files are refused with a
//! reason.

use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use crate::operator::SparseMatrix;
use std::io::BufRead;
use std::path::Path;

/// Writes `m` as a `coordinate real general` MatrixMarket file, atomically.
///
/// A NaN or infinite value is refused with [`Error::NonFinite`] naming the file and
/// the entry (and nothing is written), as [`read_matrix_market`] would refuse it.
pub fn write_matrix_market(path: &Path, m: &SparseMatrix) -> Result<()> {
    if let Some((v, (i, j))) = m.iter().find(|(v, _)| !v.is_finite()) {
        return Err(Error::NonFinite(format!(
            "{}: cannot export entry ({i}, {j}) = {v}: MatrixMarket files here hold finite \
             values only",
            path.display()
        )));
    }
    write_atomic_with(path, |w| sprs::io::write_matrix_market_to_bufwrite(w, m))
}

/// The largest row or column count a [`SparseMatrix`] (`u32` indices) can address.
const MAX_DIM: usize = u32::MAX as usize + 1;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Symmetry {
    General,
    Symmetric,
    SkewSymmetric,
}

/// Checks the header line (already lower-cased and trimmed).
fn check_header(header: &str) -> std::result::Result<Symmetry, String> {
    let tokens: Vec<&str> = header.split_whitespace().collect();
    if tokens.first() != Some(&"%%matrixmarket") {
        return Err(
            "not a MatrixMarket file (the first line must start with %%MatrixMarket)".into(),
        );
    }
    let expected = "expected '%%MatrixMarket matrix coordinate real general'";
    if tokens.len() != 5 {
        return Err(format!("line 1: malformed header ({expected})"));
    }
    if tokens[1] != "matrix" {
        return Err(format!(
            "line 1: object '{}' is not supported ({expected})",
            tokens[1]
        ));
    }
    match tokens[2] {
        "coordinate" => {}
        "array" => {
            return Err(format!(
                "line 1: the dense 'array' format is not supported, only 'coordinate' \
                 ({expected})"
            ))
        }
        f => return Err(format!("line 1: unknown format '{f}' ({expected})")),
    }
    if tokens[3] != "real" {
        return Err(format!(
            "line 1: field '{}' is not supported, only 'real' ({expected})",
            tokens[3]
        ));
    }
    let symmetry = match tokens[4] {
        "general" => Symmetry::General,
        "symmetric" => Symmetry::Symmetric,
        "skew-symmetric" => Symmetry::SkewSymmetric,
        s => {
            return Err(format!(
                "line 1: symmetry '{s}' is not supported (general, symmetric, skew-symmetric)"
            ))
        }
    };
    // sprs matches this exact prefix, with single spaces.
    if !header.starts_with("%%matrixmarket matrix coordinate") {
        return Err(format!(
            "line 1: separate the header words by single spaces ({expected})"
        ));
    }
    Ok(symmetry)
}

/// Lines of a text file, numbered from 1, without their end of line.
struct Lines<'p> {
    path: &'p Path,
    reader: std::io::BufReader<std::fs::File>,
    buf: Vec<u8>,
    number: usize,
    consumed: u64,
}

impl Lines<'_> {
    /// The next line and its number; `None` at the end of the file.
    fn next(&mut self) -> Result<Option<(usize, String)>> {
        self.buf.clear();
        let n = self
            .reader
            .read_until(b'\n', &mut self.buf)
            .map_err(|e| Error::io(self.path, e))?;
        if n == 0 {
            return Ok(None);
        }
        self.number += 1;
        self.consumed += n as u64;
        let text = std::str::from_utf8(&self.buf).map_err(|_| {
            Error::bad_file(self.path, format!("line {}: not UTF-8 text", self.number))
        })?;
        Ok(Some((
            self.number,
            text.trim_end_matches(['\n', '\r']).to_string(),
        )))
    }
}

/// Streams through the file and checks everything sprs's reader assumes.
fn validate(path: &Path) -> Result<()> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let size = file.metadata().map_err(|e| Error::io(path, e))?.len();
    if size == 0 {
        return Err(Error::bad_file(
            path,
            "empty file (expected a MatrixMarket header)",
        ));
    }
    let bad = |line: usize, reason: String| Error::bad_file(path, format!("line {line}: {reason}"));
    let mut lines = Lines {
        path,
        reader: std::io::BufReader::new(file),
        buf: Vec::new(),
        number: 0,
        consumed: 0,
    };
    let Some((_, header)) = lines.next()? else {
        return Err(Error::bad_file(
            path,
            "empty file (expected a MatrixMarket header)",
        ));
    };
    let symmetry = check_header(&header.to_lowercase()).map_err(|r| Error::bad_file(path, r))?;

    // Comments, then the size line.
    let (line, size_line) = loop {
        match lines.next()? {
            None => {
                return Err(Error::bad_file(
                    path,
                    "truncated: no size line 'rows cols entries' after the header",
                ))
            }
            Some((_, l)) if l.starts_with('%') => continue,
            Some(l) => break l,
        }
    };
    let fields: Vec<&str> = size_line.split_whitespace().collect();
    let parsed: Vec<usize> = fields.iter().filter_map(|f| f.parse().ok()).collect();
    let [rows, cols, entries] = parsed[..] else {
        return Err(bad(
            line,
            format!("expected the size line 'rows cols entries', found '{size_line}'"),
        ));
    };
    if fields.len() != 3 {
        return Err(bad(
            line,
            format!("expected the size line 'rows cols entries', found '{size_line}'"),
        ));
    }
    if rows > MAX_DIM || cols > MAX_DIM {
        return Err(bad(
            line,
            format!("{rows} × {cols} does not fit the u32 indices of the operator type"),
        ));
    }
    // Each entry takes at least "1 1 0\n".
    let room = (size - lines.consumed).div_ceil(6);
    if entries as u64 > room {
        return Err(bad(
            line,
            format!(
                "the size line declares {entries} entries but the remaining {} bytes hold at \
                 most {room}",
                size - lines.consumed
            ),
        ));
    }

    let mut found = 0usize;
    while let Some((line, text)) = lines.next()? {
        let mut it = text.split_whitespace();
        let Some(first) = it.next() else {
            continue; // blank line
        };
        if found == entries {
            return Err(bad(
                line,
                format!("more entries than the {entries} declared by the size line"),
            ));
        }
        let row_col = |s: Option<&str>, n: usize, what: &str| -> Result<usize> {
            let s =
                s.ok_or_else(|| bad(line, format!("expected 'row col value', found '{text}'")))?;
            let v: usize = s.parse().map_err(|_| {
                bad(
                    line,
                    format!("{what} index '{s}' is not a positive integer"),
                )
            })?;
            if v == 0 || v > n {
                return Err(bad(line, format!("{what} index {v} is outside 1..={n}")));
            }
            Ok(v)
        };
        let i = row_col(Some(first), rows, "row")?;
        let j = row_col(it.next(), cols, "column")?;
        let value = it
            .next()
            .ok_or_else(|| bad(line, format!("expected 'row col value', found '{text}'")))?;
        let v: f64 = value
            .parse()
            .map_err(|_| bad(line, format!("value '{value}' is not a number")))?;
        if !v.is_finite() {
            return Err(bad(line, format!("value '{value}' is not finite")));
        }
        if it.next().is_some() {
            return Err(bad(
                line,
                format!("expected 'row col value', found '{text}'"),
            ));
        }
        if symmetry == Symmetry::SkewSymmetric && i == j {
            return Err(bad(
                line,
                "a skew-symmetric file cannot store a diagonal entry".into(),
            ));
        }
        if symmetry != Symmetry::General && (i > cols || j > rows) {
            return Err(bad(
                line,
                "the mirrored entry of a symmetric file falls outside the shape".into(),
            ));
        }
        found += 1;
    }
    if found < entries {
        return Err(Error::bad_file(
            path,
            format!("truncated: the size line declares {entries} entries but the file has {found}"),
        ));
    }
    Ok(())
}

/// Reads a MatrixMarket `coordinate real` file into a [`SparseMatrix`] (CSR, sorted
/// columns, duplicate entries summed).
///
/// Errors name the file and, for content errors, the line.
pub fn read_matrix_market(path: &Path) -> Result<SparseMatrix> {
    validate(path)?;
    let triplets: sprs::TriMatI<f64, u32> =
        sprs::io::read_matrix_market(path).map_err(|e| match e {
            sprs::io::IoError::Io(e) => Error::io(path, e),
            other => Error::bad_file(path, other.to_string()),
        })?;
    Ok(triplets.to_csr())
}
