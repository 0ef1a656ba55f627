//! `sph-op stress`: the stability stress matrix, and the 10⁶-step long run.

use clap::Args;
use sph_op::analysis::{
    long_run, run_stress, stress_csv, BSpec, Geometry, LongRunConfig, OperatorVariant,
    StressConfig, StressRow, SECULAR_THRESHOLD, STRESS_CSV_HEADER,
};
use sph_op::kernel::KernelKind;
use sph_op::{Error, Result};
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct StressArgs {
    /// Kernels, comma-separated (cubic, gaussian, wendland-c2, wendland-c4, quintic).
    #[arg(long, value_delimiter = ',', default_value = "cubic,gaussian")]
    kernels: Vec<String>,
    /// Truncation radius of the Gaussian in units of b.
    #[arg(long, default_value_t = 4.0)]
    sigma: f64,
    /// Smoothing lengths b/Δx, comma-separated: numbers, `auto` (first root of the (9)
    /// residual) or `rootN` (its n-th root).
    #[arg(long, value_delimiter = ',', default_value = "0.6,0.92,1.2,auto")]
    b: Vec<String>,
    /// Geometries: 1d-staggered, 1d-same, tmz-yee, tmz-collocated, tmz-same.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1d-staggered,1d-same,tmz-yee,tmz-collocated,tmz-same"
    )]
    geometries: Vec<String>,
    /// Jitter as fractions of Δx, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0,0.1,0.2,0.3")]
    jitter: Vec<String>,
    /// Operator variants, comma-separated; each is `plain` or `+`-joined tokens of
    /// `sph`, `voronoi`, `quadrature` or `moments` (volumes), `drop=TOL`, `linear`
    /// (row-wise correction), `global`
    /// (`global2`, `global3`: the global skew-compatible correction of that degree),
    /// `compact` (the global correction's compact objective), `skew` or `skew_mean` (pairing), e.g. `sph+linear+skew`.
    #[arg(long, value_delimiter = ',', default_value = "plain")]
    variants: Vec<String>,
    /// dt as fractions of the estimated dt_max, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.5,0.9,0.99,1.01")]
    courant: Vec<String>,
    /// Steps of each measured energy run.
    #[arg(long, default_value_t = 4000)]
    steps: usize,
    /// Cells of the 1-D patch (Δx = 1 m).
    #[arg(long, default_value_t = 100)]
    cells_1d: usize,
    /// Cells per axis of the 2-D patch.
    #[arg(long, default_value_t = 24)]
    cells_2d: usize,
    /// Seed of the jitter and of the random fields.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Also run the validation scene of each geometry's dimension (1-D pulse, TMz line
    /// current) with the case's settings and report its relative L2 error.
    #[arg(long)]
    accuracy: bool,
    /// The Courant fraction (one of --courant) at which --accuracy runs.
    #[arg(long, default_value_t = 0.9)]
    accuracy_courant: f64,
    /// Write every row to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Merge into an existing --csv file: its rows of the same geometry, kernel, b,
    /// jitter, variant and Courant fraction are replaced, the others kept.
    #[arg(long)]
    append: bool,
    /// Print a markdown table instead of the text table.
    #[arg(long)]
    markdown: bool,
    /// Print the rows as JSON.
    #[arg(long)]
    json: bool,
    /// Run the long-run benchmark instead: `--long-steps` steps of a closed 1-D line.
    #[arg(long)]
    long_run: bool,
    /// Long run: steps.
    #[arg(long, default_value_t = 1_000_000)]
    long_steps: usize,
    /// Long run: cells of the line (Δx = 0.05 m).
    #[arg(long, default_value_t = 400)]
    long_cells: usize,
    /// Long run: dt as a fraction of dt_max.
    #[arg(long, default_value_t = 0.99)]
    long_courant: f64,
    /// Long run: kernel.
    #[arg(long, default_value = "cubic")]
    long_kernel: String,
    /// Long run: b/Δx (`auto`, `rootN` or a number).
    #[arg(long, default_value = "auto")]
    long_b: String,
    /// Long run: jitter fraction of Δx.
    #[arg(long, default_value_t = 0.0)]
    long_jitter: f64,
    /// Long run: operator variant.
    #[arg(long, default_value = "plain")]
    long_variant: String,
}

