//! A time profile tabulated in a CSV file, linearly interpolated.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Samples (t_k, s_k) read from a CSV file, interpolated linearly:
///
/// ```text
/// s(t) = s_k + (s_{k+1} − s_k)(t − t_k)/(t_{k+1} − t_k)   t_k ≤ t ≤ t_{k+1}
/// s(t) = 0                                               t < t_0, t > t_{n−1} or t < 0
/// s'(t) = (s_{k+1} − s_k)/(t_{k+1} − t_k)                t_k ≤ t < t_{k+1}  (segment slope)
/// ```
///
/// The source is off outside the table and, like every [`TimeProfile`], before t = 0.
/// At a sample the derivative is the slope of the segment on the right.
///
/// # File format
/// One sample per line, `t, value[, more columns]`, comma separated; time (s) is
/// column 0 and the value is column [`column`](Self::column) (0-based, default 1).
/// Blank lines and lines starting with `#` are skipped; the first non-comment line
/// is a header if its time field is not a number. Times must be finite and strictly
/// increasing; at least two samples.
///
/// # Invariants
/// After [`load`](Self::load), [`read_csv`](Self::read_csv) or
/// [`from_samples`](Self::from_samples): `times.len() == values.len() ≥ 2`, all finite,
/// times strictly increasing. A value read from TOML holds no samples until loaded;
/// evaluating it then is a contract violation and panics.
///
/// [`TimeProfile`]: super::TimeProfile
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tabulated {
    /// The CSV file; a relative path is taken relative to the `base_dir` given to
    /// [`load`](Self::load) (the scene file's directory).
    pub file: PathBuf,
    /// 0-based column holding the values (column 0 is time). Default 1.
    #[serde(default = "default_column")]
    pub column: usize,
    #[serde(skip)]
    times: Vec<f64>,
    #[serde(skip)]
    values: Vec<f64>,
}

fn default_column() -> usize {
    1
}

impl Tabulated {
    /// A table from samples given in code (no file). Errors (`Error::InvalidArgument`
    /// named `samples`) on unequal lengths, fewer than two samples, non-finite numbers
    /// or times not strictly increasing.
    pub fn from_samples(times: Vec<f64>, values: Vec<f64>) -> Result<Self> {
        if times.len() != values.len() {
            return Err(Error::arg(
                "samples",
                format!("{} times but {} values", times.len(), values.len()),
            ));
        }
        if times.len() < 2 {
            return Err(Error::arg(
                "samples",
                format!("needs at least 2 samples, got {}", times.len()),
            ));
        }
        for (k, (&t, &v)) in times.iter().zip(&values).enumerate() {
            if !t.is_finite() || !v.is_finite() {
                return Err(Error::arg(
                    "samples",
                    format!("sample {k} is not finite: ({t}, {v})"),
                ));
            }
            if k > 0 && t <= times[k - 1] {
                return Err(Error::arg(
                    "samples",
                    format!(
                        "times must increase strictly: sample {k} has t = {t} after t = {}",
                        times[k - 1]
                    ),
                ));
            }
        }
        Ok(Tabulated {
            file: PathBuf::new(),
            column: 1,
            times,
            values,
        })
    }

    /// Reads `path`, taking values from `column` (0-based, ≥ 1). Errors name the file
    /// and, for content errors, the line.
    pub fn read_csv(path: &Path, column: usize) -> Result<Self> {
        let mut table = Tabulated {
            file: path.to_path_buf(),
            column,
            times: Vec::new(),
            values: Vec::new(),
        };
        table.load(Path::new(""))?;
        Ok(table)
    }

    /// Reads the samples of [`file`](Self::file) (relative to `base_dir` if relative).
    pub fn load(&mut self, base_dir: &Path) -> Result<()> {
        let path = if self.file.is_absolute() {
            self.file.clone()
        } else {
            base_dir.join(&self.file)
        };
        if self.column == 0 {
            return Err(Error::bad_file(
                &path,
                "column 0 holds the times; the value column must be ≥ 1",
            ));
        }
        let text = crate::io::read_text_file(&path)?;
        let (times, values) = parse_csv(&text, &path, self.column)?;
        self.times = times;
        self.values = values;
        Ok(())
    }

    /// True once samples are present.
    pub fn is_loaded(&self) -> bool {
        self.times.len() >= 2
    }

