//! The kernel trait: a radial shape K(R) and its normalisation.

use super::KernelKind;

/// A radial smoothing kernel W(x, b) = α_d K(R), R = |x| / b (paper eq. 2).
///
/// An implementation supplies the dimensionless shape `K(R)`, its derivative `K'(R)`,
/// the support radius in units of b and the normalisation `α_d · b^d` (the value of
/// α_d at b = 1). Values, radial derivatives and gradients in physical units follow
/// from these and need no further code, so a new kernel (Wendland, quintic spline)
/// joins the operator builder by implementing four methods.
///
/// # Gradient convention
/// [`SmoothingKernel::gradient`] takes `dx = x_i − x_j` and returns
/// `∂W(x_i − x_j, b)/∂x_i` — the derivative with respect to the *target* `x_i`.
/// The paper writes its conditions with the derivative with respect to the source
/// `x_j`; the two differ by a sign (see the crate docs).
pub trait SmoothingKernel: Send + Sync {
    /// Short name used on the command line and in files (`cubic`, `gaussian`).
    fn name(&self) -> &'static str;

    /// The built-in kernel this is, if it is one ([`super::with_concrete_kernel`]
    /// then runs pair loops on the concrete type). Kernels defined elsewhere keep the
    /// default, `None`, and run through the trait object.
    fn kind(&self) -> Option<KernelKind> {
        None
    }

    /// Support radius in units of b: W = 0 for R ≥ `support()`.
    fn support(&self) -> f64;

    /// Dimensionless shape K(R) for R ≥ 0.
    fn shape(&self, r: f64) -> f64;

    /// Derivative dK/dR for R ≥ 0.
    fn shape_derivative(&self, r: f64) -> f64;

    /// α_d · b^d, the normalisation at b = 1, for dimension `dim` ∈ {1, 2, 3}.
    ///
    /// # Panics
    /// If `dim` is not 1, 2 or 3.
    fn unit_normalisation(&self, dim: usize) -> f64;

    /// W(r, b) = α_d K(r/b) with α_d = `unit_normalisation(dim)` / b^d.
    fn value(&self, r: f64, b: f64, dim: usize) -> f64 {
        let q = r / b;
        if q >= self.support() {
            return 0.0;
        }
        self.unit_normalisation(dim) / b.powi(dim as i32) * self.shape(q)
    }

    /// dW/dr = α_d K'(r/b) / b.
    fn radial_derivative(&self, r: f64, b: f64, dim: usize) -> f64 {
        let q = r / b;
        if q >= self.support() {
            return 0.0;
        }
        self.unit_normalisation(dim) / b.powi(dim as i32 + 1) * self.shape_derivative(q)
    }

    /// ∇_{x_i} W(x_i − x_j, b) = (dW/dr) · dx / |dx| with `dx = x_i − x_j` (first `dim`
    /// entries used). Zero at r = 0, where the kernel is flat.
    fn gradient(&self, dx: [f64; 3], b: f64, dim: usize) -> [f64; 3] {
        let r2: f64 = dx[..dim].iter().map(|v| v * v).sum();
        if r2 == 0.0 {
            return [0.0; 3];
        }
        let r = r2.sqrt();
        let s = self.radial_derivative(r, b, dim) / r;
        let mut g = [0.0; 3];
        for a in 0..dim {
            g[a] = s * dx[a];
        }
        g
    }
}