/// Parses each value of a comma-separated flag (split by clap) with `f`.
fn list<T>(values: &[String], flag: &str, f: impl Fn(&str, &str) -> Result<T>) -> Result<Vec<T>> {
    values.iter().map(|s| f(s.trim(), flag)).collect()
}

fn number(s: &str, flag: &str) -> Result<f64> {
    s.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| Error::arg(flag, format!("`{s}` is not a number")))
}

pub fn run(a: StressArgs) -> Result<()> {
    if a.long_run {
        return run_long(&a);
    }
    let sigma = a.sigma;
    let config = StressConfig {
        kernels: list(&a.kernels, "--kernels", |s, f| {
            KernelKind::parse(s, sph_op::kernel::MAX_SIGMA, f)?;
            KernelKind::parse(s, sigma, "--sigma")
        })?,
        b: list(&a.b, "--b", BSpec::parse)?,
        geometries: list(&a.geometries, "--geometries", Geometry::parse)?,
        jitter: list(&a.jitter, "--jitter", |s, f| {
            let x = number(s, f)?;
            if (0.0..0.5).contains(&x) {
                Ok(x)
            } else {
                Err(Error::arg(f, format!("jitter {x} not in [0, 0.5)")))
            }
        })?,
        variants: list(&a.variants, "--variants", OperatorVariant::parse)?,
        courant: list(&a.courant, "--courant", |s, f| {
            let x = number(s, f)?;
            if x > 0.0 {
                Ok(x)
            } else {
                Err(Error::arg(f, "Courant fractions must be positive"))
            }
        })?,
        steps: a.steps,
        cells_1d: a.cells_1d,
        cells_2d: a.cells_2d,
        seed: a.seed,
        accuracy: a.accuracy,
        accuracy_courant: a.accuracy_courant,
    };
    if config.accuracy && !config.courant.contains(&config.accuracy_courant) {
        return Err(Error::arg(
            "--accuracy-courant",
            "must be one of the --courant fractions",
        ));
    }
    check_sizes(&config)?;
    let t0 = std::time::Instant::now();
    let quiet = a.json;
    let rows = run_stress(&config, &|done, total| {
        if !quiet && (done % 10 == 0 || done == total) {
            eprint!("\rstress: {done}/{total} cases");
            if done == total {
                eprintln!();
            }
        }
    })?;
    if let Some(path) = &a.csv {
        let fresh = stress_csv(&rows);
        let text = if a.append {
            merge_csv(path, &fresh)?
        } else {
            fresh
        };
        sph_op::io::write_atomic(path, text.as_bytes())?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows).expect("json"));
    } else {
        print_table(&rows, &config, a.markdown);
        eprintln!(
            "stress: {} rows in {:.1} s (1-D patch {} cells, 2-D patch {}² cells, Δx = 1 m, \
             {} steps per energy run, random initial fields)",
            rows.len(),
            t0.elapsed().as_secs_f64(),
            config.cells_1d,
            config.cells_2d,
            config.steps
        );
    }
    Ok(())
}

