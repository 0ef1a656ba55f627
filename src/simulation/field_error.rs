//! The error of the current fields against the scene's exact solution
//! (`[reference]`): one rel. L2 ([`crate::metrics::ErrorReport`]) over the particles of
//! the reference components inside the annulus `min_radius ≤ |x − centre| ≤ max_radius`.

use super::run::Simulation;
use crate::metrics::{ErrorReport, ErrorSums};
use rayon::prelude::*;

impl Simulation {
    /// Error of the current fields against the scene's reference, over the particles
    /// of the reference components inside the `[reference]` radii (one rel. L2 over
    /// all of them when the reference is a vector field), with the name of what was
    /// compared (`Ez`, or `E` for every E component).
    pub fn error_now(&self) -> Option<(ErrorReport, String)> {
        let (exact, comps) = self.exact.as_ref()?;
        let r = self.scene.reference.as_ref()?;
        let center = exact.center();
        let rmax = r.max_radius.unwrap_or(f64::INFINITY);
        // Chunks of particles evaluated in parallel, their pairs added in order: the
        // report of the pairs as slices, bitwise, without holding them all.
        const CHUNK: usize = 1 << 16;
        let mut sums = ErrorSums::default();
        for c in comps {
            let blk = self.stepper.block(*c)?;
            let set = &self.arrangement.sets[blk.set];
            let (t, field) = if c.is_electric() {
                (self.stepper.time_e(), self.stepper.e())
            } else {
                (self.stepper.time_h(), self.stepper.h())
            };
            let dim = set.dim();
            for first in (0..set.len()).step_by(CHUNK) {
                let pairs: Vec<(f64, f64)> = (first..(first + CHUNK).min(set.len()))
                    .into_par_iter()
                    .filter_map(|i| {
                        let p = set.position(i);
                        let rad = (0..dim)
                            .map(|a| (p[a] - center[a]).powi(2))
                            .sum::<f64>()
                            .sqrt();
                        if rad < r.min_radius || rad > rmax {
                            return None;
                        }
                        Some((field[blk.offset + i], exact.value(*c, &p[..dim], t)))
                    })
                    .collect();
                pairs.iter().for_each(|&(a, b)| sums.add(a, b));
            }
        }
        if sums.count() == 0 {
            // No particle to compare: no score rather than a perfect one.
            return None;
        }
        let pol = self.scene.domain.polarization;
        let name = if comps.len() > 1 && comps[..] == *pol.e_components() {
            "E".to_string()
        } else if comps.len() > 1 && comps[..] == *pol.h_components() {
            "H".to_string()
        } else {
            comps.iter().map(|c| c.name()).collect::<Vec<_>>().join("+")
        };
        Some((sums.report(), name))
    }
}
