//! `sph-op resonances`: the modes of a probe record (`probes.csv`) by the matrix
//! pencil method, as Harminv does for MEEP.

use clap::Args;
use sph_op::analysis::{resonances, MAX_ORDER, MAX_SAMPLES};
use sph_op::{Error, Result};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ResonancesArgs {
    /// `probes.csv` of a run.
    file: PathBuf,
    /// Probe column (its name in the header; default: the first probe), or `all`: the
    /// sum of every probe (so that a mode one probe point misses is still seen).
    #[arg(long)]
    probe: Option<String>,
    /// Use only samples at t ≥ this time (s): after the sources are off.
    #[arg(long, default_value_t = 0.0)]
    after: f64,
    /// Keep every k-th sample (the record should still have ≥ 4 samples per period of
    /// the highest mode present).
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// Highest number of complex exponentials (twice the real modes).
    #[arg(long, default_value_t = 80)]
    max_order: usize,
    /// Drop modes whose amplitude is below this fraction of the largest.
    #[arg(long, default_value_t = 1e-4)]
    min_amplitude: f64,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(a: ResonancesArgs) -> Result<()> {
    if a.every == 0 {
        return Err(Error::arg("--every", "must be at least 1"));
    }
    if !(1..=MAX_ORDER).contains(&a.max_order) {
        return Err(Error::arg(
            "--max-order",
            format!("must be in 1..={MAX_ORDER}, got {}", a.max_order),
        ));
    }
    if !(a.after.is_finite() && a.after >= 0.0) {
        return Err(Error::arg(
            "--after",
            format!("must be a time ≥ 0 s, got {}", a.after),
        ));
    }
    let text = sph_op::io::read_text_file(&a.file)?;
    let builder = sph_op::io::csv_reader_builder();
    let mut records = sph_op::io::CsvLines::new(&a.file, text.as_bytes(), &builder, usize::MAX);
    let header: Vec<String> = records
        .next_record()?
        .ok_or_else(|| Error::bad_file(&a.file, "empty file"))?
        .1
        .iter()
        .map(str::to_string)
        .collect();
    if header.first().map(String::as_str) != Some("step") || header.len() < 3 {
        return Err(Error::bad_file(
            &a.file,
            "not a probes.csv (header `step,t_NAME,NAME,...`)",
        ));
    }
    let names: Vec<&String> = header[2..].iter().step_by(2).collect();
    let cols: Vec<usize> = match a.probe.as_deref() {
        None => vec![2],
        Some("all") => (0..names.len()).map(|k| 2 + 2 * k).collect(),
        Some(p) => vec![
            2 + 2 * names.iter().position(|n| *n == p).ok_or_else(|| {
                Error::arg(
                    "--probe",
                    format!(
                        "no probe `{}` in {} (probes: {})",
                        p.escape_debug(),
                        a.file.display(),
                        names
                            .iter()
                            .map(|n| n.as_str())
                            .collect::<Vec<_>>()
                            .join("; ")
                    ),
                )
            })?,
        ],
    };
    let label = match a.probe.as_deref() {
        Some("all") => "all probes (sum)".to_string(),
        _ => names[(cols[0] - 2) / 2].clone(),
    };
    let (mut t, mut y) = (Vec::new(), Vec::new());
    while let Some((line, f)) = records.next_record()? {
        let parse = |i: usize| -> Result<f64> {
            f.get(i).and_then(|s| s.parse::<f64>().ok()).ok_or_else(|| {
                Error::bad_file(
                    &a.file,
                    format!("line {line}: column {} is not a number", i + 1),
                )
            })
        };
        let ti = parse(cols[0] - 1)?;
        let mut yi = 0.0;
        for &c in &cols {
            yi += parse(c)?;
        }
        if ti >= a.after {
            t.push(ti);
            y.push(yi);
        }
    }
    let t: Vec<f64> = t.into_iter().step_by(a.every).collect();
    let y: Vec<f64> = y.into_iter().step_by(a.every).collect();
    if t.len() > MAX_SAMPLES {
        let k = (t.len() * a.every).div_ceil(MAX_SAMPLES);
        return Err(Error::arg(
            "--every",
            format!(
                "{} samples after --after: the matrix pencil takes at most {MAX_SAMPLES}; \
                 keep every {k}-th sample (--every {k}) or start later (--after)",
                t.len()
            ),
        ));
    }
    if t.len() < 12 {
        return Err(Error::arg(
            "--after",
            format!(
                "{} samples after {} s: the matrix pencil needs at least 12",
                t.len(),
                a.after
            ),
        ));
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let uniform = t
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dt).abs() <= 1e-6 * dt);
    if !uniform {
        return Err(Error::bad_file(
            &a.file,
            "the samples are not evenly spaced in time",
        ));
    }
    let modes = resonances(&y, dt, a.max_order, 1e-10)?;
    let top = modes.iter().map(|m| m.amplitude).fold(0.0, f64::max);
    let kept: Vec<_> = modes
        .into_iter()
        .filter(|m| m.amplitude >= a.min_amplitude * top)
        .collect();
    if a.json {
        let v = serde_json::json!({
            "file": a.file.display().to_string(),
            "probe": label,
            "samples": t.len(),
            "sample_dt": dt,
            "modes": kept,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "{} samples of `{label}` every {dt:.4e} s from t = {:.4e} s",
            t.len(),
            t[0]
        );
        println!(
            "{:>16} {:>14} {:>12} {:>10}",
            "frequency (Hz)", "decay (1/s)", "amplitude", "Q"
        );
        for m in &kept {
            // Q = π f / γ; a growing or non-decaying mode (|γ| at round-off) is lossless.
            let q = if m.decay_rate > 1e-9 * m.frequency {
                format!("{:.3e}", std::f64::consts::PI * m.frequency / m.decay_rate)
            } else {
                "lossless".to_string()
            };
            println!(
                "{:>16.9e} {:>14.4e} {:>12.4e} {:>10}",
                m.frequency, m.decay_rate, m.amplitude, q
            );
        }
    }
    Ok(())
}
