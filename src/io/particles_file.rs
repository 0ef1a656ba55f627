//! Particle files: positions and volumes of one particle set, as CSV text or `.npy`.
//!
//! See [`read_particles`] for the formats and the checks.

use crate::error::{Error, Result};
use crate::io::csv_table::{csv_reader_builder, write_csv_atomic, CsvLines};
use crate::io::npy::read_npy_f64;
use crate::particles::ParticleSet;
use std::io::Read;
use std::path::Path;

const AXES: [&str; 3] = ["x", "y", "z"];

/// Reads a particle set of dimension `dim` (1 to 3) from a CSV or `.npy` file.
///
/// `default_volume` is the volume of every particle when the file has no volume
/// column; a volume column in the file takes precedence. A `dim` outside 1..=3 or a
/// `default_volume` that is not positive and finite is an
/// [`Error::InvalidArgument`].
///
/// # CSV
/// One particle per line: `dim` coordinates, then optionally the volume. Fields are
/// separated by commas (or, on lines without a comma, by whitespace). Everything from
/// a `#` to the end of the line is a comment; blank lines are skipped. The first
/// non-comment line may be a header of column names (a line where no field is a
/// number); it must have as many fields as the data lines. Every data line has the
/// same number of fields, `dim` or `dim + 1`.
///
/// # `.npy`
/// A `<f8` (or `<f4`) array of shape `N × dim` or `N × (dim + 1)` (volume last), or of
/// shape `(N,)` when `dim` is 1. A file is read as `.npy` when its name ends in `.npy`
/// or its content starts with the `.npy` magic.
///
/// # Validation
/// At least one particle; coordinates finite; volumes finite and positive. Without a
/// volume column every particle gets `default_volume`, and without that the file is
/// refused. Errors name the file and the line (CSV) or row (`.npy`).
pub fn read_particles(path: &Path, dim: usize, default_volume: Option<f64>) -> Result<ParticleSet> {
    if !(1..=3).contains(&dim) {
        return Err(Error::arg("dim", format!("{dim} is not 1, 2 or 3")));
    }
    if let Some(v) = default_volume {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::arg(
                "default_volume",
                format!("{v} is not a positive finite volume"),
            ));
        }
    }
    if is_npy(path)? {
        read_npy_particles(path, dim, default_volume)
    } else {
        read_csv_particles(path, dim, default_volume)
    }
}

fn is_npy(path: &Path) -> Result<bool> {
    let by_name = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    if by_name {
        return Ok(true);
    }
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut magic = Vec::with_capacity(6);
    file.take(6)
        .read_to_end(&mut magic)
        .map_err(|e| Error::io(path, e))?;
    Ok(magic == b"\x93NUMPY")
}

/// Accumulates validated particles.
struct Builder {
    dim: usize,
    coords: Vec<Vec<f64>>,
    volumes: Vec<f64>,
}

impl Builder {
    fn new(dim: usize) -> Self {
        Builder {
            dim,
            coords: vec![Vec::new(); dim],
            volumes: Vec::new(),
        }
    }

    /// Adds one particle; `row` holds `dim` coordinates and maybe a volume. `at`
    /// names the place for errors ("line 3", "row 2").
    fn push(
        &mut self,
        row: &[f64],
        default_volume: Option<f64>,
        at: &str,
    ) -> std::result::Result<(), String> {
        for (a, &x) in row[..self.dim].iter().enumerate() {
            if !x.is_finite() {
                return Err(format!("{at}: coordinate {} = {x} is not finite", AXES[a]));
            }
        }
        let volume = match row.get(self.dim) {
            Some(&v) => {
                if !(v.is_finite() && v > 0.0) {
                    return Err(format!("{at}: volume {v} is not positive and finite"));
                }
                v
            }
            None => default_volume.ok_or_else(|| {
                format!(
                    "{at}: {} column(s) hold only the coordinates; a volume column (column {}) \
                     is needed, or give a default volume",
                    self.dim,
                    self.dim + 1
                )
            })?,
        };
        // Fallible growth: the count comes from the file.
        let full = || format!("{at}: out of memory for the particles read so far");
        for (a, c) in self.coords.iter_mut().enumerate() {
            c.try_reserve(1).map_err(|_| full())?;
            c.push(row[a]);
        }
        self.volumes.try_reserve(1).map_err(|_| full())?;
        self.volumes.push(volume);
        Ok(())
    }

    fn finish(self, path: &Path) -> Result<ParticleSet> {
        if self.volumes.is_empty() {
            return Err(Error::bad_file(path, "no particles (the file has no data)"));
        }
        Ok(ParticleSet::new(self.coords, self.volumes))
    }
}

fn columns_text(dim: usize) -> String {
    format!(
        "{dim} (coordinates) or {} (coordinates and volume)",
        dim + 1
    )
}

/// Longest accepted line of a particle CSV file.
pub const MAX_LINE_BYTES: usize = 4096;

