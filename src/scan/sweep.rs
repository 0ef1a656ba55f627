//! The b/Δx sweep: samples, admissible intervals and the roots of the (9) residual.

use super::patch::patch_residuals;
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::particles::Layout;
use serde::Serialize;

/// What to sweep.
#[derive(Debug, Clone, Copy)]
pub struct ScanConfig {
    /// 1 or 2.
    pub dim: usize,
    /// Kernel.
    pub kernel: KernelKind,
    /// Arrangement.
    pub layout: Layout,
    /// First b/Δx.
    pub from: f64,
    /// Last b/Δx.
    pub to: f64,
    /// Sample spacing in b/Δx.
    pub step: f64,
    /// A condition is satisfied where its max interior residual is ≤ `tol`.
    pub tol: f64,
}

impl ScanConfig {
    /// Checks the ranges; errors name the CLI flag.
    pub fn validate(&self) -> Result<()> {
        if !(1..=3).contains(&self.dim) {
            return Err(Error::arg(
                "--dim",
                format!(
                    "dimension {} is not supported (expected 1, 2 or 3)",
                    self.dim
                ),
            ));
        }
        self.layout.check_dim(self.dim, "--layout")?;
        self.kernel.validate("--sigma")?;
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::arg(
                    name,
                    format!("must be a positive number (b/Δx > 0), got {v}"),
                ))
            }
        };
        positive("--from", self.from)?;
        positive("--to", self.to)?;
        positive("--step", self.step)?;
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(Error::arg(
                "--tol",
                format!(
                    "must be a positive number (a residual tolerance), got {}",
                    self.tol
                ),
            ));
        }
        if self.from > self.to {
            return Err(Error::arg(
                "--from",
                format!("--from {} is larger than --to {}", self.from, self.to),
            ));
        }
        if (self.to - self.from) / self.step > 1e6 {
            return Err(Error::arg(
                "--step",
                "more than a million samples; use a larger step",
            ));
        }
        if self.to > crate::kernel::MAX_B_OVER_DX {
            return Err(Error::arg(
                "--to",
                format!(
                    "b/Δx = {} is beyond the supported range (≤ {}; wider supports only add \
                     neighbours)",
                    crate::show_number(self.to),
                    crate::kernel::MAX_B_OVER_DX
                ),
            ));
        }
        Ok(())
    }
}

/// One sample: the max interior residual of each condition.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ScanSample {
    /// b/Δx.
    pub b_over_dx: f64,
    /// (7), k = 0.
    pub order0: f64,
    /// (8).
    pub grad0: f64,
    /// (9).
    pub grad1: f64,
    /// (7) on boundary rows.
    #[serde(skip)]
    pub order0_boundary: f64,
    /// (8) on boundary rows.
    #[serde(skip)]
    pub grad0_boundary: f64,
    /// (9) on boundary rows.
    #[serde(skip)]
    pub grad1_boundary: f64,
    /// Signed diagonal (9) residual.
    #[serde(skip)]
    pub diagonal: f64,
}

/// Admissible b/Δx intervals per condition.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Intervals {
    /// (7), k = 0.
    pub order0: Vec<[f64; 2]>,
    /// (8).
    pub grad0: Vec<[f64; 2]>,
    /// (9).
    pub grad1: Vec<[f64; 2]>,
}

/// Roots of the signed (9) residual.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Roots {
    /// b/Δx where `Σ_j (x_j − x_i)_a ∂_a W V_j = 1` on interior rows, to 1e-6.
    pub grad1: Vec<f64>,
}

/// The result of a sweep.
#[derive(Debug, Clone)]
pub struct ScanResult {
    /// The configuration swept.
    pub config: ScanConfig,
    /// Samples in ascending b/Δx.
    pub samples: Vec<ScanSample>,
    /// Admissible intervals, ends refined by bisection.
    pub intervals: Intervals,
    /// Roots of the (9) residual.
    pub roots: Roots,
}

/// Bisection resolution in b/Δx.
const RESOLUTION: f64 = 1e-6;

