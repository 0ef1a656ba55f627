//! Smoothing lengths as the analyses name them: a ratio, `auto`, or the n-th root of
//! the (9) residual.

use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::particles::Layout;
use crate::scan::{patch_residuals, SmoothingLength};

/// Bisection resolution of the roots in b/Δx (as the scene's automatic b).
const ROOT_RESOLUTION: f64 = 1e-12;

/// A smoothing length b/Δx.
///
/// - `Ratio(r)`: b = r Δx;
/// - `Root(1)`, written `auto`: the scene's automatic b
///   ([`SmoothingLength::Auto`], the first root of the signed (9) residual on the
///   layout's interior rows);
/// - `Root(n)`, written `rootN`: the n-th root of that residual in b/Δx ∈ [0.2, 2.0]
///   (bracketed on a 0.005 grid, bisected to 1e-12): the wider stencils that are
///   first-order consistent on the lattice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BSpec {
    /// b/Δx.
    Ratio(f64),
    /// n-th root of the (9) residual, n ≥ 1.
    Root(usize),
}

/// Search range of [`BSpec::Root`] in b/Δx.
pub const ROOT_RANGE: (f64, f64) = (0.2, 2.0);

impl BSpec {
    /// Parses `auto`, `rootN` or a positive number.
    pub fn parse(text: &str, flag: &str) -> Result<Self> {
        let t = text.trim();
        if t == "auto" {
            return Ok(BSpec::Root(1));
        }
        if let Some(n) = t.strip_prefix("root") {
            let n: usize = n
                .parse()
                .map_err(|_| Error::arg(flag, format!("bad root index in `{t}`")))?;
            if n == 0 {
                return Err(Error::arg(flag, "roots are numbered from 1"));
            }
            return Ok(BSpec::Root(n));
        }
        let r: f64 = t
            .parse()
            .map_err(|_| Error::arg(flag, format!("`{t}` is not auto, rootN or a number")))?;
        crate::kernel::check_b_flag(r, flag)?;
        Ok(BSpec::Ratio(r))
    }

    /// `auto`, `root2`, `0.92`.
    pub fn label(&self) -> String {
        match *self {
            BSpec::Ratio(r) => format!("{r}"),
            BSpec::Root(1) => "auto".into(),
            BSpec::Root(n) => format!("root{n}"),
        }
    }

    /// b/Δx for a kernel on a layout.
    pub fn resolve(&self, kernel: KernelKind, layout: Layout, dim: usize) -> Result<f64> {
        match *self {
            BSpec::Ratio(r) => Ok(r),
            BSpec::Root(1) => SmoothingLength::Auto.ratio(kernel, layout, dim),
            BSpec::Root(n) => residual_roots(kernel, layout, dim, n)?
                .get(n - 1)
                .copied()
                .ok_or_else(|| {
                    Error::arg(
                        "b",
                        format!(
                            "the (9) residual of kernel {} on layout {} has fewer than {n} \
                             roots in b/Δx ∈ [{}, {}]",
                            kernel.name(),
                            layout.name(),
                            ROOT_RANGE.0,
                            ROOT_RANGE.1
                        ),
                    )
                }),
        }
    }

    /// The scene form: `auto` stays automatic, everything else becomes a ratio.
    pub fn smoothing_length(
        &self,
        kernel: KernelKind,
        layout: Layout,
        dim: usize,
    ) -> Result<SmoothingLength> {
        match self {
            BSpec::Root(1) => Ok(SmoothingLength::Auto),
            other => Ok(SmoothingLength::Ratio(other.resolve(kernel, layout, dim)?)),
        }
    }
}

/// The first `max` roots of the signed (9) residual (the `diagonal` of
/// [`patch_residuals`]) in [`ROOT_RANGE`], ascending.
pub fn residual_roots(
    kernel: KernelKind,
    layout: Layout,
    dim: usize,
    max: usize,
) -> Result<Vec<f64>> {
    let f = |r: f64| patch_residuals(kernel, layout, dim, r).map(|p| p.diagonal);
    let step = 0.005;
    let mut roots = Vec::new();
    let mut a = ROOT_RANGE.0;
    let mut fa = f(a)?;
    while a < ROOT_RANGE.1 && roots.len() < max {
        let b = a + step;
        let fb = f(b)?;
        if fa == 0.0 {
            roots.push(a);
        } else if fa.signum() != fb.signum() && fb != 0.0 {
            let (mut lo, mut hi, mut flo) = (a, b, fa);
            while hi - lo > ROOT_RESOLUTION {
                let m = 0.5 * (lo + hi);
                let fm = f(m)?;
                if fm.signum() == flo.signum() {
                    lo = m;
                    flo = fm;
                } else {
                    hi = m;
                }
            }
            roots.push(0.5 * (lo + hi));
        }
        a = b;
        fa = fb;
    }
    Ok(roots)
}