/// One line per operator pair, one column per Courant fraction:
/// `✓`/`✗` (exact verdict) and the measured energy growth per 1000 steps.
fn print_table(rows: &[StressRow], config: &StressConfig, markdown: bool) {
    let nq = config.courant.len();
    let mut out = std::io::stdout().lock();
    let heads: Vec<String> = config.courant.iter().map(|q| format!("q = {q}")).collect();
    if markdown {
        let _ = writeln!(
            out,
            "| geometry | kernel | b | b/Δx | jitter | variant | skew defect | c·dt_max/Δx (estimate) | c·dt_max/Δx (exact) | {} |",
            heads.join(" | ")
        );
        let _ = writeln!(out, "|{}", "---|".repeat(9 + nq));
    } else {
        let _ = writeln!(
            out,
            "{:<15} {:<8} {:<5} {:>7} {:>6} {:<22} {:>9} {:>17} {:>9}   {}",
            "geometry",
            "kernel",
            "b",
            "b/dx",
            "jitter",
            "variant",
            "defect",
            "cdt_max/dx est",
            "exact",
            heads.iter().map(|h| format!("{h:<22}")).collect::<String>()
        );
    }
    for chunk in rows.chunks(nq) {
        let r = &chunk[0];
        let cells: Vec<String> = chunk
            .iter()
            .map(|c| {
                if !c.note.is_empty() {
                    return "n/a".into();
                }
                let mark = match c.verdict.as_str() {
                    "ok" => "✓",
                    "secular" => "✗s",
                    "unknown" => "?",
                    _ => "✗",
                };
                let mut s = format!("{mark} {:.1e}", c.measured_growth_per_1000);
                if !c.rel_l2.is_nan() {
                    s.push_str(&format!(" e={:.2e}", c.rel_l2));
                }
                s
            })
            .collect();
        let exact = if r.dt_max_exact.is_finite() {
            format!("{:.4}", r.dt_max_exact)
        } else if r.note.is_empty() {
            "none".into()
        } else {
            "n/a".into()
        };
        let est = if r.note.is_empty() {
            format!("{:.4} ({})", r.dt_max_estimate, r.estimate_method)
        } else {
            r.note.chars().take(40).collect()
        };
        if markdown {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {:.4} | {} | {} | {:.1e} | {} | {} | {} |",
                r.geometry,
                r.kernel,
                r.b,
                r.b_over_dx,
                r.jitter,
                r.variant,
                r.skew_defect,
                est,
                exact,
                cells.join(" | ")
            );
        } else {
            let _ = writeln!(
                out,
                "{:<15} {:<8} {:<5} {:>7.4} {:>6} {:<22} {:>9.1e} {:>17} {:>9}   {}",
                r.geometry,
                r.kernel,
                r.b,
                r.b_over_dx,
                r.jitter,
                r.variant,
                r.skew_defect,
                est,
                exact,
                cells.iter().map(|c| format!("{c:<22}")).collect::<String>()
            );
        }
    }
    let _ = writeln!(
        out,
        "✓ stable at dt = q·dt_max(estimate); ✗ an eigenvalue of the leapfrog matrix off the \
         unit circle (exact spectrum); ✗s spectrum on the unit circle but the energy grows by \
         more than {SECULAR_THRESHOLD} per 1000 steps (defective eigenvalue, polynomial \
         growth); the number is the measured energy growth per 1000 steps from random fields; \
         e = relative L2 error on the validation scene."
    );
}

/// The rows of the stress CSV `text` (read from `path`, named in errors) after its
/// header, which must be [`STRESS_CSV_HEADER`].
fn stress_rows(path: &std::path::Path, text: &str) -> Result<Vec<csv::StringRecord>> {
    let not_stress = || {
        Error::arg(
            "--append",
            format!("{} is not a stress CSV of this version", path.display()),
        )
    };
    let builder = sph_op::io::csv_reader_builder();
    let mut lines = sph_op::io::CsvLines::new(path, text.as_bytes(), &builder, usize::MAX);
    match lines.next_record()? {
        Some((_, h)) if h.iter().eq(STRESS_CSV_HEADER.split(',')) => {}
        _ => return Err(not_stress()),
    }
    let columns = STRESS_CSV_HEADER.split(',').count();
    let mut rows = Vec::new();
    while let Some((line, row)) = lines.next_record()? {
        if row.len() != columns {
            return Err(Error::bad_file(
                path,
                format!(
                    "line {line}: {} columns, the header has {columns}",
                    row.len()
                ),
            ));
        }
        rows.push(row.clone());
    }
    Ok(rows)
}

/// The key of a stress CSV row: geometry, kernel, b, jitter, variant, Courant.
fn row_key(row: &csv::StringRecord) -> Vec<&str> {
    [0, 1, 2, 4, 5, 12]
        .iter()
        .map(|&i| row.get(i).unwrap_or(""))
        .collect()
}

/// `fresh` merged into the CSV at `path` (see `--append`).
fn merge_csv(path: &std::path::Path, fresh: &str) -> Result<String> {
    let old = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(fresh.to_string()),
        Err(e) => return Err(Error::io(path, e)),
    };
    let old_rows = stress_rows(path, &old)?;
    let new_rows = stress_rows(std::path::Path::new("the new rows"), fresh)?;
    let keys: Vec<Vec<&str>> = new_rows.iter().map(row_key).collect();
    let header: Vec<&str> = STRESS_CSV_HEADER.split(',').collect();
    let kept = old_rows.iter().filter(|r| !keys.contains(&row_key(r)));
    Ok(sph_op::io::csv_text(&header, kept.chain(&new_rows)))
}