    /// Sample times t_k (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Sample values s_k.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    fn assert_loaded(&self) {
        assert!(
            self.is_loaded(),
            "tabulated profile `{}` evaluated before its samples were loaded \
             (call TimeProfile::resolve or Tabulated::load)",
            self.file.display()
        );
    }

    /// Index k of the segment [t_k, t_{k+1}) containing t, or None outside
    /// [t_0, t_{n−1}).
    fn segment(&self, t: f64) -> Option<usize> {
        let n = self.times.len();
        if !(t >= self.times[0] && t < self.times[n - 1]) {
            return None;
        }
        // First index with times[i] > t, minus one.
        Some(self.times.partition_point(|&x| x <= t) - 1)
    }

    /// s(t) by linear interpolation (see the type docs).
    pub fn value(&self, t: f64) -> f64 {
        self.assert_loaded();
        if t < 0.0 {
            return 0.0;
        }
        let n = self.times.len();
        if t == self.times[n - 1] {
            return self.values[n - 1];
        }
        match self.segment(t) {
            Some(k) => {
                let (t0, t1) = (self.times[k], self.times[k + 1]);
                let (v0, v1) = (self.values[k], self.values[k + 1]);
                v0 + (v1 - v0) * (t - t0) / (t1 - t0)
            }
            None => 0.0,
        }
    }

    /// s'(t): the slope of the segment [t_k, t_{k+1}) containing t, 0 outside.
    pub fn derivative(&self, t: f64) -> f64 {
        self.assert_loaded();
        if t < 0.0 {
            return 0.0;
        }
        match self.segment(t) {
            Some(k) => (self.values[k + 1] - self.values[k]) / (self.times[k + 1] - self.times[k]),
            None => 0.0,
        }
    }

    /// The last sample time (or 0 if the table ends before t = 0).
    pub fn active_until(&self) -> f64 {
        self.assert_loaded();
        self.times[self.times.len() - 1].max(0.0)
    }

    /// The sample times at or after 0, and 0 itself when the table straddles it.
    pub fn breakpoints(&self) -> Vec<f64> {
        self.assert_loaded();
        let mut points: Vec<f64> = self.times.iter().copied().filter(|&t| t >= 0.0).collect();
        if self.times[0] < 0.0 {
            points.insert(0, 0.0);
        }
        points
    }
}

/// Parses the CSV text of `path` (see [`Tabulated`] for the format).
fn parse_csv(text: &str, path: &Path, column: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut times = Vec::new();
    let mut values = Vec::new();
    let mut last_line = 0u64;
    let mut seen_first = false;
    let mut builder = crate::io::csv_reader_builder();
    builder.comment(Some(b'#'));
    let mut lines = crate::io::CsvLines::new(path, text.as_bytes(), &builder, usize::MAX);
    while let Some((line_no, fields)) = lines.next_record()? {
        // A line of spaces is one empty field; an indented comment starts with `#`.
        if (fields.len() == 1 && fields[0].is_empty()) || fields[0].starts_with('#') {
            continue;
        }
        let first = !seen_first;
        seen_first = true;
        let time: f64 = match fields[0].parse() {
            Ok(t) => t,
            Err(_) if first => continue, // header line
            Err(_) => {
                return Err(Error::bad_file(
                    path,
                    format!("line {line_no}: time `{}` is not a number", &fields[0]),
                ))
            }
        };
        let Some(field) = fields.get(column) else {
            return Err(Error::bad_file(
                path,
                format!(
                    "line {line_no}: {} column(s), but the values are in column {column} (0-based)",
                    fields.len()
                ),
            ));
        };
        let value: f64 = field.parse().map_err(|_| {
            Error::bad_file(
                path,
                format!("line {line_no}: value `{field}` in column {column} is not a number"),
            )
        })?;
        if !time.is_finite() || !value.is_finite() {
            return Err(Error::bad_file(
                path,
                format!("line {line_no}: non-finite sample ({time}, {value})"),
            ));
        }
        if let Some(&previous) = times.last() {
            if time <= previous {
                return Err(Error::bad_file(
                    path,
                    format!(
                        "line {line_no}: time {time} does not increase on {previous} (line {last_line})"
                    ),
                ));
            }
        }
        times.push(time);
        values.push(value);
        last_line = line_no;
    }
    if times.len() < 2 {
        return Err(Error::bad_file(
            path,
            format!("needs at least 2 samples (t, value), found {}", times.len()),
        ));
    }
    Ok((times, values))
}
