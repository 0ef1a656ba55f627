//! `probes.csv`, written as the run goes: a row per sample, flushed at every snapshot
//! and at the end, so an interrupted run keeps its probes up to its last snapshot.

use crate::error::{Error, Result};
use crate::io::{csv_reader, csv_reader_builder, csv_write_error, csv_writer, CsvLines};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The open probe file.
pub struct ProbeStream {
    w: csv::Writer<BufWriter<File>>,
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
            w: csv_writer(BufWriter::new(file)),
            path: path.to_path_buf(),
            rows: 0,
        };
        let mut head = vec!["step".to_string()];
        for n in names {
            head.push(format!("t_{n}"));
            head.push(n.clone());
        }
        s.w.write_record(&head)
            .map_err(|e| csv_write_error(path, e))?;
        Ok(s)
    }

    /// Appends one row: the step, then `(t, value)` per probe.
    pub fn row(&mut self, step: usize, samples: impl Iterator<Item = (f64, f64)>) -> Result<()> {
        let mut fields = vec![step.to_string()];
        for (t, v) in samples {
            fields.push(format!("{t:e}"));
            fields.push(format!("{v:e}"));
        }
        self.rows += 1;
        self.w
            .write_record(&fields)
            .map_err(|e| csv_write_error(&self.path, e))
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

/// One probe's samples read back from `probes.csv`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProbeTrace {
    /// Times (s).
    pub t: Vec<f64>,
    /// Values.
    pub v: Vec<f64>,
}

/// The samples of the `probes` probes of the `probes.csv` at `path` (as
/// [`ProbeStream`] writes it: a header, then `step,t_1,v_1,t_2,v_2,…` rows of
/// numbers), keeping at most about `max_points` points per probe: beyond that the
/// rows are taken in consecutive buckets and each bucket keeps its smallest and its
/// largest value in time order, so the envelope of an oscillation survives.
pub fn read_probe_traces(path: &Path, probes: usize, max_points: usize) -> Result<Vec<ProbeTrace>> {
    let bad = |line: u64, why: &str| Error::bad_file(path, format!("line {line}: {why}"));
    let open = || File::open(path).map_err(|e| Error::io(path, e));
    let count = csv_reader(open()?).into_records().count().saturating_sub(1);
    let bucket = count.div_ceil(max_points.max(2) / 2).max(1);
    let mut traces = vec![ProbeTrace::default(); probes];
    // Per probe: the (t, v) of the smallest and largest value of the current bucket.
    type Sample = (f64, f64);
    let mut extremes: Vec<Option<(Sample, Sample)>> = vec![None; probes];
    let builder = csv_reader_builder();
    let mut rows = CsvLines::new(path, open()?, &builder, usize::MAX);
    let mut k = 0usize;
    while let Some((line, record)) = rows.next_record()? {
        if k == 0 {
            // The header.
            k += 1;
            continue;
        }
        let mut fields = record.iter().skip(1);
        for (p, ext) in extremes.iter_mut().enumerate() {
            let mut next = || -> Result<f64> {
                fields
                    .next()
                    .and_then(|s| s.parse::<f64>().ok())
                    .ok_or_else(|| bad(line, &format!("probe {} has no number", p + 1)))
            };
            let s = (next()?, next()?);
            *ext = Some(match *ext {
                None => (s, s),
                Some((lo, hi)) => (
                    if s.1 < lo.1 { s } else { lo },
                    if s.1 > hi.1 { s } else { hi },
                ),
            });
        }
        if k.is_multiple_of(bucket) || k == count {
            for (trace, ext) in traces.iter_mut().zip(extremes.iter_mut()) {
                if let Some((lo, hi)) = ext.take() {
                    let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
                    trace.t.push(a.0);
                    trace.v.push(a.1);
                    if b != a {
                        trace.t.push(b.0);
                        trace.v.push(b.1);
                    }
                }
            }
        }
        k += 1;
    }
    Ok(traces)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn traces_read_back_and_long_ones_keep_their_envelope() {
        let dir = std::env::temp_dir().join(format!("sph_op_traces_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("probes.csv");
        let names = vec!["a".to_string(), "b,c".to_string()];
        let mut s = ProbeStream::create(&path, &names).unwrap();
        let n = 1000;
        for k in 0..n {
            let t = k as f64 * 1e-9;
            let v = if k == 777 { 5.0 } else { (k as f64).sin() };
            s.row(k + 1, [(t, v), (t, -v)].into_iter()).unwrap();
        }
        s.flush().unwrap();
        let all = read_probe_traces(&path, 2, 10_000).unwrap();
        assert_eq!(all[0].t.len(), n);
        assert_eq!(all[0].v[777], 5.0);
        assert_eq!(all[1].v[777], -5.0);
        let few = read_probe_traces(&path, 2, 100).unwrap();
        assert!(few[0].t.len() <= 100, "{}", few[0].t.len());
        assert!(few[0].t.windows(2).all(|w| w[0] < w[1]), "in time order");
        assert!(few[0].v.contains(&5.0), "the peak survives");
        assert!(few[1].v.contains(&-5.0), "the trough survives");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
