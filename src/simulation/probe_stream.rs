//! `probes.csv`, written as the run goes: a row per sample, flushed at every snapshot
//! and at the end, so an interrupted run keeps its probes up to its last snapshot.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// `s` as one CSV field: quoted, with quotes doubled, when it holds `,`, `"` or a line
/// break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The open probe file.
pub struct ProbeStream {
    w: BufWriter<File>,
    path: PathBuf,
    rows: usize,
}

impl ProbeStream {
    /// Creates `path` (which must not exist) with the header
    /// `step,t_NAME,NAME,...`; a name holding a comma, a quote or a line break (the
    /// default names `Ez@[x, y]` do) is quoted as RFC 4180 says, `"Ez@[1.0, 2.0]"`.
    pub fn create(path: &Path, names: &[String]) -> Result<ProbeStream> {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        let mut s = ProbeStream {
            w: BufWriter::new(file),
            path: path.to_path_buf(),
            rows: 0,
        };
        let mut head = String::from("step");
        for n in names {
            head.push_str(&format!(
                ",{},{}",
                csv_field(&format!("t_{n}")),
                csv_field(n)
            ));
        }
        head.push('\n');
        s.w.write_all(head.as_bytes())
            .map_err(|e| Error::io(path, e))?;
        Ok(s)
    }

    /// Appends one row: the step, then `(t, value)` per probe.
    pub fn row(&mut self, step: usize, samples: impl Iterator<Item = (f64, f64)>) -> Result<()> {
        let mut line = step.to_string();
        for (t, v) in samples {
            line.push_str(&format!(",{t:e},{v:e}"));
        }
        line.push('\n');
        self.rows += 1;
        self.w
            .write_all(line.as_bytes())
            .map_err(|e| Error::io(&self.path, e))
    }

    /// Hands the buffered rows to the operating system.
    pub fn flush(&mut self) -> Result<()> {
        self.w.flush().map_err(|e| Error::io(&self.path, e))
    }

    /// Rows written.
    pub fn rows(&self) -> usize {
        self.rows
    }
}