/// Largest cells of the 1-D patch (the exact spectrum is a dense eigenproblem of the
/// whole patch, O(n³) in time).
const MAX_CELLS_1D: usize = 2000;
/// Largest cells per axis of the 2-D patch (likewise).
const MAX_CELLS_2D: usize = 48;
/// Largest steps per energy run.
const MAX_STEPS: usize = 100_000_000;

/// Bounds of the sizes, each naming its flag, then the memory estimate of the largest
/// case (the exact spectrum's dense matrix of the 2-D patch).
fn check_sizes(c: &StressConfig) -> Result<()> {
    let range = |flag: &str, v: usize, lo: usize, hi: usize, what: &str| {
        if (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(Error::arg(
                flag,
                format!("{v} {what}: must be in [{lo}, {hi}]"),
            ))
        }
    };
    range("--steps", c.steps, 8, MAX_STEPS, "steps")?;
    range("--cells-1d", c.cells_1d, 4, MAX_CELLS_1D, "cells")?;
    range("--cells-2d", c.cells_2d, 4, MAX_CELLS_2D, "cells per axis")?;
    // The dense C_EH of the largest patch (E rows × H columns), four copies of f64.
    let e2 = ((c.cells_2d + 1) as f64).powi(2);
    let n2 = 2.0 * e2 * e2;
    let n1 = ((c.cells_1d + 1) as f64).powi(2);
    let dense = 8.0 * 4.0 * n2.max(n1);
    sph_op::memory::check_budget(
        dense,
        "the exact spectrum of the largest patch (a dense matrix)",
        "--cells-2d or --cells-1d",
        false,
    )
    .map_err(|e| match e {
        Error::InvalidArgument { reason, .. } => {
            Error::arg(if n2 >= n1 { "--cells-2d" } else { "--cells-1d" }, reason)
        }
        other => other,
    })
}

fn run_long(a: &StressArgs) -> Result<()> {
    let config = LongRunConfig {
        cells: a.long_cells,
        steps: a.long_steps,
        courant: a.long_courant,
        kernel: KernelKind::parse(&a.long_kernel, a.sigma, "--long-kernel")?,
        b: BSpec::parse(&a.long_b, "--long-b")?,
        jitter: a.long_jitter,
        variant: OperatorVariant::parse(&a.long_variant, "--long-variant")?,
        every: 1000,
        seed: a.seed,
    };
    if !(config.courant > 0.0 && config.courant.is_finite()) {
        return Err(Error::arg("--long-courant", "must be positive"));
    }
    if !(4..=10_000_000).contains(&config.cells) {
        return Err(Error::arg("--long-cells", "must be in [4, 1e7]"));
    }
    if !(1..=10_000_000_000).contains(&config.steps) {
        return Err(Error::arg("--long-steps", "must be in [1, 1e10]"));
    }
    if !(0.0..0.5).contains(&config.jitter) {
        return Err(Error::arg("--long-jitter", "must be in [0, 0.5)"));
    }
    let r = long_run(&config)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r).expect("json"));
        return Ok(());
    }
    println!(
        "long run: {} cells (1-D staggered, closed ends), kernel {} b = {:.6} dx, jitter {}, \
         variant {}, {} unknowns",
        a.long_cells, r.kernel, r.b_over_dx, r.jitter, r.variant, r.unknowns
    );
    println!(
        "  dt = {:.4} dt_max (dt_max = {:.6e} s by {}, skew defect {:.2e})",
        r.courant, r.dt_max, r.dt_max_method, r.skew_defect
    );
    println!(
        "  {} steps in {:.2} s ({:.3e} steps/s, one thread); fields finite: {}",
        r.steps, r.seconds, r.steps_per_s, r.finite
    );
    println!(
        "  energy: max |U_n − U_0|/U_0 = {:.3e} over samples every 1000 steps; \
         max (|E|² + |H|²)(1 − q)/(2 U_0) = {:.4} ({})",
        r.energy_max_relative_change,
        r.norm_bound_ratio,
        if r.norm_bound_ratio <= 1.0 {
            "≤ 1: the energy bound of a skew-adjoint pair holds"
        } else {
            "> 1: the energy bound is violated"
        }
    );
    Ok(())
}
