//! Observers: point probes. They read the stepper's fields at a cadence chosen by the
//! run loop; they never run inside the step.

use crate::kernel::SmoothingKernel;
use crate::maxwell::CurlRows;
use crate::particles::{Arrangement, Component};

/// A point probe: a weighted sum of entries of the E or H vector.
#[derive(Debug, Clone)]
pub struct Probe {
    /// Column name.
    pub name: String,
    /// Component.
    pub component: Component,
    /// `(vector index, weight)`: one entry of weight 1 for the nearest particle, or
    /// the SPH interpolation weights `W(x − x_j, b) V_j` (eq. 3).
    pub weights: Vec<(usize, f64)>,
    /// Where the probe reads: the nearest particle's position, or the requested point
    /// for an interpolating probe.
    pub position: Vec<f64>,
}

/// Samples of one probe.
#[derive(Debug, Clone, Default)]
pub struct ProbeRecord {
    /// Times (s) of the component (E at half steps, H at whole steps).
    pub t: Vec<f64>,
    /// Values.
    pub v: Vec<f64>,
}

impl Probe {
    /// Nearest-particle probe.
    pub fn nearest(
        name: String,
        arr: &Arrangement,
        ops: &CurlRows<'_>,
        c: Component,
        p: &[f64],
    ) -> Probe {
        let (k, idx) = super::drives::nearest_entry(arr, ops, c, p);
        let set = &arr.sets[ops.block(c).expect("component").set];
        Probe {
            name,
            component: c,
            weights: vec![(idx, 1.0)],
            position: set.position(k)[..set.dim()].to_vec(),
        }
    }

    /// SPH-interpolated probe `Σ_j f_j W(x − x_j, b) V_j` over the component's set,
    /// with the minimum-image `x − x_j` along periodic axes.
    pub fn interpolated(
        name: String,
        arr: &Arrangement,
        ops: &CurlRows<'_>,
        c: Component,
        p: &[f64],
        kernel: &dyn SmoothingKernel,
        b: f64,
    ) -> Probe {
        let block = ops.block(c).expect("component");
        let set = &arr.sets[block.set];
        let dim = set.dim();
        let mut weights = Vec::new();
        for j in 0..set.len() {
            let q = set.position(j);
            // Minimum image along the periodic axes.
            let r = (0..dim)
                .map(|a| arr.periodicity.reduce(a, q[a] - p[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            let w = kernel.value(r, b, dim) * set.volumes()[j];
            if w != 0.0 {
                weights.push((block.offset + j, w));
            }
        }
        if weights.is_empty() {
            return Probe::nearest(name, arr, ops, c, p);
        }
        Probe {
            name,
            component: c,
            weights,
            position: p.to_vec(),
        }
    }

    /// The probe's value from the E and H vectors.
    pub fn read(&self, e: &[f64], h: &[f64]) -> f64 {
        let f = if self.component.is_electric() { e } else { h };
        self.weights.iter().map(|&(i, w)| w * f[i]).sum()
    }
}