/// Runs the sweep.
pub fn scan(config: &ScanConfig) -> Result<ScanResult> {
    config.validate()?;
    let n = ((config.to - config.from) / config.step + 1e-9).floor() as usize + 1;
    let ratios: Vec<f64> = (0..n)
        .map(|k| config.from + k as f64 * config.step)
        .collect();
    let eval = |r: f64| patch_residuals(config.kernel, config.layout, config.dim, r);
    let samples = {
        use rayon::prelude::*;
        ratios
            .par_iter()
            .map(|&r| {
                let p = eval(r)?;
                Ok(ScanSample {
                    b_over_dx: r,
                    order0: p.order0.interior_max,
                    grad0: p.grad0.interior_max,
                    grad1: p.grad1.interior_max,
                    order0_boundary: p.order0.boundary_max,
                    grad0_boundary: p.grad0.boundary_max,
                    grad1_boundary: p.grad1.boundary_max,
                    diagonal: p.diagonal,
                })
            })
            .collect::<Result<Vec<_>>>()?
    };
    let tol = config.tol;
    let intervals = Intervals {
        order0: admissible(
            &samples,
            tol,
            |s| s.order0,
            |r| Ok(eval(r)?.order0.interior_max),
        )?,
        grad0: admissible(
            &samples,
            tol,
            |s| s.grad0,
            |r| Ok(eval(r)?.grad0.interior_max),
        )?,
        grad1: admissible(
            &samples,
            tol,
            |s| s.grad1,
            |r| Ok(eval(r)?.grad1.interior_max),
        )?,
    };
    let mut roots = Roots::default();
    for w in samples.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a.diagonal == 0.0 {
            roots.grad1.push(a.b_over_dx);
        } else if a.diagonal.signum() != b.diagonal.signum() && b.diagonal != 0.0 {
            let root = bisect(a.b_over_dx, b.b_over_dx, a.diagonal, |r| {
                Ok(eval(r)?.diagonal)
            })?;
            roots.grad1.push(root);
        }
    }
    // The loop above reports exact zeros at the left end of a window only.
    if let Some(last) = samples.last() {
        if last.diagonal == 0.0 {
            roots.grad1.push(last.b_over_dx);
        }
    }
    // A root whose admissible neighbourhood is narrower than the sample step would
    // be missed by the sampled intervals: grow an interval outward from the root.
    let mut intervals = intervals;
    for &root in &roots.grad1 {
        if intervals
            .grad1
            .iter()
            .any(|[a, b]| *a <= root && root <= *b)
        {
            continue;
        }
        let at_root = eval(root)?.grad1.interior_max;
        if at_root > tol {
            continue;
        }
        let f = |r: f64| -> Result<f64> { Ok(eval(r)?.grad1.interior_max - tol) };
        let lo_out = (root - config.step).max(config.from);
        let hi_out = (root + config.step).min(config.to);
        let lo = if f(lo_out)? > 0.0 {
            bisect(lo_out, root, f(lo_out)?, f)?
        } else {
            lo_out
        };
        let hi = if f(hi_out)? > 0.0 {
            bisect(root, hi_out, at_root - tol, f)?
        } else {
            hi_out
        };
        intervals.grad1.push([lo, hi]);
    }
    intervals.grad1.sort_by(|a, b| a[0].total_cmp(&b[0]));
    Ok(ScanResult {
        config: *config,
        samples,
        intervals,
        roots,
    })
}

/// Runs of samples with `value ≤ tol`, each end refined by bisection between the last
/// admissible and the first inadmissible sample.
fn admissible(
    samples: &[ScanSample],
    tol: f64,
    value: impl Fn(&ScanSample) -> f64,
    eval: impl Fn(f64) -> Result<f64>,
) -> Result<Vec<[f64; 2]>> {
    let ok: Vec<bool> = samples.iter().map(|s| value(s) <= tol).collect();
    let f = |r: f64| -> Result<f64> { Ok(eval(r)? - tol) };
    let mut out = Vec::new();
    let mut k = 0;
    while k < samples.len() {
        if !ok[k] {
            k += 1;
            continue;
        }
        let start = k;
        while k + 1 < samples.len() && ok[k + 1] {
            k += 1;
        }
        let lo = if start == 0 {
            samples[0].b_over_dx
        } else {
            let (a, b) = (samples[start - 1].b_over_dx, samples[start].b_over_dx);
            bisect(a, b, value(&samples[start - 1]) - tol, f)?
        };
        let hi = if k + 1 == samples.len() {
            samples[k].b_over_dx
        } else {
            let (a, b) = (samples[k].b_over_dx, samples[k + 1].b_over_dx);
            bisect(a, b, value(&samples[k]) - tol, f)?
        };
        out.push([lo, hi]);
        k += 1;
    }
    Ok(out)
}

/// Bisection for a sign change of `f` on `[a, b]` with `f(a) = fa`, to `RESOLUTION`.
fn bisect(mut a: f64, mut b: f64, mut fa: f64, f: impl Fn(f64) -> Result<f64>) -> Result<f64> {
    while b - a > RESOLUTION {
        let m = 0.5 * (a + b);
        let fm = f(m)?;
        if fm == 0.0 {
            return Ok(m);
        }
        if fm.signum() == fa.signum() {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    Ok(0.5 * (a + b))
}