/// Most particles accepted from one file (the scene's particle limit).
pub const MAX_FILE_PARTICLES: usize = 50_000_000;

/// The fields of a particle CSV record before its comment (`#` to the end of the
/// line), trimmed; a record of one field (a line without a comma) split at
/// whitespace.
fn particle_fields(record: &csv::StringRecord) -> Vec<&str> {
    let mut fields = Vec::with_capacity(record.len());
    for field in record {
        match field.split_once('#') {
            Some((before, _)) => {
                fields.push(before.trim());
                break;
            }
            None => fields.push(field),
        }
    }
    match fields[..] {
        [one] => one.split_whitespace().collect(),
        _ => fields,
    }
}

fn read_csv_particles(path: &Path, dim: usize, default_volume: Option<f64>) -> Result<ParticleSet> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    // No quoting: a record is a line, so the line limit bounds every record (a file
    // without line breaks, `/dev/zero`, is an error rather than an ever-growing
    // record).
    let mut builder = csv_reader_builder();
    builder.quoting(false);
    let mut lines = CsvLines::new(path, file, &builder, MAX_LINE_BYTES);
    let bad = |line: u64, reason: String| Error::bad_file(path, format!("line {line}: {reason}"));
    let mut out = Builder::new(dim);
    let mut columns: Option<(usize, u64)> = None;
    let mut seen_content = false;
    let mut row = Vec::with_capacity(dim + 1);
    while let Some((number, record)) = lines.next_record()? {
        if out.volumes.len() >= MAX_FILE_PARTICLES {
            return Err(bad(
                number,
                format!("more than {MAX_FILE_PARTICLES} particles (the scene limit)"),
            ));
        }
        let fields = particle_fields(record);
        if fields.is_empty() {
            continue;
        }
        let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
        let first = !seen_content;
        seen_content = true;
        if first && numbers.iter().all(Option::is_none) {
            // Header of column names.
            if fields.len() != dim && fields.len() != dim + 1 {
                return Err(bad(
                    number,
                    format!(
                        "the header has {} columns, expected {}",
                        fields.len(),
                        columns_text(dim)
                    ),
                ));
            }
            columns = Some((fields.len(), number));
            continue;
        }
        match columns {
            None if fields.len() != dim && fields.len() != dim + 1 => {
                return Err(bad(
                    number,
                    format!(
                        "{} columns, expected {} for dimension {dim}",
                        fields.len(),
                        columns_text(dim)
                    ),
                ))
            }
            None => columns = Some((fields.len(), number)),
            Some((c, first)) if c != fields.len() => {
                return Err(bad(
                    number,
                    format!("{} columns, but line {first} has {c}", fields.len()),
                ))
            }
            Some(_) => {}
        }
        row.clear();
        for (k, (f, v)) in fields.iter().zip(&numbers).enumerate() {
            match v {
                Some(v) => row.push(*v),
                None if f.is_empty() => {
                    return Err(bad(number, format!("column {} is empty", k + 1)))
                }
                None => {
                    return Err(bad(
                        number,
                        format!("column {}: '{f}' is not a number", k + 1),
                    ))
                }
            }
        }
        out.push(&row, default_volume, &format!("line {number}"))
            .map_err(|r| Error::bad_file(path, r))?;
    }
    out.finish(path)
}

fn read_npy_particles(path: &Path, dim: usize, default_volume: Option<f64>) -> Result<ParticleSet> {
    let (shape, data) = read_npy_f64(path)?;
    let (n, c) = match shape[..] {
        [n] if dim == 1 => (n, 1),
        [n, c] if c == dim || c == dim + 1 => (n, c),
        _ => {
            let expected = if dim == 1 {
                "(N,), (N, 1) or (N, 2)".to_string()
            } else {
                format!("(N, {dim}) or (N, {})", dim + 1)
            };
            return Err(Error::bad_file(
                path,
                format!(
                    "array shape {shape:?} is not a particle table; expected {expected} \
                     (coordinates, then optionally the volume)"
                ),
            ));
        }
    };
    let mut out = Builder::new(dim);
    for i in 0..n {
        out.push(
            &data[i * c..(i + 1) * c],
            default_volume,
            &format!("row {i}"),
        )
        .map_err(|r| Error::bad_file(path, r))?;
    }
    out.finish(path)
}

/// Writes `set` as CSV: a header `x[,y[,z]],volume`, then one particle per line with
/// every number in shortest round-trip form, so [`read_particles`] gives the same
/// bits back. Atomic.
pub fn write_particles_csv(path: &Path, set: &ParticleSet) -> Result<()> {
    let dim = set.dim();
    let mut header = AXES[..dim].to_vec();
    header.push("volume");
    let rows = (0..set.len()).map(|i| {
        (0..dim)
            .map(move |a| set.axis(a)[i])
            .chain([set.volumes()[i]])
            .map(|x| x.to_string())
    });
    write_csv_atomic(path, &header, rows)
}
